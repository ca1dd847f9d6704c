//! The flight controller: arming state machine and the cascade
//! position → velocity → attitude → body rate → motor mixing (with saturation).
//!
//! Pure and deterministic: it reads only the state and command it is given.

use super::{
    AcroRates, Command, DroneState, FlightEvent, FlightMode, FlightPhase, Sticks, TakeoffRefusal,
};
use crate::airframe::{Airframe, ControllerParams, StickResponse};
use crate::physics::GRAVITY_MPS2;
use glam::{Mat3, Mat4, Quat, Vec2, Vec3, Vec4};

/// Free height above the drone needed to take off, beyond the take-off height, m.
const TAKEOFF_CLEARANCE_M: f32 = 0.5;

/// The horizontal velocity position hold's sticks ask for, m/s: pitch forward and roll to the
/// right in the frame of heading `yaw_rad`, the stick pair limited to full deflection, scaled
/// by the top speed.
pub fn stick_velocity_mps(p: &ControllerParams, yaw_rad: f32, st: &Sticks) -> Vec2 {
    let fwd = Vec2::new(yaw_rad.cos(), yaw_rad.sin());
    let left = Vec2::new(-fwd.y, fwd.x);
    let mut stick = Vec2::new(st.pitch, st.roll);
    if stick.length() > 1.0 {
        stick = stick.normalize();
    }
    (fwd * stick.x - left * stick.y) * p.max_speed_mps
}

/// One step of position hold's target shaping with the `Velocity` stick response: the
/// velocity target (m/s) moves toward the sticks' velocity ([`stick_velocity_mps`] in the
/// frame of `yaw_tgt_rad`, `vz_des_mps` up) at the shaper's gain (`SHAPER_GAIN_PER_S`), its
/// acceleration (m/s²) limited to the horizontal (braking with centred sticks) and vertical
/// maxima and changed at most at the jerk limit. The controller flies this; the gaze bot plays
/// the same response forward to predict it (one implementation, so the two cannot part).
pub fn shape_velocity_response(
    p: &ControllerParams,
    yaw_tgt_rad: f32,
    st: &Sticks,
    vz_des_mps: f32,
    vel_tgt_mps: &mut Vec3,
    acc_tgt_mps2: &mut Vec3,
    dt_s: f32,
) {
    let a_des_z = ((vz_des_mps - vel_tgt_mps.z) * SHAPER_GAIN_PER_S)
        .clamp(-p.max_accel_z_mps2, p.max_accel_z_mps2);
    let jerk_step = p.max_jerk_mps3 * dt_s;
    let v_des_h = stick_velocity_mps(p, yaw_tgt_rad, st);
    let h_limit = if Vec2::new(st.pitch, st.roll).length() < 0.02 {
        p.brake_accel_mps2
    } else {
        p.max_accel_mps2
    };
    let a_des_h =
        ((v_des_h - vel_tgt_mps.truncate()) * SHAPER_GAIN_PER_S).clamp_length_max(h_limit);
    let a_des = a_des_h.extend(a_des_z);
    *acc_tgt_mps2 += (a_des - *acc_tgt_mps2).clamp_length_max(jerk_step);
    *vel_tgt_mps += *acc_tgt_mps2 * dt_s;
}

/// Free height above the drone's centre a take-off needs, m: the take-off height plus a
/// margin. Below it the controller refuses ([`TakeoffRefusal::Blocked`]); `track check` asks
/// the same of the start pad.
pub fn takeoff_headroom_needed_m(p: &ControllerParams) -> f32 {
    p.takeoff_height_m + TAKEOFF_CLEARANCE_M
}

