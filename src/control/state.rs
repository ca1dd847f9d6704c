//! What the controller and the simulation say about the drone: its state (perfect sensing),
//! its arming / flight phase, and the events and refusals of the arming state machine.

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};

/// The drone's state as the controller sees it (perfect sensing), world frame Z up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DroneState {
    /// Centre of mass, m.
    pub position: Vec3,
    /// Velocity, m/s.
    pub velocity: Vec3,
    /// Body-to-world rotation (body x forward, y left, z up).
    pub attitude: Quat,
    /// Angular velocity in the body frame, rad/s.
    pub body_rates: Vec3,
    /// Height of the centre of mass above the ground plane, m.
    pub height_m: f32,
    /// True while the airframe touches the ground.
    pub on_ground: bool,
}

impl DroneState {
    /// Heading: yaw of the body x axis, rad, CCW from +x.
    pub fn yaw(&self) -> f32 {
        let f = self.attitude * Vec3::X;
        f.y.atan2(f.x)
    }
    /// Angle between body z and world up, rad.
    pub fn tilt(&self) -> f32 {
        (self.attitude * Vec3::Z).z.clamp(-1.0, 1.0).acos()
    }
}

/// Arming / flight phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FlightPhase {
    /// Motors stopped.
    Disarmed,
    /// Armed, climbing to the take-off height; sticks ignored.
    TakingOff,
    /// Under pilot control.
    Flying,
    /// Descending to touch down; horizontal sticks still act.
    Landing,
    /// Crashed: motors stopped for good.
    Crashed,
}

impl FlightPhase {
    /// Becomes [`FlightPhase::Crashed`], for good; returns [`FlightEvent::Crashed`] the first
    /// time only (every flight controller stops its motors this way).
    pub fn crash(&mut self) -> Option<FlightEvent> {
        if *self == FlightPhase::Crashed {
            return None;
        }
        *self = FlightPhase::Crashed;
        Some(FlightEvent::Crashed)
    }

    /// Lower-case name, as written in trajectory files and shown on screen (`taking off`).
    pub fn name(self) -> &'static str {
        match self {
            FlightPhase::Disarmed => "disarmed",
            FlightPhase::TakingOff => "taking off",
            FlightPhase::Flying => "flying",
            FlightPhase::Landing => "landing",
            FlightPhase::Crashed => "crashed",
        }
    }
}

/// Why a take-off was refused.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum TakeoffRefusal {
    /// Something (a gate, an obstacle) is above the drone within this distance, m.
    Blocked {
        /// Free height above the drone, m.
        headroom_m: f32,
    },
    /// The drone is not upright.
    NotLevel,
    /// The drone is still moving.
    Moving,
}

/// Something the controller did that a pilot should hear about.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum FlightEvent {
    /// Armed and climbing.
    TakeoffStarted,
    /// Take-off asked for but refused.
    TakeoffRefused(TakeoffRefusal),
    /// Reached the take-off height; the pilot has control.
    Airborne,
    /// Landing begun.
    LandingStarted,
    /// Touched down and disarmed.
    Landed,
    /// Motors stopped after a crash.
    Crashed,
}
