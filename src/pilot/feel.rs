//! The gaze bot's feel for the drone: a copy of how the drone answers the sticks that flew,
//! which the bot plays forward to predict where the drone will be — as a person learns the
//! drone they fly.

use crate::airframe::{Airframe, ControllerParams, StickResponse};
use crate::control::{
    DroneState, FlightMode, Sticks, shape_velocity_response, stick_velocity_mps, wrap_angle,
};
use crate::sim::SimConfig;
use glam::Vec3;

/// What the gaze bot's feel for the drone copies: how the drone answers its sticks, as a
/// person learns the drone they fly.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feel {
    /// The built-in controller's position hold with the `Velocity` stick response: a copy of
    /// its targets, driven by the sticks that flew through its own shaping
    /// ([`crate::control::shape_velocity_response`]).
    PositionHold,
    /// Angle or acro through [`super::InMode`]: from the drone's seen position and velocity,
    /// its velocity led as the converter leads it ([`super::converter_accel_mps2`]).
    Converted(FlightMode),
    /// A drone whose answer the bot has no copy of (`stick_response: Loiter`, ArduPilot): from
    /// its seen position and velocity, through position hold's shaping as the nearest answer
    /// it knows.
    Sight,
}

impl Feel {
    /// This feel for a drone of `airframe` flown in `sim` by the built-in controller: its
    /// copy where the flight mode and stick response are the ones it copies, else the
    /// converter's (angle, acro) or sight (another stick response). `Sight` stays `Sight`
    /// (the caller knows an outside autopilot flies).
    pub fn within(self, airframe: &Airframe, sim: &SimConfig) -> Self {
        match (self, sim.flight_mode) {
            (Feel::Sight, _) => Feel::Sight,
            (_, FlightMode::PositionHold)
                if airframe.controller.stick_response == StickResponse::Velocity =>
            {
                Feel::PositionHold
            }
            (_, FlightMode::PositionHold) => Feel::Sight,
            (_, mode) => Feel::Converted(mode),
        }
    }
}

/// Position hold's targets as the bot knows them (m, m/s, m/s², rad): where the drone is
/// asked to be, how fast and how hard it is asked to move, and the heading it is asked to
/// hold. [`super::GazeBot`] keeps them from the sticks it has flown, the way a person's feel
/// for a drone is a copy of what they asked of it, and plays them forward to predict. The copy
/// is of the built-in controller's default (`Velocity`) stick response; for other answers see
/// [`Feel`].
#[derive(Debug, Clone, Copy)]
pub(super) struct Targets {
    pub(super) p: Vec3,
    pub(super) v: Vec3,
    pub(super) a: Vec3,
    pub(super) yaw: f32,
}

impl Targets {
    /// Targets at rest where the drone is (as position hold's are on take-off).
    pub(super) fn at_rest(s: &DroneState) -> Self {
        Self {
            p: s.position,
            v: Vec3::ZERO,
            a: Vec3::ZERO,
            yaw: s.yaw(),
        }
    }

    /// One step of `dt_s` of the drone's answer to `sticks` as `feel` has it: position hold's
    /// targets as the controller shapes them ([`crate::control::shape_velocity_response`]), or
    /// the lean of [`super::InMode`]'s converter ([`super::converter_accel_mps2`]); the
    /// heading turns at the yaw rate the stick asks.
    pub(super) fn answer(&mut self, feel: Feel, c: &ControllerParams, sticks: &Sticks, dt_s: f32) {
        let climb_mps = c.climb_rate_mps(sticks.throttle);
        if let Feel::Converted(mode) = feel {
            let v_want = stick_velocity_mps(c, self.yaw, sticks);
            let a_h = super::converter_accel_mps2(c, mode, v_want, self.v.truncate());
            let a_z = super::converter_climb_accel_mps2(c, climb_mps, self.v.z);
            self.a = a_h.extend(a_z);
            self.v += self.a * dt_s;
        } else {
            shape_velocity_response(
                c,
                self.yaw,
                sticks,
                climb_mps,
                &mut self.v,
                &mut self.a,
                dt_s,
            );
        }
        self.p += self.v * dt_s;
        self.yaw = wrap_angle(self.yaw - sticks.yaw * c.max_yaw_rate_dps.to_radians() * dt_s);
    }
}
