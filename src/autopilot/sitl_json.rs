//! ArduPilot SITL's "JSON" physics backend, both directions, and its RC input frame.
//!
//! - Servo packets, autopilot → physics (UDP): little-endian `u16 magic, u16 frame_rate_hz,
//!   u32 frame_count, u16 pwm[16]` (magic 18458), or `pwm[32]` (magic 29569).
//! - State, physics → autopilot: one compact JSON line (ArduPilot's parser wants no spaces):
//!   IMU gyro and specific force in body FRD, position and velocity NED from home, the
//!   body-to-NED attitude quaternion.
//! - RC input (UDP): 8 little-endian `u16` PWM values, channels 1–8.
//!
//! Frames: the sim's world is x east, y north, z up with the body x forward, y left, z up
//! (FLU); ArduPilot's are north-east-down and forward-right-down.

use crate::control::{DroneState, Sticks};
use glam::{Mat3, Quat, Vec3};

/// Magic of a 16-channel servo packet.
pub const SERVO_MAGIC_16: u16 = 18458;
/// Magic of a 32-channel servo packet.
pub const SERVO_MAGIC_32: u16 = 29569;

/// One servo packet from the autopilot.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ServoPacket {
    /// The physics rate the autopilot asks for, Hz.
    pub frame_rate_hz: u16,
    /// Its frame counter: a repeat means our reply was lost.
    pub frame_count: u32,
    /// Servo outputs, µs (motors 1–4 first for a quad).
    pub pwm_us: Vec<u16>,
}

/// A datagram that is not a servo packet.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PacketError {
    /// Too short, or a magic number this codec does not know.
    #[error("not an ArduPilot servo packet ({len} bytes, magic {magic})")]
    NotServo {
        /// The datagram's length.
        len: usize,
        /// Its first two bytes, little-endian.
        magic: u16,
    },
}

impl ServoPacket {
    /// Reads one datagram.
    pub fn parse(b: &[u8]) -> Result<ServoPacket, PacketError> {
        let u16_at = |i: usize| u16::from_le_bytes([b[i], b[i + 1]]);
        let magic = if b.len() >= 2 { u16_at(0) } else { 0 };
        let channels = match magic {
            SERVO_MAGIC_16 => 16,
            SERVO_MAGIC_32 => 32,
            _ => 0,
        };
        if channels == 0 || b.len() < 8 + 2 * channels {
            return Err(PacketError::NotServo {
                len: b.len(),
                magic,
            });
        }
        Ok(ServoPacket {
            frame_rate_hz: u16_at(2),
            frame_count: u32::from_le_bytes([b[4], b[5], b[6], b[7]]),
            pwm_us: (0..channels).map(|k| u16_at(8 + 2 * k)).collect(),
        })
    }

    /// The packet as the autopilot sends it (16 channels; for tests and peers).
    pub fn encode16(&self) -> Vec<u8> {
        let mut b = Vec::with_capacity(40);
        b.extend_from_slice(&SERVO_MAGIC_16.to_le_bytes());
        b.extend_from_slice(&self.frame_rate_hz.to_le_bytes());
        b.extend_from_slice(&self.frame_count.to_le_bytes());
        for k in 0..16 {
            b.extend_from_slice(&self.pwm_us.get(k).copied().unwrap_or(0).to_le_bytes());
        }
        b
    }
}

/// World (x east, y north, z up) to NED, as a matrix on vectors.
fn enu_to_ned() -> Mat3 {
    Mat3::from_cols(Vec3::Y, Vec3::X, -Vec3::Z)
}

/// Body FLU to FRD (and back): flip y and z.
fn flu_to_frd(v: Vec3) -> Vec3 {
    Vec3::new(v.x, -v.y, -v.z)
}

/// What the autopilot's sensors are simulated from, in its own frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SitlState {
    /// Sim time, s (the autopilot's clock follows it).
    pub timestamp_s: f64,
    /// Body rates, FRD, rad/s.
    pub gyro_radps: Vec3,
    /// Specific force (acceleration minus gravity), body FRD, m/s² (`[0, 0, −g]` at rest).
    pub accel_body_mps2: Vec3,
    /// Position from home, NED, m.
    pub position_ned_m: Vec3,
    /// Velocity, NED, m/s.
    pub velocity_ned_mps: Vec3,
    /// Body FRD to NED rotation.
    pub attitude: Quat,
}

