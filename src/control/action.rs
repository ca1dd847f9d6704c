//! The paper's ten eye actions and their mapping to [`Command`]s.

use super::{Command, Sticks};
use serde::{Deserialize, Serialize};

/// The ten actions recognised from the right eye (GazeRace paper, Fig. 3 and Algorithm 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum GazeAction {
    /// Neutral: the drone holds.
    Center,
    /// Look up: climb (throttle +).
    Up,
    /// Look down: descend (throttle −).
    Down,
    /// Look left: move left (roll −).
    Left,
    /// Look right: move right (roll +).
    Right,
    /// Look far left: rotate left (yaw −).
    FarLeft,
    /// Look far right: rotate right (yaw +).
    FarRight,
    /// Eyes wide open: move forward (pitch +).
    Wide,
    /// Squint: move back (pitch −).
    Squint,
    /// Eyebrow raise: arm + take off, or land + disarm.
    Raise,
}

impl GazeAction {
    /// All ten, in the paper's order.
    pub const ALL: [GazeAction; 10] = [
        GazeAction::Up,
        GazeAction::Down,
        GazeAction::Left,
        GazeAction::Right,
        GazeAction::FarLeft,
        GazeAction::FarRight,
        GazeAction::Wide,
        GazeAction::Squint,
        GazeAction::Center,
        GazeAction::Raise,
    ];

    /// Lower-case name used in files and on screen (`far-left`, …).
    pub fn name(self) -> &'static str {
        match self {
            GazeAction::Center => "center",
            GazeAction::Up => "up",
            GazeAction::Down => "down",
            GazeAction::Left => "left",
            GazeAction::Right => "right",
            GazeAction::FarLeft => "far-left",
            GazeAction::FarRight => "far-right",
            GazeAction::Wide => "wide",
            GazeAction::Squint => "squint",
            GazeAction::Raise => "raise",
        }
    }
}

/// Stick deflection produced by each action (fractions of full stick, 0..1).
///
/// Defaults: forward at 0.26 of full stick gives 3.25 m/s with the Iris's 12.5 m/s position-hold
/// limit — the paper's measured top speed with eye control.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ActionMagnitudes {
    /// `wide` → pitch forward.
    pub wide_pitch: f32,
    /// `squint` → pitch back.
    pub squint_pitch: f32,
    /// `left` / `right` → roll.
    pub roll: f32,
    /// `far-left` / `far-right` → yaw.
    pub yaw: f32,
    /// `up` → throttle up.
    pub up_throttle: f32,
    /// `down` → throttle down.
    pub down_throttle: f32,
}

impl Default for ActionMagnitudes {
    fn default() -> Self {
        Self {
            wide_pitch: 0.26,
            squint_pitch: 0.16,
            roll: 0.16,
            yaw: 0.45,
            up_throttle: 0.4,
            down_throttle: 0.5,
        }
    }
}

impl ActionMagnitudes {
    /// The sticks one action holds (raise and center hold everything centred).
    pub fn sticks(&self, action: GazeAction) -> Sticks {
        let s = Sticks::CENTER;
        match action {
            GazeAction::Center | GazeAction::Raise => s,
            GazeAction::Up => Sticks {
                throttle: self.up_throttle,
                ..s
            },
            GazeAction::Down => Sticks {
                throttle: -self.down_throttle,
                ..s
            },
            GazeAction::Left => Sticks {
                roll: -self.roll,
                ..s
            },
            GazeAction::Right => Sticks {
                roll: self.roll,
                ..s
            },
            GazeAction::FarLeft => Sticks {
                yaw: -self.yaw,
                ..s
            },
            GazeAction::FarRight => Sticks { yaw: self.yaw, ..s },
            GazeAction::Wide => Sticks {
                pitch: self.wide_pitch,
                ..s
            },
            GazeAction::Squint => Sticks {
                pitch: -self.squint_pitch,
                ..s
            },
        }
    }
}

/// Turns a stream of actions into commands. `raise` toggles arming once per onset: holding it
/// does not toggle again, so a single raise can never both take off and land.
#[derive(Debug, Clone, Default)]
pub struct ActionMapper {
    /// Stick magnitudes per action.
    pub magnitudes: ActionMagnitudes,
    last: Option<GazeAction>,
}

impl ActionMapper {
    /// A mapper with the given magnitudes.
    pub fn new(magnitudes: ActionMagnitudes) -> Self {
        Self {
            magnitudes,
            last: None,
        }
    }

    /// The command for this step's action; `None` (no face, no sample) holds position.
    pub fn command(&mut self, action: Option<GazeAction>) -> Command {
        let toggle_arm = action == Some(GazeAction::Raise) && self.last != Some(GazeAction::Raise);
        self.last = action;
        match action {
            Some(a) => Command {
                sticks: self.magnitudes.sticks(a),
                toggle_arm,
                action: Some(a),
            },
            None => Command::HOLD,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raise_toggles_once_per_onset() {
        let mut m = ActionMapper::default();
        let toggles: Vec<bool> = [
            Some(GazeAction::Raise),
            Some(GazeAction::Raise),
            Some(GazeAction::Center),
            Some(GazeAction::Raise),
            None,
            Some(GazeAction::Raise),
        ]
        .into_iter()
        .map(|a| m.command(a).toggle_arm)
        .collect();
        assert_eq!(toggles, [true, false, false, true, false, true]);
    }

    #[test]
    fn every_action_maps_to_its_axis() {
        let m = ActionMagnitudes::default();
        assert!(m.sticks(GazeAction::Wide).pitch > 0.0);
        assert!(m.sticks(GazeAction::Squint).pitch < 0.0);
        assert!(m.sticks(GazeAction::Left).roll < 0.0);
        assert!(m.sticks(GazeAction::Right).roll > 0.0);
        assert!(m.sticks(GazeAction::FarLeft).yaw < 0.0);
        assert!(m.sticks(GazeAction::FarRight).yaw > 0.0);
        assert!(m.sticks(GazeAction::Up).throttle > 0.0);
        assert!(m.sticks(GazeAction::Down).throttle < 0.0);
        assert!(m.sticks(GazeAction::Center).is_centered(0.0));
        assert!(m.sticks(GazeAction::Raise).is_centered(0.0));
    }

    #[test]
    fn no_face_holds() {
        let mut m = ActionMapper::default();
        assert_eq!(m.command(None), Command::HOLD);
    }
}