/// Gain of the target-velocity shaper, 1/s: position hold's velocity target moves toward the
/// sticks' velocity at this rate, within the acceleration and jerk limits.
const SHAPER_GAIN_PER_S: f32 = 2.0;
/// Largest magnitude of the velocity integrator, m.
const VEL_INTEGRAL_LIMIT_M: f32 = 1.0;
/// Largest yaw lead of the yaw target over the drone, rad.
pub const YAW_LEASH_RAD: f32 = 0.6;
/// Time on the ground, slow, before a landing counts as touched down, s.
const TOUCHDOWN_TIME_S: f32 = 0.4;
/// Loiter's lean-angle limit as a share of the tilt limit (LOIT_ANG_MAX 0: ⅔ of ANGLE_MAX).
const LOITER_ANGLE_SHARE: f32 = 2.0 / 3.0;
/// Loiter: the attitude's input-shaping time constant (ATC_INPUT_TC), s.
const LOITER_INPUT_TC_S: f32 = 0.15;
/// Loiter: delay before braking once the sticks centre (LOIT_BRK_DELAY), s.
const LOITER_BRAKE_DELAY_S: f32 = 1.0;
/// Smallest collective fraction of hover thrust when flying.
const MIN_THRUST_FRACTION: f32 = 0.2;
/// A drone this slow, m/s, with its position target this far ahead, m, for this long, s, is
/// held by a solid: the target is drawn back to it (ArduPilot's position controller does the
/// same when its output saturates), so that it stops leaning into what holds it.
const BLOCKED_SPEED_MPS: f32 = 0.3;
/// See [`BLOCKED_SPEED_MPS`].
const BLOCKED_LEAD_M: f32 = 0.5;
/// See [`BLOCKED_SPEED_MPS`].
const BLOCKED_AFTER_S: f32 = 0.7;

/// Acro: each motor's thrust at idle (armed, zero throttle), share of its full thrust
/// (Betaflight's default `dshot_idle_value` 5.5 %).
pub const ACRO_IDLE_FRACTION: f32 = 0.055;

/// The autopilot. One instance per drone; call [`FlightController::update`] every sim step.
#[derive(Debug, Clone)]
pub struct FlightController {
    p: ControllerParams,
    mode: FlightMode,
    acro: AcroRates,
    mass_kg: f32,
    inertia: Vec3,
    drag: Vec3,
    max_thrust_n: f32,
    /// Maps [T, τx, τy, τz] to the four rotor thrusts.
    mixer_inv: Mat4,
    phase: FlightPhase,
    pos_tgt: Vec3,
    vel_tgt: Vec3,
    acc_tgt: Vec3,
    yaw_tgt: f32,
    vel_integral: Vec3,
    takeoff_z: f32,
    touchdown_s: f32,
    /// Loiter model: the lean-angle acceleration as the attitude would follow it, m/s².
    loiter_accel: Vec2,
    /// Loiter model: the braking deceleration being applied, m/s².
    loiter_brake: f32,
    /// Loiter model: time since the horizontal sticks centred, s.
    loiter_centred_s: f32,
    /// How long the drone has been held short of its position target, s.
    blocked_s: f32,
}

impl FlightController {
    /// A disarmed controller for this airframe.
    pub fn new(airframe: &Airframe, mode: FlightMode) -> Self {
        let rotors = airframe.rotor_positions();
        let k = airframe.yaw_moment_per_thrust_m;
        let col = |i: usize| {
            let r = rotors[i];
            Vec4::new(
                1.0,
                r.y,
                -r.x,
                airframe.rotors[i].spin.body_torque_sign() * k,
            )
        };
        let mixer = Mat4::from_cols(col(0), col(1), col(2), col(3));
        Self {
            p: airframe.controller.clone(),
            mode,
            acro: AcroRates::default(),
            mass_kg: airframe.mass_kg,
            inertia: Vec3::from(airframe.inertia_kgm2),
            drag: Vec3::from(airframe.drag_n_per_mps2),
            max_thrust_n: airframe.max_thrust_per_rotor_n,
            mixer_inv: mixer.inverse(),
            phase: FlightPhase::Disarmed,
            pos_tgt: Vec3::ZERO,
            vel_tgt: Vec3::ZERO,
            acc_tgt: Vec3::ZERO,
            yaw_tgt: 0.0,
            vel_integral: Vec3::ZERO,
            takeoff_z: 0.0,
            touchdown_s: 0.0,
            loiter_accel: Vec2::ZERO,
            loiter_brake: 0.0,
            loiter_centred_s: 0.0,
            blocked_s: 0.0,
        }
    }

