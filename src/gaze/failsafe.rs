//! The failsafes between the eye and the drone: they turn the eye's action (or its absence)
//! into commands a drone can safely fly. A lost face holds at once and lands once after a
//! while; a stalled link (no fresh message) counts as a lost face; a gamepad can take over at
//! any moment as a safety pilot and keeps control until a while after its sticks centre.
//! Nothing the camera does can make the drone fly away: with no fresh reading the command is
//! hold.

use crate::control::{ActionMagnitudes, ActionMapper, Command, FlightPhase, GazeAction, Sticks};
use crate::tuning::FailsafeTuning;

/// Why the eye is not flying the drone right now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EyeState {
    /// The eye action flies.
    Flying,
    /// No face: holding position.
    NoFace,
    /// No face for long: landing.
    Landing,
    /// The gamepad has control.
    SafetyPilot,
}

/// From eye actions (and a safety pilot's sticks) to commands, with the failsafes. Pure:
/// driven by the times it is given (game time), never by a clock.
#[derive(Debug, Clone)]
pub struct EyeFailsafe {
    tuning: FailsafeTuning,
    mapper: ActionMapper,
    action: Option<GazeAction>,
    last_message_s: Option<f64>,
    no_face_since: Option<f64>,
    landed_for_no_face: bool,
    takeover_until: Option<f64>,
    state: EyeState,
}

impl EyeFailsafe {
    /// Control with the given failsafes and action magnitudes.
    pub fn new(tuning: FailsafeTuning, magnitudes: ActionMagnitudes) -> Self {
        Self {
            tuning,
            mapper: ActionMapper::new(magnitudes),
            action: None,
            last_message_s: None,
            no_face_since: None,
            landed_for_no_face: false,
            takeover_until: None,
            state: EyeState::NoFace,
        }
    }

    /// A message arrived at game time `t_s` carrying `action` (`None` = no face).
    pub fn message(&mut self, t_s: f64, action: Option<GazeAction>) {
        self.last_message_s = Some(t_s);
        self.action = action;
        if action.is_some() {
            self.no_face_since = None;
            self.landed_for_no_face = false;
        } else {
            self.no_face_since.get_or_insert(t_s);
        }
    }

    /// The command for game time `t_s`, given the drone's phase and a gamepad's sticks (if one
    /// is connected) and whether its arm button was pressed.
    pub fn command(
        &mut self,
        t_s: f64,
        phase: FlightPhase,
        pad: Option<Sticks>,
        pad_arm: bool,
    ) -> Command {
        // A safety pilot on the gamepad overrides everything while deflecting, and a while after.
        if let Some(s) = pad {
            let d = self.tuning.takeover_deflection;
            if s.roll.abs() > d
                || s.pitch.abs() > d
                || s.yaw.abs() > d
                || s.throttle.abs() > d
                || pad_arm
            {
                self.takeover_until = Some(t_s + self.tuning.takeover_hold_s);
            }
            if self.takeover_until.is_some_and(|u| t_s < u) {
                self.state = EyeState::SafetyPilot;
                self.mapper.command(None);
                return Command {
                    sticks: s,
                    toggle_arm: pad_arm,
                    action: None,
                };
            }
        }
        let stale = self
            .last_message_s
            .is_none_or(|m| t_s - m > self.tuning.stale_after_s);
        if stale {
            self.no_face_since.get_or_insert(t_s);
        }
        let face = !stale && self.action.is_some();
        if face {
            self.state = EyeState::Flying;
            return self.mapper.command(self.action);
        }
        self.mapper.command(None);
        let lost_for = self.no_face_since.map(|s| t_s - s).unwrap_or(0.0);
        let airborne = matches!(phase, FlightPhase::TakingOff | FlightPhase::Flying);
        if lost_for >= self.tuning.land_after_s && airborne && !self.landed_for_no_face {
            self.landed_for_no_face = true;
            self.state = EyeState::Landing;
            return Command::toggle();
        }
        self.state = if self.landed_for_no_face {
            EyeState::Landing
        } else {
            EyeState::NoFace
        };
        Command::HOLD
    }

    /// Why the eye is or is not flying.
    pub fn state(&self) -> EyeState {
        self.state
    }

    /// The current eye action.
    pub fn action(&self) -> Option<GazeAction> {
        self.action
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctl() -> EyeFailsafe {
        EyeFailsafe::new(FailsafeTuning::default(), ActionMagnitudes::default())
    }

    #[test]
    fn a_lost_face_holds_at_once_and_lands_later_once() {
        let mut c = ctl();
        c.message(0.0, Some(GazeAction::Wide));
        let fly = c.command(0.01, FlightPhase::Flying, None, false);
        assert!(fly.sticks.pitch > 0.0);
        c.message(0.1, None);
        assert_eq!(
            c.command(0.11, FlightPhase::Flying, None, false),
            Command::HOLD
        );
        assert_eq!(c.state(), EyeState::NoFace);
        let mut toggles = 0;
        let mut t = 0.1;
        while t < 6.0 {
            c.message(t, None);
            toggles += c.command(t, FlightPhase::Flying, None, false).toggle_arm as u32;
            t += 0.05;
        }
        assert_eq!(toggles, 1, "lands once");
        assert_eq!(c.state(), EyeState::Landing);
        // The face comes back: the eye flies again.
        c.message(6.1, Some(GazeAction::Center));
        assert!(!c.command(6.1, FlightPhase::Landing, None, false).toggle_arm);
        assert_eq!(c.state(), EyeState::Flying);
    }

    #[test]
    fn a_stalled_link_holds_and_the_gamepad_takes_over() {
        let mut c = ctl();
        c.message(0.0, Some(GazeAction::FarLeft));
        assert!(c.command(0.1, FlightPhase::Flying, None, false).sticks.yaw < 0.0);
        assert_eq!(
            c.command(1.0, FlightPhase::Flying, None, false),
            Command::HOLD,
            "no message for 1 s"
        );
        c.message(1.0, Some(GazeAction::FarLeft));
        let pad = Sticks {
            pitch: -0.8,
            ..Sticks::CENTER
        };
        let cmd = c.command(1.01, FlightPhase::Flying, Some(pad), false);
        assert_eq!(cmd.sticks, pad);
        assert_eq!(c.state(), EyeState::SafetyPilot);
        c.message(1.5, Some(GazeAction::FarLeft));
        assert_eq!(
            c.command(1.5, FlightPhase::Flying, Some(Sticks::CENTER), false)
                .sticks,
            Sticks::CENTER,
            "still the pad's"
        );
        c.message(3.2, Some(GazeAction::FarLeft));
        assert!(
            c.command(3.2, FlightPhase::Flying, Some(Sticks::CENTER), false)
                .sticks
                .yaw
                < 0.0,
            "back to the eye"
        );
    }

    #[test]
    fn raise_toggles_once_per_onset() {
        let mut c = ctl();
        let mut toggles = 0;
        for k in 0..20 {
            c.message(k as f64 * 0.05, Some(GazeAction::Raise));
            toggles += c
                .command(k as f64 * 0.05, FlightPhase::Disarmed, None, false)
                .toggle_arm as u32;
        }
        assert_eq!(toggles, 1);
    }
}
