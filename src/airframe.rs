//! Airframe parameters: the physical quadrotor and its flight-controller tuning, read from one
//! RON file under `assets/airframes/`. Every field carries its unit in its name.

use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Rotor spin direction seen from above.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Spin {
    /// Counter-clockwise: its drag torque on the body is clockwise (negative yaw).
    Ccw,
    /// Clockwise: its drag torque on the body is counter-clockwise (positive yaw).
    Cw,
}

impl Spin {
    /// Sign of the yaw torque this rotor's drag applies to the body (+1 = CCW torque).
    pub fn body_torque_sign(self) -> f32 {
        match self {
            Spin::Ccw => -1.0,
            Spin::Cw => 1.0,
        }
    }
}

/// One rotor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rotor {
    /// Hub position in the body frame (x forward, y left, z up), m.
    pub position_m: [f32; 3],
    /// Spin direction.
    pub spin: Spin,
}

/// The quadrotor: mass properties, rotors, motors and drag.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Airframe {
    /// Name shown in menus.
    pub name: String,
    /// Where the numbers come from.
    #[serde(default)]
    pub source: String,
    /// Take-off mass, kg.
    pub mass_kg: f32,
    /// Principal moments of inertia about body x, y, z, kg·m².
    pub inertia_kgm2: [f32; 3],
    /// Collision box (full size along body x, y, z), m.
    pub body_size_m: [f32; 3],
    /// Propeller radius, m (used for the span and the take-off clearance).
    pub prop_radius_m: f32,
    /// The four rotors.
    pub rotors: [Rotor; 4],
    /// Maximum static thrust of one rotor, N.
    pub max_thrust_per_rotor_n: f32,
    /// First-order motor time constant (thrust response), s.
    pub motor_time_constant_s: f32,
    /// Rotor drag torque per unit thrust, N·m/N.
    pub yaw_moment_per_thrust_m: f32,
    /// Quadratic body drag along body x, y, z: force = −c·v·|v|, N/(m/s)².
    pub drag_n_per_mps2: [f32; 3],
    /// Rotational damping: torque = −c·ω, N·m/(rad/s).
    pub angular_drag_nm_per_radps: f32,
    /// Impact speed above which a collision is a crash, m/s.
    pub crash_speed_mps: f32,
    /// Flight-controller tuning and limits.
    pub controller: ControllerParams,
    /// How a motor's PWM command becomes thrust, for an outside autopilot (ArduPilot) that
    /// drives the motors itself; the built-in controller commands thrust directly. (Left out
    /// of the content hash when it is the default, so replays recorded before it existed
    /// still match.)
    #[serde(default, skip_serializing_if = "EscParams::is_default")]
    pub esc: EscParams,
}

/// The speed controllers and motors seen from an autopilot's PWM outputs, in ArduPilot's
/// own terms (its `MOT_*` parameters), so the same numbers go into ArduPilot's parameter
/// file and into the sim: command `c = (pwm − pwm_min) / (pwm_max − pwm_min)`; below
/// `spin_min` the props idle with no thrust; above, `x = (c − spin_min) / (spin_max − spin_min)`
/// gives thrust `max · ((1 − expo)·x + expo·x²)`, the curve ArduPilot linearises.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EscParams {
    /// PWM at zero command, µs (MOT_PWM_MIN).
    pub pwm_min_us: u16,
    /// PWM at full command, µs (MOT_PWM_MAX).
    pub pwm_max_us: u16,
    /// Command fraction where thrust starts (MOT_SPIN_MIN).
    pub spin_min: f32,
    /// Command fraction that gives full thrust (MOT_SPIN_MAX).
    pub spin_max: f32,
    /// Curvature of thrust against command, 0 = linear, 1 = quadratic (MOT_THST_EXPO).
    pub thrust_expo: f32,
}

impl Default for EscParams {
    /// ArduPilot's defaults for a copter (and its SITL parameter file's expo).
    fn default() -> Self {
        Self {
            pwm_min_us: 1000,
            pwm_max_us: 2000,
            spin_min: 0.15,
            spin_max: 0.95,
            thrust_expo: 0.65,
        }
    }
}

impl EscParams {
    /// True for ArduPilot's defaults ([`EscParams::default`]).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// Fraction of full thrust (0..1) that a PWM pulse of `pwm_us` µs gives; out-of-range
    /// pulses are clamped.
    pub fn thrust_fraction(&self, pwm_us: u16) -> f32 {
        let span = (self.pwm_max_us.saturating_sub(self.pwm_min_us)).max(1) as f32;
        let c = ((pwm_us as f32 - self.pwm_min_us as f32) / span).clamp(0.0, 1.0);
        let x = ((c - self.spin_min) / (self.spin_max - self.spin_min).max(1e-3)).clamp(0.0, 1.0);
        (1.0 - self.thrust_expo) * x + self.thrust_expo * x * x
    }
}

