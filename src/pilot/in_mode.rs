//! The bots in every flight mode: a pilot that thinks in position hold (a stick asks for a
//! velocity, centred sticks stop) flown in angle or acro mode, by turning each command into the
//! sticks that mode needs, the way a practised human does it: look at the drone's velocity and
//! attitude, lean toward the wanted velocity, and (acro) rotate toward that lean and hold the
//! throttle that carries the weight.
//!
//! Pure: it reads only the observation and the airframe, so runs stay deterministic.

use super::{Observation, Pilot};
use crate::airframe::{Airframe, ControllerParams};
use crate::control::{
    AcroRates, Command, FlightMode, FlightPhase, Sticks, attitude_from_thrust_dir,
    stick_velocity_mps,
};
use crate::physics::GRAVITY_MPS2;
use crate::sim::SimConfig;
use glam::{Vec2, Vec3};

/// Velocity loop of the converter, (m/s²)/(m/s).
const VEL_GAIN_PER_S: f32 = 2.5;
/// Climb-rate loop of the converter in acro, (m/s²)/(m/s).
const CLIMB_GAIN_PER_S: f32 = 3.0;

/// The lean limit of `mode`, rad.
fn max_tilt_rad(p: &ControllerParams, mode: FlightMode) -> f32 {
    match mode {
        FlightMode::Angle => p.angle_mode_max_tilt_deg,
        _ => p.max_tilt_deg,
    }
    .to_radians()
}

/// The horizontal acceleration the converter leans for in `mode` to bring the drone's velocity
/// `v_h` to the position-hold stick's `v_want_h` (m/s, m/s²): its velocity loop's gain, within
/// the mode's lean limit. The gaze bot's feel for a drone flown through the converter plays
/// the same answer forward ([`super::Feel::Converted`]).
pub fn converter_accel_mps2(
    p: &ControllerParams,
    mode: FlightMode,
    v_want_h: Vec2,
    v_h: Vec2,
) -> Vec2 {
    ((v_want_h - v_h) * VEL_GAIN_PER_S).clamp_length_max(GRAVITY_MPS2 * max_tilt_rad(p, mode).tan())
}

/// The vertical acceleration the converter asks for in acro to bring the climb rate `vz` to
/// `climb` (m/s, m/s²): its climb loop's gain, within the controller's vertical limit.
pub fn converter_climb_accel_mps2(p: &ControllerParams, climb: f32, vz: f32) -> f32 {
    ((climb - vz) * CLIMB_GAIN_PER_S).clamp(-p.max_accel_z_mps2, p.max_accel_z_mps2)
}

/// Turns position-hold commands into angle- or acro-mode sticks.
#[derive(Debug, Clone)]
pub struct ModeSticks {
    mode: FlightMode,
    p: ControllerParams,
    acro: AcroRates,
    mass_kg: f32,
    drag: Vec3,
    max_thrust_n: f32,
}

impl ModeSticks {
    /// The converter for `sim`'s flight mode, or `None` in position hold (nothing to convert).
    pub fn new(airframe: &Airframe, sim: &SimConfig) -> Option<Self> {
        (sim.flight_mode != FlightMode::PositionHold).then(|| Self {
            mode: sim.flight_mode,
            p: airframe.controller.clone(),
            acro: sim.acro,
            mass_kg: airframe.mass_kg,
            drag: Vec3::from(airframe.drag_n_per_mps2),
            max_thrust_n: airframe.max_thrust_per_rotor_n,
        })
    }

