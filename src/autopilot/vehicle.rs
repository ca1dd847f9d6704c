//! A MAVLink link to a vehicle that flies itself (another SITL, a real copter): GazeRace's
//! inputs become RC overrides in a position-holding mode, with the safety rules of
//! `gazerace fly` (README, "Flying a real vehicle"):
//!
//! - sticks are sent only while the vehicle is in Loiter or PosHold; in any other mode the
//!   overrides are released to the radio;
//! - arming needs the pilot's arm request (a held `raise`, or the gamepad's arm button) *and*
//!   the operator's confirmation;
//! - dead man: no fresh reading → sticks centred (hold); none for [`DEAD_MAN_LAND_S`] while
//!   airborne → Land;
//! - a geofence: ArduPilot's own (`FENCE_*`, set before arming), and sticks that would leave
//!   the circle or climb over the ceiling are held back here first.
//!
//! Wall-clock driven (a real vehicle keeps its own time), so this is outside the core.

use super::AutopilotError;
use super::mavlink::{MAV_CMD_COMPONENT_ARM_DISARM, MAV_MODE_FLAG_SAFETY_ARMED, Message, Parser};
use super::sitl::modes;
use super::sitl_json::{rc_channels, takeoff_stick, throttle_us};
use crate::control::{Command, FlightPhase, Sticks};
use glam::Vec3;
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs, UdpSocket};
use std::time::{Duration, Instant};

/// No fresh reading for this long while airborne → Land, s.
pub const DEAD_MAN_LAND_S: f64 = 3.0;
/// ArduCopter's PosHold mode number.
const POSHOLD: u32 = 16;
/// `MAV_CMD_SET_MESSAGE_INTERVAL`.
const MAV_CMD_SET_MESSAGE_INTERVAL: u16 = 511;
/// `LOCAL_POSITION_NED`'s message id.
const LOCAL_POSITION_NED_ID: f32 = 32.0;
/// `ATTITUDE`'s message id.
const ATTITUDE_ID: f32 = 30.0;
/// Share of the fence (radius, ceiling) at which outward sticks are held back.
const FENCE_MARGIN: f32 = 0.9;

/// Where the vehicle is: `udp:HOST:PORT` (GazeRace sends there from a port of its own and
/// hears the answers) or `tcp:HOST:PORT`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LinkSpec {
    /// MAVLink over UDP to this address.
    Udp(SocketAddr),
    /// MAVLink over TCP to this address.
    Tcp(SocketAddr),
}

impl std::str::FromStr for LinkSpec {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (kind, addr) = s
            .split_once(':')
            .filter(|(k, _)| matches!(*k, "udp" | "tcp"))
            .ok_or_else(|| format!("\"{s}\": give udp:HOST:PORT or tcp:HOST:PORT"))?;
        let resolved = addr
            .to_socket_addrs()
            .map_err(|e| format!("\"{addr}\": {e}"))?
            .next()
            .ok_or_else(|| format!("\"{addr}\": no address"))?;
        match kind {
            "udp" => Ok(LinkSpec::Udp(resolved)),
            "tcp" => Ok(LinkSpec::Tcp(resolved)),
            _ => Err(format!("\"{s}\": give udp:HOST:PORT or tcp:HOST:PORT")),
        }
    }
}

enum Io {
    Udp(UdpSocket, SocketAddr),
    Tcp(TcpStream),
}

/// A connected vehicle and what is known of it.
pub struct VehicleLink {
    io: Io,
    parser: Parser,
    seq: u8,
    /// Armed, as its last heartbeat said.
    pub armed: bool,
    /// Its mode (ArduCopter's number), as its last heartbeat said.
    pub mode: Option<u32>,
    /// Its position from its EKF origin, NED, m (once it sends one).
    pub position_ned_m: Option<Vec3>,
    /// Its heading, rad clockwise from north (once it sends its attitude).
    pub yaw_rad: Option<f32>,
    /// Its status texts, in order.
    pub texts: Vec<String>,
    /// When its last heartbeat came.
    pub last_heartbeat: Option<Instant>,
    arm_acks: Vec<u8>,
}