/// Flight-controller limits and gains (ArduPilot Loiter / PX4 Position defaults where they exist).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerParams {
    /// Horizontal speed at full stick in position hold, m/s (ArduPilot LOIT_SPEED 12.5).
    pub max_speed_mps: f32,
    /// Horizontal acceleration limit of the shaped target, m/s² (LOIT_ACC_MAX 5).
    pub max_accel_mps2: f32,
    /// Braking acceleration when the sticks centre, m/s² (LOIT_BRK_ACCEL 2.5).
    pub brake_accel_mps2: f32,
    /// Jerk limit of the shaped target, m/s³ (LOIT_BRK_JERK 5; PX4 MPC_JERK_MAX 8).
    pub max_jerk_mps3: f32,
    /// Climb rate at full stick, m/s (PILOT_SPEED_UP 2.5).
    pub max_climb_mps: f32,
    /// Descent rate at full stick, m/s.
    pub max_descent_mps: f32,
    /// Vertical acceleration limit, m/s² (PILOT_ACCEL_Z 2.5).
    pub max_accel_z_mps2: f32,
    /// Yaw rate at full stick, deg/s.
    pub max_yaw_rate_dps: f32,
    /// Lean-angle limit, deg (PX4 MPC_TILTMAX_AIR 45).
    pub max_tilt_deg: f32,
    /// Lean angle at full stick in angle mode, deg.
    pub angle_mode_max_tilt_deg: f32,
    /// Take-off target height above the ground, m.
    pub takeoff_height_m: f32,
    /// Take-off climb rate, m/s.
    pub takeoff_speed_mps: f32,
    /// Landing descent rate, m/s.
    pub land_speed_mps: f32,
    /// Largest distance the position target may lead the drone, m.
    pub leash_m: f32,
    /// Position loop gain, (m/s)/m.
    pub pos_p: f32,
    /// Velocity loop gain, (m/s²)/(m/s).
    pub vel_p: f32,
    /// Velocity loop integral gain, (m/s²)/m.
    pub vel_i: f32,
    /// Attitude loop gain, (rad/s)/rad.
    pub att_p: f32,
    /// Yaw attitude loop gain, (rad/s)/rad.
    pub yaw_p: f32,
    /// Body-rate loop gain, (rad/s²)/(rad/s).
    pub rate_p: f32,
    /// Largest commanded body rate, deg/s.
    pub max_rate_dps: f32,
    /// How horizontal sticks act in position hold (left out of the content hash when it is
    /// the default, as [`Airframe::esc`] is).
    #[serde(default, skip_serializing_if = "StickResponse::is_default")]
    pub stick_response: StickResponse,
}

/// How the horizontal sticks act in position hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum StickResponse {
    /// A stick asks for a velocity (its share of `max_speed_mps`), reached under the
    /// acceleration and jerk limits: quick, and what the bots were tuned on.
    #[default]
    Velocity,
    /// ArduPilot Loiter's own model (`AC_Loiter`): a stick asks for a lean angle (its share of
    /// ⅔ of `max_tilt_deg`), i.e. an acceleration g·tan(angle), against a drag that grows with
    /// speed (full stick = `max_speed_mps`), with braking at up to `brake_accel_mps2` one second
    /// after the sticks centre. Slower to answer, as the real autopilot is.
    Loiter,
}

impl StickResponse {
    /// True for [`StickResponse::Velocity`], the default.
    pub fn is_default(&self) -> bool {
        *self == Self::Velocity
    }
}

impl ControllerParams {
    /// The vertical speed a throttle stick (−1..1) asks for, m/s: full up climbs at
    /// `max_climb_mps`, full down descends at `max_descent_mps`.
    pub fn climb_rate_mps(&self, throttle: f32) -> f32 {
        if throttle >= 0.0 {
            throttle * self.max_climb_mps
        } else {
            throttle * self.max_descent_mps
        }
    }
}

