//! The input seam and the flight controller.
//!
//! [`Command`] is the only thing any pilot (keyboard, gamepad, gaze, bot, replay) gives the
//! simulation. [`GazeAction`] is the paper's ten eye actions and [`ActionMapper`] turns them into
//! commands. [`FlightController`] is the autopilot cascade that turns commands into motor thrusts.

mod action;
mod confusion;
mod controller;
mod external;
mod rates;
mod state;

pub use action::{ActionMagnitudes, ActionMapper, GazeAction};
pub use confusion::{Confusion, ConfusionError, action_index};
pub use controller::{
    ACRO_IDLE_FRACTION, FlightController, YAW_LEASH_RAD, attitude_from_thrust_dir,
    shape_velocity_response, stick_velocity_mps, takeoff_headroom_needed_m, wrap_angle,
};
pub use external::{ExternalController, MotorInput};
pub use rates::{AcroRates, AxisRates};
pub use state::{DroneState, FlightEvent, FlightPhase, TakeoffRefusal};

use serde::{Deserialize, Serialize};

/// Normalised stick deflections, each in −1..1 (values outside are clamped by the controller).
///
/// Signs follow the pilot: roll + = move right, pitch + = move forward, yaw + = turn right
/// (clockwise seen from above), throttle + = climb.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Sticks {
    /// Right (+) / left (−).
    pub roll: f32,
    /// Forward (+) / back (−).
    pub pitch: f32,
    /// Turn right (+) / left (−).
    pub yaw: f32,
    /// Up (+) / down (−).
    pub throttle: f32,
}

impl Sticks {
    /// All sticks centred.
    pub const CENTER: Sticks = Sticks {
        roll: 0.0,
        pitch: 0.0,
        yaw: 0.0,
        throttle: 0.0,
    };

    /// True when every axis is a number (the controller clamps each to −1..1 as it reads it).
    pub fn is_finite(&self) -> bool {
        [self.roll, self.pitch, self.yaw, self.throttle]
            .iter()
            .all(|v| v.is_finite())
    }

    /// Each axis clamped to −1..1, non-finite values read as 0.
    pub fn clamped(self) -> Sticks {
        let c = |v: f32| {
            if v.is_finite() {
                v.clamp(-1.0, 1.0)
            } else {
                0.0
            }
        };
        Sticks {
            roll: c(self.roll),
            pitch: c(self.pitch),
            yaw: c(self.yaw),
            throttle: c(self.throttle),
        }
    }

    /// True when every axis is within `eps` of centre.
    pub fn is_centered(&self, eps: f32) -> bool {
        self.roll.abs() <= eps
            && self.pitch.abs() <= eps
            && self.yaw.abs() <= eps
            && self.throttle.abs() <= eps
    }
}

/// One step's input to the simulation.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Command {
    /// Continuous stick axes.
    pub sticks: Sticks,
    /// Discrete event: arm + take off when disarmed on the ground, land + disarm otherwise.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub toggle_arm: bool,
    /// The eye action that produced this command, if any (recorded, never read by the sim).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub action: Option<GazeAction>,
}

impl Command {
    /// Sticks centred, no event: hold position.
    pub const HOLD: Command = Command {
        sticks: Sticks::CENTER,
        toggle_arm: false,
        action: None,
    };

    /// A command that only toggles arming.
    pub fn toggle() -> Command {
        Command {
            toggle_arm: true,
            ..Command::HOLD
        }
    }
}

/// How sticks are interpreted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum FlightMode {
    /// The paper's mode: sticks command velocity and yaw rate, centred sticks hold position
    /// (ArduPilot Loiter: accel- and jerk-limited).
    #[default]
    PositionHold,
    /// Self-levelling: sticks command lean angles and yaw rate, throttle commands climb rate
    /// (centred throttle holds altitude, like ArduPilot AltHold).
    Angle,
    /// Rate mode, as FPV racers fly: sticks command body rates through Betaflight's actual
    /// rates ([`AcroRates`]), throttle is collective thrust (−1 = idle, +1 = full), centred
    /// sticks keep the attitude and nothing levels. Take-off and landing stay automatic.
    Acro,
}

impl FlightMode {
    /// The name used on the command line and in files (`position-hold`, `angle`, `acro`).
    pub fn name(&self) -> &'static str {
        match self {
            FlightMode::PositionHold => "position-hold",
            FlightMode::Angle => "angle",
            FlightMode::Acro => "acro",
        }
    }
}

/// A flight mode name that is not one of [`FlightMode`]'s.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown flight mode \"{0}\" (position-hold | angle | acro)")]
pub struct UnknownFlightMode(pub String);

impl std::str::FromStr for FlightMode {
    type Err = UnknownFlightMode;
    fn from_str(s: &str) -> Result<Self, UnknownFlightMode> {
        match s {
            "position-hold" | "loiter" => Ok(FlightMode::PositionHold),
            "angle" => Ok(FlightMode::Angle),
            "acro" | "rate" => Ok(FlightMode::Acro),
            _ => Err(UnknownFlightMode(s.to_owned())),
        }
    }
}