impl VehicleLink {
    /// Opens the link (a TCP connection, or a UDP socket aimed at the vehicle).
    pub fn connect(spec: &LinkSpec) -> Result<VehicleLink, AutopilotError> {
        let io_err = |what: &str, e| AutopilotError::Io {
            what: what.to_owned(),
            source: e,
        };
        let io = match spec {
            LinkSpec::Tcp(a) => {
                let s = TcpStream::connect_timeout(a, Duration::from_secs(5))
                    .map_err(|e| io_err(&format!("connecting to tcp:{a}"), e))?;
                s.set_nonblocking(true).ok();
                s.set_nodelay(true).ok();
                Io::Tcp(s)
            }
            LinkSpec::Udp(a) => {
                let s = UdpSocket::bind(("0.0.0.0", 0)).map_err(|e| io_err("UDP socket", e))?;
                s.set_nonblocking(true).ok();
                Io::Udp(s, *a)
            }
        };
        Ok(VehicleLink {
            io,
            parser: Parser::default(),
            seq: 0,
            armed: false,
            mode: None,
            position_ned_m: None,
            yaw_rad: None,
            texts: Vec::new(),
            last_heartbeat: None,
            arm_acks: Vec::new(),
        })
    }

    /// Reads what has arrived.
    pub fn poll(&mut self) {
        let mut buf = [0u8; 4096];
        loop {
            let n = match &mut self.io {
                Io::Tcp(s) => match s.read(&mut buf) {
                    Ok(0) | Err(_) => break,
                    Ok(n) => n,
                },
                Io::Udp(s, _) => match s.recv_from(&mut buf) {
                    Ok((n, _)) => n,
                    Err(_) => break,
                },
            };
            for m in self.parser.push(&buf[..n]) {
                match m {
                    Message::Heartbeat {
                        autopilot,
                        base_mode,
                        custom_mode,
                        ..
                    } if autopilot != 8 => {
                        self.armed = base_mode & MAV_MODE_FLAG_SAFETY_ARMED != 0;
                        self.mode = Some(custom_mode);
                        self.last_heartbeat = Some(Instant::now());
                    }
                    Message::StatusText { text, .. } => self.texts.push(text),
                    Message::LocalPositionNed { position_m, .. } => {
                        self.position_ned_m = Some(Vec3::from(position_m));
                    }
                    Message::Attitude { yaw_rad, .. } => self.yaw_rad = Some(yaw_rad),
                    Message::CommandAck {
                        command: MAV_CMD_COMPONENT_ARM_DISARM,
                        result,
                    } => self.arm_acks.push(result),
                    _ => {}
                }
            }
        }
    }

    /// Sends one message.
    pub fn send(&mut self, m: &Message) -> Result<(), AutopilotError> {
        let frame = m.encode(self.seq);
        self.seq = self.seq.wrapping_add(1);
        let r = match &mut self.io {
            Io::Tcp(s) => s.write_all(&frame),
            Io::Udp(s, a) => s.send_to(&frame, *a).map(|_| ()),
        };
        r.map_err(|e| AutopilotError::Io {
            what: "sending MAVLink to the vehicle".into(),
            source: e,
        })
    }

    fn command(&mut self, command: u16, params: [f32; 7]) -> Result<(), AutopilotError> {
        self.send(&Message::CommandLong {
            target_system: 1,
            target_component: 1,
            command,
            confirmation: 0,
            params,
        })
    }

    /// Says "a ground station is here" (a vehicle answers a GCS's heartbeat).
    pub fn heartbeat(&mut self) -> Result<(), AutopilotError> {
        self.send(&Message::Heartbeat {
            vehicle_type: 6,
            autopilot: 8,
            base_mode: 0,
            custom_mode: 0,
            system_status: 4,
        })
    }

    /// Sets one parameter.
    pub fn set_param(&mut self, name: &str, value: f32) -> Result<(), AutopilotError> {
        self.send(&Message::ParamSet {
            target_system: 1,
            target_component: 1,
            name: name.into(),
            value,
        })
    }
}