    /// The same controller with these acro rates (read only in [`FlightMode::Acro`]).
    pub fn with_acro_rates(mut self, rates: AcroRates) -> Self {
        self.acro = rates;
        self
    }

    /// The acro rates in use.
    pub fn acro_rates(&self) -> &AcroRates {
        &self.acro
    }

    /// The current phase.
    pub fn phase(&self) -> FlightPhase {
        self.phase
    }

    /// The current flight mode.
    pub fn mode(&self) -> FlightMode {
        self.mode
    }

    /// The position target being held, m (meaningful when flying in position hold).
    pub fn position_target(&self) -> Vec3 {
        self.pos_tgt
    }

    /// Takes the drone over from an outside autopilot that was flying it in `phase` (it
    /// stopped answering): one in the air is landed where it is, one on the ground stays
    /// as it was. Returns [`FlightEvent::LandingStarted`] when it lands it.
    pub fn take_over(&mut self, s: &DroneState, phase: FlightPhase) -> Option<FlightEvent> {
        self.reset_targets(s);
        match phase {
            FlightPhase::TakingOff | FlightPhase::Flying | FlightPhase::Landing => {
                self.phase = FlightPhase::Landing;
                self.touchdown_s = 0.0;
                Some(FlightEvent::LandingStarted)
            }
            other => {
                self.phase = other;
                None
            }
        }
    }

    /// Stops the motors for good (called by the sim on a crash).
    pub fn crash(&mut self) -> Option<FlightEvent> {
        self.phase.crash()
    }

    /// One control step of `dt_s`. `headroom_m` is asked only when a take-off is requested and
    /// returns the free height above the drone, m. Returns the commanded thrust of each rotor, N
    /// (within 0..max), and what happened.
    pub fn update(
        &mut self,
        cmd: &Command,
        s: &DroneState,
        dt_s: f32,
        headroom_m: impl FnOnce() -> f32,
    ) -> ([f32; 4], Option<FlightEvent>) {
        let sticks = cmd.sticks.clamped();
        let mut event = None;
        if cmd.toggle_arm {
            event = self.toggle(s, headroom_m);
        }
        match self.phase {
            FlightPhase::Disarmed | FlightPhase::Crashed => {
                self.reset_targets(s);
                return ([0.0; 4], event);
            }
            FlightPhase::TakingOff => {
                let rising =
                    (self.takeoff_z - self.pos_tgt.z).clamp(0.0, self.p.takeoff_speed_mps * dt_s);
                self.pos_tgt.z += rising;
                self.vel_tgt = Vec3::new(
                    0.0,
                    0.0,
                    if rising > 0.0 {
                        self.p.takeoff_speed_mps
                    } else {
                        0.0
                    },
                );
                self.acc_tgt = Vec3::ZERO;
                if (s.position.z - self.takeoff_z).abs() < 0.15 && s.velocity.length() < 0.5 {
                    self.phase = FlightPhase::Flying;
                    event = event.or(Some(FlightEvent::Airborne));
                }
            }
            FlightPhase::Flying | FlightPhase::Landing => {
                if self.phase == FlightPhase::Landing {
                    let h = Sticks {
                        throttle: 0.0,
                        yaw: 0.0,
                        ..sticks
                    };
                    self.shape_targets(&h, s, dt_s, Some(-self.p.land_speed_mps));
                    let slow = s.velocity.z.abs() < 0.3;
                    if (s.on_ground || s.height_m < 0.12) && slow {
                        self.touchdown_s += dt_s;
                    } else {
                        self.touchdown_s = 0.0;
                    }
                    if self.touchdown_s >= TOUCHDOWN_TIME_S {
                        self.phase = FlightPhase::Disarmed;
                        self.reset_targets(s);
                        return ([0.0; 4], Some(FlightEvent::Landed));
                    }
                } else if self.mode == FlightMode::PositionHold {
                    self.shape_targets(&sticks, s, dt_s, None);
                    self.relax_if_blocked(s, dt_s);
                }
            }
        }
        if self.mode == FlightMode::Acro && self.phase == FlightPhase::Flying {
            return (self.acro_thrusts(&sticks, s), event);
        }
        let yaw_rate = if self.phase == FlightPhase::Flying {
            -sticks.yaw * self.p.max_yaw_rate_dps.to_radians()
        } else {
            0.0
        };
        self.yaw_tgt = wrap_angle(self.yaw_tgt + yaw_rate * dt_s);
        let yaw_err = wrap_angle(self.yaw_tgt - s.yaw());
        if yaw_err.abs() > YAW_LEASH_RAD {
            self.yaw_tgt = wrap_angle(s.yaw() + YAW_LEASH_RAD * yaw_err.signum());
        }

        let (q_des, collective_n) =
            if self.mode == FlightMode::Angle && self.phase == FlightPhase::Flying {
                self.angle_mode_attitude(&sticks, s)
            } else {
                self.position_attitude(s, dt_s)
            };
        let rates = self.attitude_to_rates(s, q_des, yaw_rate);
        let torque = self.rates_to_torque(s, rates);
        (self.mix(collective_n, torque, 0.0, true), event)
    }

