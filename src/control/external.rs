//! The seam for an outside autopilot (ArduPilot SITL): it drives the motors itself, and the
//! sim only needs to know what phase of flight that means for the race.
//!
//! Pure: it reads the motor input it is given and the drone's state, nothing else.

use super::{DroneState, FlightEvent, FlightPhase};

/// Height below the take-off height at which a take-off counts as done, m.
const AIRBORNE_MARGIN_M: f32 = 0.3;

/// What an outside autopilot commands for the next step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MotorInput {
    /// Thrust each rotor is commanded to, N, in the airframe's rotor order (the motors' lag
    /// still applies).
    pub thrust_n: [f32; 4],
    /// The autopilot reports itself armed.
    pub armed: bool,
    /// The autopilot is in a landing mode.
    pub landing: bool,
}

/// Tracks the flight phase of a drone whose motors an outside autopilot commands, and
/// raises the same [`FlightEvent`]s the built-in controller does: arming starts a take-off,
/// reaching the take-off height makes it airborne, a landing mode lands, disarming ends it.
#[derive(Debug, Clone)]
pub struct ExternalController {
    takeoff_height_m: f32,
    phase: FlightPhase,
}

impl ExternalController {
    /// A disarmed drone that takes off to `takeoff_height_m` above the ground.
    pub fn new(takeoff_height_m: f32) -> Self {
        Self {
            takeoff_height_m,
            phase: FlightPhase::Disarmed,
        }
    }

    /// The current phase.
    pub fn phase(&self) -> FlightPhase {
        self.phase
    }

    /// Stops the motors for good (called by the sim on a crash).
    pub fn crash(&mut self) -> Option<FlightEvent> {
        self.phase.crash()
    }

    /// One step: the thrust to command (zero unless armed and not crashed) and what happened.
    pub fn update(
        &mut self,
        input: &MotorInput,
        s: &DroneState,
    ) -> ([f32; 4], Option<FlightEvent>) {
        use FlightPhase::*;
        let mut event = None;
        match (self.phase, input.armed) {
            (Crashed, _) => return ([0.0; 4], None),
            (Disarmed, true) => {
                self.phase = TakingOff;
                event = Some(FlightEvent::TakeoffStarted);
            }
            (Disarmed, false) => {}
            (_, false) => {
                self.phase = Disarmed;
                event = Some(FlightEvent::Landed);
            }
            (TakingOff, true) => {
                if input.landing {
                    self.phase = Landing;
                    event = Some(FlightEvent::LandingStarted);
                } else if !s.on_ground && s.height_m >= self.takeoff_height_m - AIRBORNE_MARGIN_M {
                    self.phase = Flying;
                    event = Some(FlightEvent::Airborne);
                }
            }
            (Flying, true) => {
                if input.landing {
                    self.phase = Landing;
                    event = Some(FlightEvent::LandingStarted);
                }
            }
            (Landing, true) => {
                if !input.landing {
                    self.phase = Flying;
                }
            }
        }
        let thrust = if input.armed {
            input
                .thrust_n
                .map(|t| if t.is_finite() { t.max(0.0) } else { 0.0 })
        } else {
            [0.0; 4]
        };
        (thrust, event)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};

    fn at(height_m: f32) -> DroneState {
        DroneState {
            position: Vec3::new(0.0, 0.0, height_m),
            velocity: Vec3::ZERO,
            attitude: Quat::IDENTITY,
            body_rates: Vec3::ZERO,
            height_m,
            on_ground: height_m < 0.1,
        }
    }

    #[test]
    fn arming_takes_off_height_makes_airborne_and_disarming_lands() {
        let mut c = ExternalController::new(1.5);
        let armed = MotorInput {
            thrust_n: [4.0; 4],
            armed: true,
            landing: false,
        };
        let off = MotorInput::default();
        assert_eq!(c.update(&off, &at(0.05)), ([0.0; 4], None));
        assert_eq!(
            c.update(&armed, &at(0.05)).1,
            Some(FlightEvent::TakeoffStarted)
        );
        assert_eq!(c.update(&armed, &at(0.8)).1, None);
        assert_eq!(c.update(&armed, &at(1.3)).1, Some(FlightEvent::Airborne));
        assert_eq!(c.phase(), FlightPhase::Flying);
        let land = MotorInput {
            landing: true,
            ..armed
        };
        assert_eq!(
            c.update(&land, &at(1.0)).1,
            Some(FlightEvent::LandingStarted)
        );
        let (thrust, ev) = c.update(&off, &at(0.05));
        assert_eq!((thrust, ev), ([0.0; 4], Some(FlightEvent::Landed)));
        assert_eq!(c.phase(), FlightPhase::Disarmed);
    }

    #[test]
    fn a_crash_stops_the_motors_for_good() {
        let mut c = ExternalController::new(1.5);
        let armed = MotorInput {
            thrust_n: [4.0; 4],
            armed: true,
            landing: false,
        };
        c.update(&armed, &at(0.05));
        assert_eq!(c.crash(), Some(FlightEvent::Crashed));
        assert_eq!(c.crash(), None);
        assert_eq!(c.update(&armed, &at(1.0)), ([0.0; 4], None));
    }
}