/// One reading of the pilot's input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reading {
    /// A fresh command.
    Fresh(Command),
    /// Nothing new (no face, link stalled, gamepad gone): the dead man counts.
    Stale,
    /// The input has ended: land if airborne, then stop.
    Done,
}

/// The safety limits of a flight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightLimits {
    /// The fence's radius around the take-off point, m.
    pub fence_radius_m: f32,
    /// The fence's ceiling above the take-off point, m.
    pub fence_alt_m: f32,
    /// Height a take-off climbs to before the sticks fly, m.
    pub takeoff_height_m: f32,
    /// Commands per second.
    pub rate_hz: f64,
    /// The longest wait for a heartbeat before giving up, s.
    pub link_timeout_s: f64,
}

impl Default for FlightLimits {
    fn default() -> Self {
        Self {
            fence_radius_m: 30.0,
            fence_alt_m: 10.0,
            takeoff_height_m: 1.5,
            rate_hz: 50.0,
            link_timeout_s: 5.0,
        }
    }
}

/// What a flight did.
#[derive(Debug, Clone, Default)]
pub struct FlightLog {
    /// (wall s since start, what happened).
    pub events: Vec<(f64, String)>,
    /// The vehicle's texts.
    pub texts: Vec<String>,
    /// The highest it went above its EKF origin, m.
    pub max_height_m: f32,
    /// The farthest it went from its EKF origin on the ground, m.
    pub max_distance_m: f32,
}

fn phase_of(link: &VehicleLink) -> FlightPhase {
    match (link.armed, link.mode) {
        (false, _) => FlightPhase::Disarmed,
        (true, Some(modes::LAND)) => FlightPhase::Landing,
        (true, _) => FlightPhase::Flying,
    }
}

/// Sticks held back at the fence: horizontal sticks that would carry the vehicle further out
/// past [`FENCE_MARGIN`] of the radius are centred, and so is a climb near the ceiling.
pub fn fence_sticks(
    sticks: Sticks,
    position_ned_m: Vec3,
    yaw_rad: f32,
    limits: &FlightLimits,
) -> Sticks {
    let mut s = sticks;
    let out = glam::Vec2::new(position_ned_m.x, position_ned_m.y);
    if out.length() > FENCE_MARGIN * limits.fence_radius_m {
        // The stick's direction on the ground (NED): forward along the heading, right across it.
        let (fwd, right) = (
            glam::Vec2::new(yaw_rad.cos(), yaw_rad.sin()),
            glam::Vec2::new(-yaw_rad.sin(), yaw_rad.cos()),
        );
        let going = fwd * s.pitch + right * s.roll;
        if going.dot(out) > 0.0 {
            s.pitch = 0.0;
            s.roll = 0.0;
        }
    }
    if -position_ned_m.z > FENCE_MARGIN * limits.fence_alt_m && s.throttle > 0.0 {
        s.throttle = 0.0;
    }
    s
}