    /// Acro: the sticks' body rates through the rate loop, the throttle as collective thrust
    /// (−1 = idle … +1 = all four rotors at full thrust). Targets follow the drone, so that a
    /// landing (or a switch of mode) starts from where it is.
    fn acro_thrusts(&mut self, st: &Sticks, s: &DroneState) -> [f32; 4] {
        self.reset_targets(s);
        let rates = self.acro.body_rates_radps(st.roll, st.pitch, st.yaw);
        let torque = self.rates_to_torque(s, rates);
        let idle = ACRO_IDLE_FRACTION * self.max_thrust_n;
        let throttle = 0.5 * (st.throttle + 1.0);
        let collective = 4.0 * (idle + throttle * (self.max_thrust_n - idle));
        self.mix(collective, torque, idle, self.acro.air_mode)
    }

    fn toggle(&mut self, s: &DroneState, headroom_m: impl FnOnce() -> f32) -> Option<FlightEvent> {
        match self.phase {
            FlightPhase::Disarmed => {
                if s.tilt() > 30f32.to_radians() {
                    return Some(FlightEvent::TakeoffRefused(TakeoffRefusal::NotLevel));
                }
                if s.velocity.length() > 0.5 {
                    return Some(FlightEvent::TakeoffRefused(TakeoffRefusal::Moving));
                }
                let headroom = headroom_m();
                if headroom < takeoff_headroom_needed_m(&self.p) {
                    return Some(FlightEvent::TakeoffRefused(TakeoffRefusal::Blocked {
                        headroom_m: headroom,
                    }));
                }
                self.reset_targets(s);
                self.takeoff_z = s.position.z - s.height_m + self.p.takeoff_height_m;
                self.phase = FlightPhase::TakingOff;
                Some(FlightEvent::TakeoffStarted)
            }
            FlightPhase::TakingOff | FlightPhase::Flying => {
                self.phase = FlightPhase::Landing;
                self.touchdown_s = 0.0;
                if self.mode != FlightMode::PositionHold {
                    // Landing always holds position: start from where the drone is.
                    self.reset_targets(s);
                }
                Some(FlightEvent::LandingStarted)
            }
            FlightPhase::Landing | FlightPhase::Crashed => None,
        }
    }

    /// Draws the targets back to a drone that a solid holds short of them (slow, the target
    /// far ahead, for [`BLOCKED_AFTER_S`]): the velocity target and the integrator are
    /// cleared and the position target put at the drone, so it hovers where it is held
    /// instead of leaning into the solid; the sticks move it again from there.
    fn relax_if_blocked(&mut self, s: &DroneState, dt: f32) {
        let lead = (self.pos_tgt - s.position).length();
        if s.velocity.length() < BLOCKED_SPEED_MPS && lead > BLOCKED_LEAD_M {
            self.blocked_s += dt;
        } else {
            self.blocked_s = 0.0;
        }
        if self.blocked_s >= BLOCKED_AFTER_S {
            let yaw = self.yaw_tgt;
            self.reset_targets(s);
            self.yaw_tgt = yaw;
            self.blocked_s = 0.0;
        }
    }