/// Errors reading an airframe file.
#[derive(Debug, thiserror::Error)]
pub enum AirframeError {
    /// The file could not be read.
    #[error("{path}: cannot read airframe: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file is not valid RON for the schema (`path:line:col: message`).
    #[error(transparent)]
    Syntax(#[from] crate::files::SyntaxError),
    /// A value is physically impossible.
    #[error("{path}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// The default airframe shipped in `assets/airframes/iris.ron`, embedded so the core never
/// needs the file system to get one.
pub const DEFAULT_AIRFRAME_RON: &str = include_str!("../assets/airframes/iris.ron");

impl Airframe {
    /// Parses RON text; `path` is used only in messages.
    pub fn from_ron_str(text: &str, path: &Path) -> Result<Self, AirframeError> {
        let a: Airframe = crate::files::parse_ron(text, path)?;
        a.validate().map_err(|message| AirframeError::Invalid {
            path: path.to_owned(),
            message,
        })?;
        Ok(a)
    }

    /// Reads an airframe file.
    pub fn load(path: &Path) -> Result<Self, AirframeError> {
        let text = std::fs::read_to_string(path).map_err(|source| AirframeError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_ron_str(&text, path)
    }

    /// The built-in default airframe (the ArduPilot SITL Iris).
    pub fn default_iris() -> Self {
        Self::from_ron_str(DEFAULT_AIRFRAME_RON, Path::new("assets/airframes/iris.ron"))
            .expect("the embedded airframe is valid (checked by a test)")
    }

    fn validate(&self) -> Result<(), String> {
        let pos = |v: f32| v.is_finite() && v > 0.0;
        if !pos(self.mass_kg) || !self.inertia_kgm2.iter().all(|&v| pos(v)) {
            return Err("mass and inertia must be positive".into());
        }
        if !self.body_size_m.iter().all(|&v| pos(v)) || !pos(self.prop_radius_m) {
            return Err("body size and prop radius must be positive".into());
        }
        if !pos(self.max_thrust_per_rotor_n) || !pos(self.motor_time_constant_s) {
            return Err("max thrust and motor time constant must be positive".into());
        }
        let hover_fraction = self.hover_throttle();
        if hover_fraction >= 0.9 {
            return Err(format!(
                "the rotors cannot lift the airframe (hover needs {:.0} % thrust)",
                hover_fraction * 100.0
            ));
        }
        if !pos(self.crash_speed_mps) {
            return Err("crash speed must be positive".into());
        }
        let e = &self.esc;
        let esc_ok = e.pwm_max_us > e.pwm_min_us
            && (0.0..1.0).contains(&e.spin_min)
            && e.spin_min < e.spin_max
            && e.spin_max <= 1.0
            && (0.0..=1.0).contains(&e.thrust_expo);
        if !esc_ok {
            return Err(
                "esc: need pwm_min_us < pwm_max_us, 0 ≤ spin_min < spin_max ≤ 1, 0 ≤ thrust_expo ≤ 1"
                    .into(),
            );
        }
        Ok(())
    }

    /// Rotor hub positions, body frame, m.
    pub fn rotor_positions(&self) -> [Vec3; 4] {
        self.rotors.map(|r| Vec3::from(r.position_m))
    }

    /// Largest horizontal extent: rotor tip to rotor tip across the frame, m.
    pub fn span_m(&self) -> f32 {
        let arm = self
            .rotors
            .iter()
            .map(|r| Vec3::new(r.position_m[0], r.position_m[1], 0.0).length())
            .fold(0.0, f32::max);
        2.0 * (arm + self.prop_radius_m)
    }

    /// A stable hash of the airframe's content (for replay files).
    pub fn content_hash(&self) -> crate::hash::AirframeHash {
        crate::hash::AirframeHash(crate::hash::of_ron(self))
    }

    /// Fraction of full thrust needed to hover.
    pub fn hover_throttle(&self) -> f32 {
        self.mass_kg * crate::physics::GRAVITY_MPS2 / (4.0 * self.max_thrust_per_rotor_n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_esc_curve_is_ardupilots_thrust_curve() {
        let e = EscParams::default();
        assert_eq!(e.thrust_fraction(1000), 0.0);
        // At spin_min the props idle with no thrust; at spin_max they give full thrust.
        assert_eq!(e.thrust_fraction(1150), 0.0);
        assert_eq!(e.thrust_fraction(1950), 1.0);
        assert_eq!(e.thrust_fraction(2100), 1.0);
        // Half way between them: (1 − 0.65)·0.5 + 0.65·0.25.
        assert!((e.thrust_fraction(1550) - 0.3375).abs() < 1e-6);
        let mut last = 0.0;
        for pwm in (1150..=1950).step_by(10) {
            let f = e.thrust_fraction(pwm);
            assert!(f >= last);
            last = f;
        }
        assert_eq!(Airframe::default_iris().esc, e);
    }
}
