//! A real autopilot in the loop: ArduPilot's SITL build (`arducopter`) flies the simulated
//! drone through its "JSON" physics backend, in lockstep with the sim.
//!
//! Outside the core (it starts a process and talks over sockets); the core's seam is
//! [`crate::control::MotorInput`]: the autopilot's PWM outputs become rotor thrust through the
//! airframe's [`crate::airframe::EscParams`], and the sim keeps the clock, so a run may go
//! faster than real time. Pilots are unchanged: their [`crate::control::Command`]s become RC
//! channels, `toggle_arm` arms in Loiter and takes off, or lands and disarms.

pub mod compare;
mod fly;
pub mod mavlink;
pub mod sitl;
pub mod sitl_json;
pub mod vehicle;

pub use fly::{
    ARDUPILOT_NAME, ArduPilotLink, ArduPilotOptions, AutopilotReport, MIN_PHYSICS_RATE_HZ,
    SITL_PHYSICS_RATE_HZ, StatusText, fly, mode_name,
};

use std::path::PathBuf;

/// Which flight controller flies the drone.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum AutopilotChoice {
    /// GazeRace's own controller (deterministic, the default).
    #[default]
    BuiltIn,
    /// ArduPilot SITL; the binary if given, else found by [`sitl::find_binary`].
    ArduPilot(Option<PathBuf>),
}

impl std::str::FromStr for AutopilotChoice {
    type Err = String;
    /// `builtin`, `ardupilot` or `ardupilot:PATH`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s.split_once(':') {
            None if s == "builtin" => Ok(AutopilotChoice::BuiltIn),
            None if s == "ardupilot" => Ok(AutopilotChoice::ArduPilot(None)),
            Some(("ardupilot", p)) if !p.is_empty() => {
                Ok(AutopilotChoice::ArduPilot(Some(PathBuf::from(p))))
            }
            _ => Err(format!(
                "unknown autopilot \"{s}\" (builtin | ardupilot | ardupilot:PATH)"
            )),
        }
    }
}

/// What went wrong with the outside autopilot. Every variant says what to do or shows what
/// the autopilot printed last.
#[derive(Debug, thiserror::Error)]
pub enum AutopilotError {
    /// No `arducopter` binary.
    #[error(
        "ArduPilot SITL (arducopter) not found; tried {}. Give --autopilot ardupilot:PATH or set \
         ARDUPILOT_SITL; ArduPilot builds it with `./waf configure --board sitl && ./waf copter`",
        tried.join(", ")
    )]
    NotFound {
        /// The paths looked at.
        tried: Vec<String>,
    },
    /// The binary could not be started.
    #[error("cannot start {}: {source}", binary.display())]
    Spawn {
        /// The binary.
        binary: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A socket or file operation failed.
    #[error("MAVLink link: {what}: {source}")]
    Io {
        /// What was being done.
        what: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// Every instance number's ports are taken.
    #[error("no free ArduPilot SITL instance (ports 5760+10·I, 9002+10·I all taken)")]
    NoFreeInstance,
    /// The process stopped.
    #[error("ArduPilot SITL stopped ({status}); its last output:\n{log}")]
    Exited {
        /// Its exit status.
        status: String,
        /// The end of its console output.
        log: String,
    },
    /// The process runs but does not answer.
    #[error("ArduPilot SITL sent no {what} for {waited_s:.1} s; its last output:\n{log}")]
    NotAnswering {
        /// Wall time waited, s.
        waited_s: f64,
        /// What was awaited.
        what: String,
        /// The end of its console output.
        log: String,
    },
    /// The sim runs too slowly for ArduPilot's IMU.
    #[error(
        "ArduPilot needs a physics rate of at least {min_hz} Hz (its IMU samples at 1.8× its loop); the run asked for {rate_hz} Hz"
    )]
    RateTooLow {
        /// The rate asked for, Hz.
        rate_hz: u32,
        /// The least it accepts, Hz.
        min_hz: u32,
    },
    /// It never became ready to fly (no position estimate), or refused to arm.
    #[error("ArduPilot {what} after {waited_s:.0} s of sim time; it said: {}", if said.is_empty() { "nothing".to_owned() } else { said.join(" | ") })]
    NotReady {
        /// What did not happen ("had no position estimate", "refused to arm").
        what: String,
        /// Sim time waited, s.
        waited_s: f64,
        /// Its last status texts.
        said: Vec<String>,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn autopilot_choices_parse() {
        assert_eq!("builtin".parse(), Ok(AutopilotChoice::BuiltIn));
        assert_eq!("ardupilot".parse(), Ok(AutopilotChoice::ArduPilot(None)));
        assert_eq!(
            "ardupilot:/opt/ap/arducopter".parse(),
            Ok(AutopilotChoice::ArduPilot(Some(
                "/opt/ap/arducopter".into()
            )))
        );
        assert!("px4".parse::<AutopilotChoice>().is_err());
        assert!("ardupilot:".parse::<AutopilotChoice>().is_err());
    }

    #[test]
    fn a_missing_binary_is_named_with_where_to_get_one() {
        let e =
            sitl::find_binary(Some(std::path::Path::new("/nonexistent/arducopter"))).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("/nonexistent/arducopter"), "{msg}");
        assert!(msg.contains("waf"), "{msg}");
    }
}