    fn reset_targets(&mut self, s: &DroneState) {
        self.pos_tgt = s.position;
        self.vel_tgt = Vec3::ZERO;
        self.acc_tgt = Vec3::ZERO;
        self.yaw_tgt = s.yaw();
        self.vel_integral = Vec3::ZERO;
        self.loiter_accel = Vec2::ZERO;
        self.loiter_brake = 0.0;
        self.loiter_centred_s = 0.0;
    }

    /// Moves the position/velocity/acceleration targets toward what the sticks ask, with the
    /// Loiter acceleration and jerk limits. `vz_override` forces a vertical speed (landing).
    fn shape_targets(&mut self, st: &Sticks, s: &DroneState, dt: f32, vz_override: Option<f32>) {
        let p = self.p.clone();
        let yaw = self.yaw_tgt;
        let fwd = Vec2::new(yaw.cos(), yaw.sin());
        let left = Vec2::new(-fwd.y, fwd.x);
        let mut stick = Vec2::new(st.pitch, st.roll);
        if stick.length() > 1.0 {
            stick = stick.normalize();
        }
        let vz_des = vz_override.unwrap_or(p.climb_rate_mps(st.throttle));
        let a_des_z = ((vz_des - self.vel_tgt.z) * SHAPER_GAIN_PER_S)
            .clamp(-p.max_accel_z_mps2, p.max_accel_z_mps2);
        let jerk_step = p.max_jerk_mps3 * dt;
        if p.stick_response == StickResponse::Loiter {
            let (v_h, a_h) = self.loiter_velocity(fwd, left, stick, dt);
            self.acc_tgt.z += (a_des_z - self.acc_tgt.z).clamp(-jerk_step, jerk_step);
            self.vel_tgt = v_h.extend(self.vel_tgt.z + self.acc_tgt.z * dt);
            self.acc_tgt = a_h.extend(self.acc_tgt.z);
        } else {
            shape_velocity_response(
                &p,
                yaw,
                st,
                vz_des,
                &mut self.vel_tgt,
                &mut self.acc_tgt,
                dt,
            );
        }
        self.pos_tgt += self.vel_tgt * dt;
        let lead = self.pos_tgt - s.position;
        if lead.length() > p.leash_m {
            self.pos_tgt = s.position + lead.normalize() * p.leash_m;
        }
    }

    /// ArduPilot Loiter's pilot model (`AC_Loiter::calc_desired_velocity`): the horizontal
    /// velocity target after one step and the feed-forward acceleration, m/s and m/s².
    fn loiter_velocity(&mut self, fwd: Vec2, left: Vec2, stick: Vec2, dt: f32) -> (Vec2, Vec2) {
        let p = self.p.clone();
        let angle_max = (p.max_tilt_deg * LOITER_ANGLE_SHARE).to_radians();
        let pilot_accel_max = GRAVITY_MPS2 * angle_max.tan();
        // Lean angles from the sticks, and the acceleration they give at constant height.
        let (pitch, roll) = (stick.x * angle_max, stick.y * angle_max);
        let a_fwd = GRAVITY_MPS2 * pitch.tan();
        let a_right = GRAVITY_MPS2 * roll.tan() / pitch.cos();
        // Not limited to `max_accel_mps2`: Loiter's drag balances the lean angle's
        // acceleration so that full stick settles at `max_speed_mps`.
        let wanted = fwd * a_fwd - left * a_right;
        // The attitude follows the sticks with the input shaping's time constant.
        let follow = 1.0 - (-dt / LOITER_INPUT_TC_S).exp();
        self.loiter_accel += (wanted - self.loiter_accel) * follow;
        let centred = stick.length() < 0.02;
        self.loiter_centred_s = if centred {
            self.loiter_centred_s + dt
        } else {
            0.0
        };
        let mut v = self.vel_tgt.truncate() + self.loiter_accel * dt;
        let speed = v.length();
        let mut brake_ff = Vec2::ZERO;
        if speed > 0.0 {
            let dir = v / speed;
            let drag = pilot_accel_max * speed / p.max_speed_mps;
            let target = if centred && self.loiter_centred_s > LOITER_BRAKE_DELAY_S {
                sqrt_controller(speed, p.vel_p * 0.5, p.max_jerk_mps3)
                    .clamp(0.0, p.brake_accel_mps2)
            } else {
                0.0
            };
            let jerk = p.max_jerk_mps3 * dt;
            self.loiter_brake += (target - self.loiter_brake).clamp(-jerk, jerk);
            brake_ff = dir * self.loiter_brake;
            v = dir * (speed - (drag + self.loiter_brake) * dt).max(0.0);
        }
        (
            v.clamp_length_max(p.max_speed_mps),
            self.loiter_accel - brake_ff,
        )
    }