impl SitlState {
    /// The state of `s` at `t_s`, with `accel_world_mps2` its acceleration (world frame) over
    /// the last step and `home` the world point that is NED (0, 0, 0).
    pub fn of(s: &DroneState, accel_world_mps2: Vec3, home: Vec3, t_s: f64) -> SitlState {
        let m = enu_to_ned();
        let specific_world = accel_world_mps2 + Vec3::Z * crate::physics::GRAVITY_MPS2;
        let r = m * Mat3::from_quat(s.attitude) * Mat3::from_diagonal(Vec3::new(1.0, -1.0, -1.0));
        SitlState {
            timestamp_s: t_s,
            gyro_radps: flu_to_frd(s.body_rates),
            accel_body_mps2: flu_to_frd(s.attitude.inverse() * specific_world),
            position_ned_m: m * (s.position - home),
            velocity_ned_mps: m * s.velocity,
            attitude: Quat::from_mat3(&r).normalize(),
        }
    }

    /// The JSON line the autopilot reads (compact, `\n`-terminated; non-finite values are
    /// sent as 0 rather than breaking its parser).
    pub fn to_json(&self) -> String {
        let n = |v: f32| if v.is_finite() { v } else { 0.0 };
        let v3 = |v: Vec3| format!("[{},{},{}]", n(v.x), n(v.y), n(v.z));
        let q = self.attitude;
        format!(
            "{{\"timestamp\":{},\"imu\":{{\"gyro\":{},\"accel_body\":{}}},\"position\":{},\"velocity\":{},\"quaternion\":[{},{},{},{}]}}\n",
            if self.timestamp_s.is_finite() {
                self.timestamp_s
            } else {
                0.0
            },
            v3(self.gyro_radps),
            v3(self.accel_body_mps2),
            v3(self.position_ned_m),
            v3(self.velocity_ned_mps),
            n(q.w),
            n(q.x),
            n(q.y),
            n(q.z),
        )
    }
}

/// PWM of a centred stick, µs.
pub const RC_MID_US: u16 = 1500;
/// PWM deflection of a stick at full throw, µs.
pub const RC_THROW_US: f32 = 500.0;

/// The eight RC channels a transmitter would send for these sticks, µs: 1 roll (right high),
/// 2 pitch (forward low, as ArduPilot reads a Mode-2 stick), 3 throttle (`throttle_us`, given
/// directly so take-off and arming can set it), 4 yaw (right high), 5 the flight-mode switch,
/// 6–8 centred.
pub fn rc_channels(sticks: &Sticks, throttle_us: u16, mode_switch_us: u16) -> [u16; 8] {
    let s = sticks.clamped();
    let us = |v: f32| (RC_MID_US as f32 + RC_THROW_US * v).round() as u16;
    [
        us(s.roll),
        us(-s.pitch),
        throttle_us,
        us(s.yaw),
        mode_switch_us,
        RC_MID_US,
        RC_MID_US,
        RC_MID_US,
    ]
}

/// A throttle stick (−1..1, centre = hold height in Loiter) as PWM, µs.
pub fn throttle_us(throttle: f32) -> u16 {
    let t = if throttle.is_finite() {
        throttle.clamp(-1.0, 1.0)
    } else {
        0.0
    };
    (RC_MID_US as f32 + RC_THROW_US * t).round() as u16
}

/// Throttle stick's share of ArduCopter's dead zone around centre (THR_DZ 100 µs of 500).
const THROTTLE_DEAD_ZONE: f32 = 0.2;
/// Height error over which a take-off climbs at full stick, m.
const TAKEOFF_EASE_M: f32 = 1.5;

/// The throttle stick (−1..1) of a take-off in Loiter `error_m` below its height: full up
/// far below, easing off in proportion near it (just out of the dead zone at the height),
/// so the climb stops there instead of overshooting.
pub fn takeoff_stick(error_m: f32) -> f32 {
    THROTTLE_DEAD_ZONE + (1.0 - THROTTLE_DEAD_ZONE) * (error_m / TAKEOFF_EASE_M).clamp(0.0, 1.0)
}