/// Flies the vehicle on `link` with `input` (asked at `limits.rate_hz` with the wall time
/// and the vehicle's phase) until the input is done and the vehicle is down (or never
/// armed). `confirm_arm` is asked, with a description of the vehicle, each time the pilot
/// asks to arm; only `true` arms.
pub fn fly_vehicle(
    link: &mut VehicleLink,
    input: &mut dyn FnMut(f64, FlightPhase) -> Reading,
    confirm_arm: &mut dyn FnMut(&str) -> bool,
    limits: &FlightLimits,
) -> Result<FlightLog, AutopilotError> {
    let t0 = Instant::now();
    let now = || t0.elapsed().as_secs_f64();
    let mut log = FlightLog::default();
    let period = Duration::from_secs_f64(1.0 / limits.rate_hz);
    // Hear the vehicle first.
    while link.last_heartbeat.is_none() {
        link.heartbeat()?;
        link.poll();
        if now() > limits.link_timeout_s {
            return Err(AutopilotError::NotAnswering {
                waited_s: now(),
                what: "heartbeat from the vehicle".into(),
                log: String::new(),
            });
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    // The fence, in the vehicle itself (circle + ceiling, RTL on a breach).
    for (name, value) in [
        ("FENCE_RADIUS", limits.fence_radius_m),
        ("FENCE_ALT_MAX", limits.fence_alt_m),
        ("FENCE_TYPE", 3.0),
        ("FENCE_ACTION", 1.0),
        ("FENCE_ENABLE", 1.0),
    ] {
        link.set_param(name, value)?;
    }
    for id in [LOCAL_POSITION_NED_ID, ATTITUDE_ID] {
        link.command(
            MAV_CMD_SET_MESSAGE_INTERVAL,
            [id, 100_000.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        )?;
    }
    log.events.push((now(), "connected; fence set".into()));
    let mut last_fresh = now();
    let mut last_beat = f64::NEG_INFINITY;
    let mut arming_since: Option<f64> = None;
    let mut arm_tried = f64::NEG_INFINITY;
    let mut taking_off = false;
    let mut done = false;
    let mut land_sent = false;
    let mut was_armed = false;
    loop {
        let t = now();
        link.poll();
        if t - last_beat >= 1.0 {
            link.heartbeat()?;
            last_beat = t;
        }
        if link
            .last_heartbeat
            .is_some_and(|h| h.elapsed().as_secs_f64() > limits.link_timeout_s)
        {
            return Err(AutopilotError::NotAnswering {
                waited_s: limits.link_timeout_s,
                what: "heartbeat from the vehicle".into(),
                log: link.texts.last().cloned().unwrap_or_default(),
            });
        }
        if link.armed != was_armed {
            log.events
                .push((t, if link.armed { "armed" } else { "disarmed" }.into()));
            was_armed = link.armed;
            if !link.armed {
                land_sent = false;
                taking_off = false;
            }
        }
        let phase = phase_of(link);
        let reading = if done { Reading::Done } else { input(t, phase) };
        let mut sticks = Sticks::CENTER;
        match reading {
            Reading::Fresh(cmd) => {
                last_fresh = t;
                sticks = cmd.sticks;
                if cmd.toggle_arm {
                    match phase {
                        FlightPhase::Disarmed if arming_since.is_none() => {
                            let pos = link
                                .position_ned_m
                                .map(|p| format!("at NED ({:.1}, {:.1}, {:.1}) m", p.x, p.y, p.z))
                                .unwrap_or_else(|| "with no position yet".into());
                            let mode = link.mode.map(super::mode_name).unwrap_or("?");
                            let question = format!(
                                "arm the vehicle ({mode}, {pos}) and take off to {:.1} m?",
                                limits.takeoff_height_m
                            );
                            if confirm_arm(&question) {
                                log.events.push((t, "arm confirmed".into()));
                                arming_since = Some(t);
                            } else {
                                log.events.push((t, "arm refused by the operator".into()));
                            }
                        }
                        FlightPhase::Flying if !land_sent => {
                            link.command(176, [1.0, modes::LAND as f32, 0.0, 0.0, 0.0, 0.0, 0.0])?;
                            land_sent = true;
                            log.events.push((t, "land (pilot)".into()));
                        }
                        _ => {}
                    }
                }
            }
            Reading::Stale => {
                if t - last_fresh > DEAD_MAN_LAND_S && phase == FlightPhase::Flying && !land_sent {
                    link.command(176, [1.0, modes::LAND as f32, 0.0, 0.0, 0.0, 0.0, 0.0])?;
                    land_sent = true;
                    log.events
                        .push((t, "land (dead man: no fresh reading)".into()));
                }
            }
            Reading::Done => {
                done = true;
                if phase == FlightPhase::Flying && !land_sent {
                    link.command(176, [1.0, modes::LAND as f32, 0.0, 0.0, 0.0, 0.0, 0.0])?;
                    land_sent = true;
                    log.events.push((t, "land (input ended)".into()));
                }
                if phase == FlightPhase::Disarmed && arming_since.is_none() {
                    break;
                }
            }
        }
        // Arming: Loiter first, then arm, retried each second for 15 s.
        if let Some(since) = arming_since {
            if link.armed {
                arming_since = None;
                taking_off = true;
            } else if t - since > 15.0 {
                arming_since = None;
                log.events.push((t, "the vehicle did not arm".into()));
            } else if t - arm_tried >= 1.0 {
                link.command(176, [1.0, modes::LOITER as f32, 0.0, 0.0, 0.0, 0.0, 0.0])?;
                link.command(
                    MAV_CMD_COMPONENT_ARM_DISARM,
                    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                )?;
                arm_tried = t;
            }
        }
        let height_m = link.position_ned_m.map(|p| -p.z).unwrap_or(0.0);
        log.max_height_m = log.max_height_m.max(height_m);
        if let Some(p) = link.position_ned_m {
            log.max_distance_m = log.max_distance_m.max(p.truncate().length());
        }
        let throttle = if arming_since.is_some() || !link.armed {
            throttle_us(-1.0)
        } else if taking_off {
            if height_m >= limits.takeoff_height_m - 0.15 {
                taking_off = false;
            }
            throttle_us(takeoff_stick(limits.takeoff_height_m - height_m))
        } else {
            throttle_us(sticks.throttle)
        };
        if taking_off || arming_since.is_some() {
            sticks = Sticks::CENTER;
        }
        if let Some(p) = link.position_ned_m {
            sticks = fence_sticks(sticks, p, link.yaw_rad.unwrap_or(0.0), limits);
        }
        let holding_mode = matches!(link.mode, Some(modes::LOITER) | Some(POSHOLD));
        let mut channels = rc_channels(&sticks, throttle, 0);
        channels[4] = 0;
        channels[5..].fill(0);
        if !holding_mode && link.armed {
            // Not a position-holding mode: the radio has the vehicle.
            channels = [0; 8];
        }
        link.send(&Message::RcChannelsOverride {
            target_system: 1,
            target_component: 1,
            channels,
        })?;
        if done && !link.armed && arming_since.is_none() {
            break;
        }
        std::thread::sleep(period);
    }
    log.texts = std::mem::take(&mut link.texts);
    Ok(log)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn link_specs_parse() {
        assert_eq!(
            "udp:127.0.0.1:14550".parse::<LinkSpec>(),
            Ok(LinkSpec::Udp("127.0.0.1:14550".parse().unwrap()))
        );
        assert!(matches!(
            "tcp:localhost:5760".parse::<LinkSpec>(),
            Ok(LinkSpec::Tcp(_))
        ));
        assert!("serial:/dev/ttyUSB0".parse::<LinkSpec>().is_err());
        assert!("udp:nowhere".parse::<LinkSpec>().is_err());
    }

    #[test]
    fn the_fence_holds_back_outward_sticks_and_climbs_near_the_ceiling() {
        let limits = FlightLimits {
            fence_radius_m: 10.0,
            fence_alt_m: 5.0,
            ..FlightLimits::default()
        };
        let forward = Sticks {
            pitch: 1.0,
            throttle: 0.5,
            ..Sticks::CENTER
        };
        // Inside: untouched.
        assert_eq!(
            fence_sticks(forward, Vec3::new(2.0, 0.0, -1.0), 0.0, &limits),
            forward
        );
        // 9.5 m north, facing north: forward is outward, held; facing south it is inward, kept.
        let out = fence_sticks(forward, Vec3::new(9.5, 0.0, -1.0), 0.0, &limits);
        assert_eq!((out.pitch, out.throttle), (0.0, 0.5));
        let back = fence_sticks(
            forward,
            Vec3::new(9.5, 0.0, -1.0),
            std::f32::consts::PI,
            &limits,
        );
        assert_eq!(back.pitch, 1.0);
        // Near the ceiling a climb is held, a descent is not.
        assert_eq!(
            fence_sticks(forward, Vec3::new(0.0, 0.0, -4.8), 0.0, &limits).throttle,
            0.0
        );
        let down = Sticks {
            throttle: -0.5,
            ..Sticks::CENTER
        };
        assert_eq!(
            fence_sticks(down, Vec3::new(0.0, 0.0, -4.8), 0.0, &limits).throttle,
            -0.5
        );
    }
}