    /// Position and velocity loops: desired attitude and collective thrust (N).
    fn position_attitude(&mut self, s: &DroneState, dt: f32) -> (Quat, f32) {
        let p = &self.p;
        let v_cmd = self.vel_tgt + (self.pos_tgt - s.position) * p.pos_p;
        let v_err = v_cmd - s.velocity;
        self.vel_integral = (self.vel_integral + v_err * dt).clamp_length_max(VEL_INTEGRAL_LIMIT_M);
        let acc = self.acc_tgt + v_err * p.vel_p + self.vel_integral * p.vel_i;
        let drag_ff = self.drag * s.velocity * s.velocity.abs();
        let mut f = self.mass_kg * (acc + Vec3::Z * GRAVITY_MPS2) + drag_ff;
        let min_fz = MIN_THRUST_FRACTION * self.mass_kg * GRAVITY_MPS2;
        f.z = f.z.max(min_fz);
        let max_h = f.z * p.max_tilt_deg.to_radians().tan();
        let fh = f.truncate().clamp_length_max(max_h);
        let f = fh.extend(f.z);
        let q_des = attitude_from_thrust_dir(f.normalize(), self.yaw_tgt);
        let body_z = s.attitude * Vec3::Z;
        let collective = f.dot(body_z).max(0.0);
        (q_des, collective)
    }

    /// Angle mode: sticks are lean angles; throttle is climb rate (altitude hold when centred).
    fn angle_mode_attitude(&mut self, st: &Sticks, s: &DroneState) -> (Quat, f32) {
        let max_tilt = self.p.angle_mode_max_tilt_deg.to_radians();
        let q_des = Quat::from_rotation_z(self.yaw_tgt)
            * Quat::from_rotation_y(st.pitch * max_tilt)
            * Quat::from_rotation_x(st.roll * max_tilt);
        let climb = self.p.climb_rate_mps(st.throttle);
        let az = ((climb - s.velocity.z) * self.p.vel_p)
            .clamp(-self.p.max_accel_z_mps2, self.p.max_accel_z_mps2);
        let cos_tilt = (s.attitude * Vec3::Z).z.max(0.5);
        let collective = self.mass_kg * (GRAVITY_MPS2 + az) / cos_tilt;
        self.reset_targets_keep_yaw(s);
        (q_des, collective)
    }

    fn reset_targets_keep_yaw(&mut self, s: &DroneState) {
        let yaw = self.yaw_tgt;
        self.reset_targets(s);
        self.yaw_tgt = yaw;
    }

    /// Attitude loop: body-rate setpoint, rad/s.
    fn attitude_to_rates(&self, s: &DroneState, q_des: Quat, yaw_rate_ff: f32) -> Vec3 {
        let mut q_err = s.attitude.inverse() * q_des;
        if q_err.w < 0.0 {
            q_err = -q_err;
        }
        let e = Vec3::new(q_err.x, q_err.y, q_err.z) * 2.0;
        let mut rates = Vec3::new(e.x * self.p.att_p, e.y * self.p.att_p, e.z * self.p.yaw_p);
        rates.z += yaw_rate_ff;
        let max = self.p.max_rate_dps.to_radians();
        rates.clamp(Vec3::splat(-max), Vec3::splat(max))
    }