    /// The command in this mode that does what `cmd` asks in position hold. Take-off and
    /// landing are automatic in every mode, so outside [`FlightPhase::Flying`] the command
    /// passes unchanged; the arm toggle and the eye action always pass.
    pub fn convert(&self, cmd: Command, obs: &Observation) -> Command {
        if obs.phase != FlightPhase::Flying {
            return cmd;
        }
        let st = cmd.sticks.clamped();
        let s = obs.state;
        let yaw = s.yaw();
        let fwd = Vec2::new(yaw.cos(), yaw.sin());
        let left = Vec2::new(-fwd.y, fwd.x);
        let v_want = stick_velocity_mps(&self.p, yaw, &st);
        let a_h = converter_accel_mps2(&self.p, self.mode, v_want, s.velocity.truncate());
        let max_tilt = max_tilt_rad(&self.p, self.mode);
        let sticks = match self.mode {
            FlightMode::PositionHold => st,
            FlightMode::Angle => {
                let a_fwd = a_h.dot(fwd);
                let a_right = -a_h.dot(left);
                let lean = |a: f32| ((a / GRAVITY_MPS2).atan() / max_tilt).clamp(-1.0, 1.0);
                Sticks {
                    pitch: lean(a_fwd),
                    roll: lean(a_right),
                    ..st
                }
            }
            FlightMode::Acro => self.acro_sticks(&st, obs, a_h),
        };
        Command { sticks, ..cmd }
    }

    /// Acro: the rates that turn the drone toward the lean that gives `a_h` (and the yaw rate
    /// the yaw stick asks), and the throttle that gives the thrust.
    fn acro_sticks(&self, st: &Sticks, obs: &Observation, a_h: Vec2) -> Sticks {
        let s = obs.state;
        let climb = self.p.climb_rate_mps(st.throttle);
        let a_z = converter_climb_accel_mps2(&self.p, climb, s.velocity.z);
        let drag = self.drag * s.velocity * s.velocity.abs();
        let mut f = self.mass_kg * (a_h.extend(a_z) + Vec3::Z * GRAVITY_MPS2) + drag;
        f.z = f.z.max(0.2 * self.mass_kg * GRAVITY_MPS2);
        let q_want = attitude_from_thrust_dir(f.normalize(), s.yaw());
        let mut q_err = s.attitude.inverse() * q_want;
        if q_err.w < 0.0 {
            q_err = -q_err;
        }
        let e = Vec3::new(q_err.x, q_err.y, q_err.z) * 2.0;
        let yaw_rate_world = -st.yaw * self.p.max_yaw_rate_dps.to_radians();
        let mut rates = Vec3::new(e.x * self.p.att_p, e.y * self.p.att_p, 0.0)
            + s.attitude.inverse() * Vec3::new(0.0, 0.0, yaw_rate_world);
        let max = self.p.max_rate_dps.to_radians();
        rates = rates.clamp(Vec3::splat(-max), Vec3::splat(max));
        let body_z = s.attitude * Vec3::Z;
        let collective = f.dot(body_z).max(0.0);
        let idle = crate::control::ACRO_IDLE_FRACTION * self.max_thrust_n;
        let u = ((collective / 4.0 - idle) / (self.max_thrust_n - idle)).clamp(0.0, 1.0);
        Sticks {
            roll: self.acro.roll.stick_for(rates.x.to_degrees()),
            pitch: self.acro.pitch.stick_for(rates.y.to_degrees()),
            yaw: self.acro.yaw.stick_for(-rates.z.to_degrees()),
            throttle: 2.0 * u - 1.0,
        }
    }
}

/// A pilot flown in another mode through [`ModeSticks`]. Its name is the inner pilot's.
pub struct InMode<P> {
    pilot: P,
    sticks: Option<ModeSticks>,
}

impl<P: Pilot> InMode<P> {
    /// `pilot` flown in `sim`'s flight mode (in position hold, unchanged).
    pub fn new(pilot: P, airframe: &Airframe, sim: &SimConfig) -> Self {
        Self {
            pilot,
            sticks: ModeSticks::new(airframe, sim),
        }
    }

    /// The pilot inside.
    pub fn inner(&self) -> &P {
        &self.pilot
    }
}

impl<P: Pilot> Pilot for InMode<P> {
    fn name(&self) -> &str {
        self.pilot.name()
    }

    fn command(&mut self, obs: &Observation) -> Command {
        let cmd = self.pilot.command(obs);
        match &self.sticks {
            Some(m) => m.convert(cmd, obs),
            None => cmd,
        }
    }
}