/// The RC input datagram for these channels.
pub fn rc_frame(channels: &[u16; 8]) -> [u8; 16] {
    let mut b = [0u8; 16];
    for (k, c) in channels.iter().enumerate() {
        b[2 * k..2 * k + 2].copy_from_slice(&c.to_le_bytes());
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_servo_packet_is_read_byte_exact() {
        // As SIM_JSON.cpp sends it: magic 18458, 400 Hz, frame 7, motors at 1100..1400 µs.
        let mut b = vec![0x1a, 0x48, 0x90, 0x01, 0x07, 0x00, 0x00, 0x00];
        for us in [1100u16, 1200, 1300, 1400] {
            b.extend_from_slice(&us.to_le_bytes());
        }
        b.extend_from_slice(&[0u8; 24]);
        let p = ServoPacket::parse(&b).unwrap();
        assert_eq!(p.frame_rate_hz, 400);
        assert_eq!(p.frame_count, 7);
        assert_eq!(&p.pwm_us[..5], &[1100, 1200, 1300, 1400, 0]);
        assert_eq!(p.encode16(), b);
        assert!(ServoPacket::parse(&b[..20]).is_err());
        assert!(ServoPacket::parse(b"{\"x\":1}").is_err());
    }

    #[test]
    fn a_drone_at_rest_reads_as_level_still_and_minus_g() {
        let s = DroneState {
            position: Vec3::new(3.0, 4.0, 1.0),
            velocity: Vec3::new(1.0, 2.0, -0.5),
            // Facing north: 90° CCW from east.
            attitude: Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
            body_rates: Vec3::new(0.1, 0.2, 0.3),
            height_m: 1.0,
            on_ground: false,
        };
        let j = SitlState::of(&s, Vec3::ZERO, Vec3::new(3.0, 4.0, 0.0), 1.25);
        assert!((j.accel_body_mps2 - Vec3::new(0.0, 0.0, -9.81)).length() < 1e-3);
        assert!((j.position_ned_m - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-6);
        assert!((j.velocity_ned_mps - Vec3::new(2.0, 1.0, 0.5)).length() < 1e-6);
        assert!((j.gyro_radps - Vec3::new(0.1, -0.2, -0.3)).length() < 1e-6);
        // Nose north is yaw 0 in NED: the identity.
        assert!(j.attitude.angle_between(Quat::IDENTITY) < 1e-4);
        // Facing east (our identity) is yaw +90° in NED.
        let east = SitlState::of(
            &DroneState {
                attitude: Quat::IDENTITY,
                ..s
            },
            Vec3::ZERO,
            Vec3::ZERO,
            0.0,
        );
        let (yaw, pitch, roll) = east.attitude.to_euler(glam::EulerRot::ZYX);
        assert!((yaw - std::f32::consts::FRAC_PI_2).abs() < 1e-4, "{yaw}");
        assert!(pitch.abs() < 1e-4 && roll.abs() < 1e-4);
        // Nose down (our pitch about body y, + = nose down in FLU) is NED pitch down (negative).
        let nose_down = Quat::from_rotation_y(0.2);
        let d = SitlState::of(
            &DroneState {
                attitude: nose_down,
                ..s
            },
            Vec3::ZERO,
            Vec3::ZERO,
            0.0,
        );
        let (_, pitch, _) = d.attitude.to_euler(glam::EulerRot::ZYX);
        assert!((pitch + 0.2).abs() < 1e-4, "{pitch}");
    }

    #[test]
    fn the_state_line_is_compact_json_byte_exact() {
        let j = SitlState {
            timestamp_s: 0.0025,
            gyro_radps: Vec3::new(0.0, 0.5, -1.0),
            accel_body_mps2: Vec3::new(0.0, 0.0, -9.81),
            position_ned_m: Vec3::new(1.0, -2.0, -0.25),
            velocity_ned_mps: Vec3::new(f32::NAN, 0.0, 0.0),
            attitude: Quat::IDENTITY,
        };
        assert_eq!(
            j.to_json(),
            "{\"timestamp\":0.0025,\"imu\":{\"gyro\":[0,0.5,-1],\"accel_body\":[0,0,-9.81]},\"position\":[1,-2,-0.25],\"velocity\":[0,0,0],\"quaternion\":[1,0,0,0]}\n"
        );
    }

    #[test]
    fn sticks_map_to_channels_as_arducopter_reads_them() {
        let s = Sticks {
            roll: 0.5,
            pitch: 1.0,
            yaw: -0.2,
            throttle: 0.0,
        };
        let ch = rc_channels(&s, throttle_us(-1.0), 1000);
        assert_eq!(ch, [1750, 1000, 1000, 1400, 1000, 1500, 1500, 1500]);
        let b = rc_frame(&ch);
        assert_eq!(&b[..4], &[0xd6, 0x06, 0xe8, 0x03]);
        assert_eq!(throttle_us(f32::NAN), 1500);
    }
}