    /// Rate loop: body torque, N·m.
    fn rates_to_torque(&self, s: &DroneState, rates: Vec3) -> Vec3 {
        let w = s.body_rates;
        let ang_acc = (rates - w) * self.p.rate_p;
        self.inertia * ang_acc + w.cross(self.inertia * w)
    }

    /// Motor mixing with saturation: attitude (roll/pitch) first, then collective, yaw last,
    /// each motor within `floor_n`..max (N; the idle thrust in acro, else 0). The collective is
    /// shifted down so that roll and pitch fit under full thrust, and, when `raise` (always
    /// outside acro; air mode in acro), up so that they fit above the floor.
    fn mix(&self, collective_n: f32, torque: Vec3, floor_n: f32, raise: bool) -> [f32; 4] {
        let max = self.max_thrust_n;
        let rp = self.mixer_inv * Vec4::new(collective_n, torque.x, torque.y, 0.0);
        let yaw = self.mixer_inv * Vec4::new(0.0, 0.0, 0.0, torque.z);
        let mut u = rp.to_array();
        // Shift the collective so roll/pitch fit, if they can.
        let (lo, hi) = u
            .iter()
            .fold((f32::MAX, f32::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        if hi - lo <= max - floor_n {
            let shift = if lo < floor_n && raise {
                floor_n - lo
            } else if hi > max {
                max - hi
            } else {
                0.0
            };
            u.iter_mut().for_each(|v| *v += shift);
        }
        // Largest share of the yaw demand that still fits.
        let y = yaw.to_array();
        let mut alpha = 1.0f32;
        for i in 0..4 {
            let t = u[i] + y[i];
            if t > max && y[i] > 0.0 {
                alpha = alpha.min(((max - u[i]) / y[i]).max(0.0));
            } else if t < floor_n && y[i] < 0.0 {
                alpha = alpha.min(((u[i] - floor_n) / -y[i]).max(0.0));
            }
        }
        std::array::from_fn(|i| (u[i] + alpha * y[i]).clamp(floor_n, max))
    }
}

/// The attitude whose body z is `z` (a unit vector, world frame) and whose heading is `yaw`
/// (rad): the lean that points the thrust along `z` without turning.
pub fn attitude_from_thrust_dir(z: Vec3, yaw: f32) -> Quat {
    let xc = Vec3::new(yaw.cos(), yaw.sin(), 0.0);
    let y = z.cross(xc).normalize_or(Vec3::Y);
    let x = y.cross(z);
    Quat::from_mat3(&Mat3::from_cols(x, y, z)).normalize()
}

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f32) -> f32 {
    use std::f32::consts::{PI, TAU};
    let mut a = a % TAU;
    if a > PI {
        a -= TAU;
    } else if a <= -PI {
        a += TAU;
    }
    a
}

/// ArduPilot's `sqrt_controller` without its step limit: proportional near zero, then the
/// square-root curve of a constant deceleration `accel_max`.
fn sqrt_controller(error: f32, p: f32, accel_max: f32) -> f32 {
    if p <= 0.0 || accel_max <= 0.0 {
        return error * p.max(0.0);
    }
    let linear = accel_max / (p * p);
    if error.abs() > linear {
        error.signum() * (2.0 * accel_max * (error.abs() - linear / 2.0)).sqrt()
    } else {
        error * p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn level(z: f32) -> DroneState {
        DroneState {
            position: Vec3::new(0.0, 0.0, z),
            velocity: Vec3::ZERO,
            attitude: Quat::IDENTITY,
            body_rates: Vec3::ZERO,
            height_m: z,
            on_ground: z < 0.1,
        }
    }

    #[test]
    fn mixer_reproduces_hover_and_torques() {
        let a = Airframe::default_iris();
        let fc = FlightController::new(&a, FlightMode::PositionHold);
        let hover = a.mass_kg * GRAVITY_MPS2;
        let u = fc.mix(hover, Vec3::ZERO, 0.0, true);
        let sum: f32 = u.iter().sum();
        assert!((sum - hover).abs() < 1e-3, "sum {sum} vs {hover}");
        // A positive roll torque (right side down) loads the left (+y) rotors.
        let u = fc.mix(hover, Vec3::new(0.2, 0.0, 0.0), 0.0, true);
        assert!(u[1] > u[0] && u[2] > u[3]);
    }

    #[test]
    fn mixer_saturates_within_limits() {
        let a = Airframe::default_iris();
        let fc = FlightController::new(&a, FlightMode::PositionHold);
        for t in [0.0, 10.0, 60.0] {
            let u = fc.mix(t, Vec3::new(5.0, -5.0, 3.0), 0.0, true);
            assert!(
                u.iter()
                    .all(|&v| (0.0..=a.max_thrust_per_rotor_n).contains(&v))
            );
        }
    }

    #[test]
    fn takeoff_refused_under_a_gate() {
        let a = Airframe::default_iris();
        let mut fc = FlightController::new(&a, FlightMode::PositionHold);
        let (_, ev) = fc.update(&Command::toggle(), &level(0.05), 0.0025, || 1.0);
        assert!(matches!(
            ev,
            Some(FlightEvent::TakeoffRefused(TakeoffRefusal::Blocked { .. }))
        ));
        assert_eq!(fc.phase(), FlightPhase::Disarmed);
        let (_, ev) = fc.update(&Command::toggle(), &level(0.05), 0.0025, || f32::INFINITY);
        assert_eq!(ev, Some(FlightEvent::TakeoffStarted));
        assert_eq!(fc.phase(), FlightPhase::TakingOff);
        let (_, ev) = fc.update(&Command::toggle(), &level(0.3), 0.0025, || f32::INFINITY);
        assert_eq!(ev, Some(FlightEvent::LandingStarted));
    }

    #[test]
    fn a_drone_held_by_a_solid_stops_leaning_into_it_and_flies_on_from_there() {
        let a = Airframe::default_iris();
        let dt = 0.0025;
        let mut fc = FlightController::new(&a, FlightMode::PositionHold);
        fc.update(&Command::toggle(), &level(0.05), dt, || f32::INFINITY);
        // Airborne at the take-off height.
        let hover = level(a.controller.takeoff_height_m);
        while fc.phase() != FlightPhase::Flying {
            fc.update(&Command::HOLD, &hover, dt, || f32::INFINITY);
        }
        // Full forward stick against a wall: the drone does not move.
        let push = Command {
            sticks: Sticks {
                pitch: 1.0,
                ..Sticks::CENTER
            },
            ..Command::HOLD
        };
        let (mut drawn_back, mut led) = (0, false);
        let mut at_leash_s = 0.0;
        for _ in 0..(6.0 / dt) as usize {
            fc.update(&push, &hover, dt, || f32::INFINITY);
            let lead = (fc.position_target() - hover.position).length();
            if lead >= a.controller.leash_m - 1e-3 {
                at_leash_s += dt;
            }
            if lead > 0.5 {
                led = true;
            } else if led && lead < 0.05 {
                drawn_back += 1;
                led = false;
            }
        }
        // Without the rule the target would sit at the leash, 2 m into the wall, for good;
        // with it, it is drawn back to the drone every time it has led a held drone by half a
        // metre for 0.7 s.
        assert!(drawn_back >= 3, "drawn back {drawn_back} times");
        assert!(at_leash_s < 3.0, "at the leash for {at_leash_s} s of 6");
        // Once the wall is gone the same stick flies it forward again.
        let mut moving = hover;
        moving.velocity = glam::Vec3::new(1.0, 0.0, 0.0);
        fc.update(&push, &moving, dt, || f32::INFINITY);
        assert!((fc.position_target() - moving.position).x > 0.0);
    }

    #[test]
    fn wrap_angle_range() {
        for a in [-10.0f32, -3.2, 0.0, 3.2, 10.0] {
            let w = wrap_angle(a);
            assert!(w > -std::f32::consts::PI - 1e-6 && w <= std::f32::consts::PI + 1e-6);
            assert!(
                ((w - a) / std::f32::consts::TAU).fract().abs() < 1e-4
                    || ((w - a) / std::f32::consts::TAU).fract().abs() > 1.0 - 1e-4
            );
        }
    }
}
