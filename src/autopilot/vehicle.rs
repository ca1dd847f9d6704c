//! A MAVLink link to a vehicle that flies itself (another SITL, a real copter): GazeRace's
//! inputs become RC overrides in a position-holding mode, with the safety rules of
//! `gazerace fly` (README, "Flying a real vehicle"):
//!
//! - sticks are sent only while the vehicle is in Loiter or PosHold; in any other mode the
//!   overrides are released to the radio;
//! - arming needs the pilot's arm request (a held `raise`, or the gamepad's arm button) *and*
//!   the operator's confirmation;
//! - while disarmed the sticks go out centred with the throttle down (and `ARMING_RUDDER` is
//!   set to 0), so nothing but the confirmed arming arms;
//! - dead man: no fresh reading → sticks centred (hold); none for [`DEAD_MAN_LAND_S`] while
//!   airborne → Land (asked for again until the vehicle is in Land);
//! - a geofence: ArduPilot's own (`FENCE_*`, set and echoed before any arming), and sticks
//!   that would leave the circle or climb over the ceiling are held back here first.
//!
//! It speaks to an ArduPilot copter (its mode numbers): only heartbeats and messages from the
//! first ArduPilot autopilot component heard count.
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
    /// The vehicle's system id (from its first ArduPilot heartbeat).
    pub system_id: Option<u8>,
    position_at: Option<Instant>,
    params: Vec<(String, f32)>,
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
            system_id: None,
            position_at: None,
            params: Vec::new(),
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
            for f in self.parser.push_from(&buf[..n]) {
                // Only the vehicle's autopilot counts: the first ArduPilot heartbeat from a
                // component 1 fixes which system that is; gimbals, companions and other
                // vehicles on the link are ignored.
                if f.component_id != 1 {
                    continue;
                }
                if let Message::Heartbeat { autopilot: 3, .. } = f.message {
                    self.system_id.get_or_insert(f.system_id);
                }
                if self.system_id != Some(f.system_id) {
                    continue;
                }
                match f.message {
                    Message::Heartbeat {
                        autopilot: 3,
                        base_mode,
                        custom_mode,
                        ..
                    } => {
                        self.armed = base_mode & MAV_MODE_FLAG_SAFETY_ARMED != 0;
                        self.mode = Some(custom_mode);
                        self.last_heartbeat = Some(Instant::now());
                    }
                    Message::StatusText { text, .. } => self.texts.push(text),
                    Message::LocalPositionNed { position_m, .. } => {
                        self.position_ned_m = Some(Vec3::from(position_m));
                        self.position_at = Some(Instant::now());
                    }
                    Message::Attitude { yaw_rad, .. } => self.yaw_rad = Some(yaw_rad),
                    Message::ParamValue { name, value } => self.params.push((name, value)),
                    Message::CommandAck {
                        command: MAV_CMD_COMPONENT_ARM_DISARM,
                        result,
                    } => self.arm_acks.push(result),
                    _ => {}
                }
            }
        }
    }

    /// True when a position came within the last second.
    pub fn position_fresh(&self) -> bool {
        self.position_at
            .is_some_and(|t| t.elapsed() < Duration::from_secs(1))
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
            target_system: self.system_id.unwrap_or(1),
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
            target_system: self.system_id.unwrap_or(1),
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

/// The parameters that make the vehicle's own fence for `limits` (circle + ceiling, RTL on a
/// breach), and no arming by the rudder stick (only GazeRace's confirmed arming arms).
fn safety_params(limits: &FlightLimits) -> [(&'static str, f32); 6] {
    [
        ("ARMING_RUDDER", 0.0),
        ("FENCE_RADIUS", limits.fence_radius_m),
        ("FENCE_ALT_MAX", limits.fence_alt_m),
        ("FENCE_TYPE", 3.0),
        ("FENCE_ACTION", 1.0),
        ("FENCE_ENABLE", 1.0),
    ]
}

/// Longest take-off before the sticks are handed over anyway, s.
const TAKEOFF_MAX_S: f64 = 15.0;
/// Longest wait from a confirmed arming to armed, s.
const ARM_TIMEOUT_S: f64 = 15.0;
/// How often a wanted mode change or parameter is sent again, s.
const RESEND_S: f64 = 1.0;

/// Flies the vehicle on `link` with `input` (asked at `limits.rate_hz` with the wall time
/// and the vehicle's phase) until the input is done and the vehicle is down (or never
/// armed). `confirm_arm` is asked, with a description of the vehicle, each time the pilot
/// asks to arm; only `true` arms, and only once the vehicle has echoed the safety
/// parameters, reports a fresh position and is in Loiter.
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
                what: "heartbeat from an ArduPilot vehicle".into(),
                log: String::new(),
            });
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    for id in [LOCAL_POSITION_NED_ID, ATTITUDE_ID] {
        link.command(
            MAV_CMD_SET_MESSAGE_INTERVAL,
            [id, 100_000.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        )?;
    }
    let wanted = safety_params(limits);
    let mut params_ok = false;
    let mut params_sent = f64::NEG_INFINITY;
    let mut last_fresh = now();
    let mut last_beat = f64::NEG_INFINITY;
    let mut arming_since: Option<f64> = None;
    let mut arm_tried = f64::NEG_INFINITY;
    let mut takeoff_since: Option<f64> = None;
    let mut land_wanted = false;
    let mut land_sent = f64::NEG_INFINITY;
    let mut done = false;
    let mut was_armed = link.armed;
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
        // The fence (and no rudder arming), confirmed by the vehicle's own echoes.
        if !params_ok {
            params_ok = wanted.iter().all(|(n, v)| {
                link.params
                    .iter()
                    .any(|(pn, pv)| pn == n && (pv - v).abs() <= 1e-3 * v.abs().max(1.0))
            });
            if params_ok {
                log.events
                    .push((t, "fence set (echoed by the vehicle)".into()));
            } else if t - params_sent >= RESEND_S {
                for (name, value) in wanted {
                    link.set_param(name, value)?;
                }
                params_sent = t;
            }
        }
        if link.armed != was_armed {
            let what = if link.armed { "armed" } else { "disarmed" };
            log.events.push((t, what.into()));
            was_armed = link.armed;
            if !link.armed {
                land_wanted = false;
                takeoff_since = None;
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
                            if !params_ok || !link.position_fresh() {
                                log.events.push((
                                    t,
                                    "arm refused: no fence echo or no fresh position yet".into(),
                                ));
                            } else {
                                let p = link.position_ned_m.unwrap_or_default();
                                let mode = link.mode.map(super::mode_name).unwrap_or("?");
                                let question = format!(
                                    "arm the vehicle ({mode}, at NED ({:.1}, {:.1}, {:.1}) m) and take off to {:.1} m?",
                                    p.x, p.y, p.z, limits.takeoff_height_m
                                );
                                if confirm_arm(&question) {
                                    log.events.push((t, "arm confirmed".into()));
                                    arming_since = Some(t);
                                } else {
                                    log.events.push((t, "arm refused by the operator".into()));
                                }
                            }
                        }
                        FlightPhase::Flying if !land_wanted => {
                            land_wanted = true;
                            log.events.push((t, "land (pilot)".into()));
                        }
                        _ => {}
                    }
                }
            }
            Reading::Stale => {
                if t - last_fresh > DEAD_MAN_LAND_S && phase == FlightPhase::Flying && !land_wanted
                {
                    land_wanted = true;
                    log.events
                        .push((t, "land (dead man: no fresh reading)".into()));
                }
            }
            Reading::Done => {
                done = true;
                if arming_since.take().is_some() {
                    log.events
                        .push((t, "arming called off: the input ended".into()));
                }
                if phase == FlightPhase::Flying && !land_wanted {
                    land_wanted = true;
                    log.events.push((t, "land (input ended)".into()));
                }
            }
        }
        // A wanted landing is asked for again until the vehicle is in Land.
        if land_wanted && link.armed && link.mode != Some(modes::LAND) && t - land_sent >= RESEND_S
        {
            link.command(176, [1.0, modes::LAND as f32, 0.0, 0.0, 0.0, 0.0, 0.0])?;
            land_sent = t;
        }
        // Arming: Loiter first; the arm request only once the vehicle says it is in Loiter.
        if let Some(since) = arming_since {
            if link.armed {
                arming_since = None;
                takeoff_since = Some(t);
            } else if t - since > ARM_TIMEOUT_S {
                arming_since = None;
                log.events.push((t, "the vehicle did not arm".into()));
            } else if t - arm_tried >= RESEND_S {
                if link.mode == Some(modes::LOITER) {
                    link.command(
                        MAV_CMD_COMPONENT_ARM_DISARM,
                        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                    )?;
                } else {
                    link.command(176, [1.0, modes::LOITER as f32, 0.0, 0.0, 0.0, 0.0, 0.0])?;
                }
                arm_tried = t;
            }
        }
        let height_m = link.position_ned_m.map(|p| -p.z).unwrap_or(0.0);
        log.max_height_m = log.max_height_m.max(height_m);
        if let Some(p) = link.position_ned_m {
            log.max_distance_m = log.max_distance_m.max(p.truncate().length());
        }
        if let Some(since) = takeoff_since
            && (height_m >= limits.takeoff_height_m - 0.15
                || t - since > TAKEOFF_MAX_S
                || !link.position_fresh())
        {
            takeoff_since = None;
        }
        // The fence first, then the throttle from what is left of the sticks.
        if let Some(p) = link.position_ned_m {
            sticks = fence_sticks(sticks, p, link.yaw_rad.unwrap_or(0.0), limits);
        }
        let channels = if !link.armed {
            // Disarmed: sticks centred and throttle down, whatever the input (no arming by
            // the sticks, no take-off the moment it arms).
            rc_channels(&Sticks::CENTER, throttle_us(-1.0), 0)
        } else if !matches!(link.mode, Some(modes::LOITER) | Some(POSHOLD)) {
            // Not a position-holding mode (Land included): the vehicle flies itself or the
            // radio has it.
            [0; 8]
        } else if takeoff_since.is_some() {
            let stick = takeoff_stick(limits.takeoff_height_m - height_m);
            rc_channels(&Sticks::CENTER, throttle_us(stick), 0)
        } else {
            rc_channels(&sticks, throttle_us(sticks.throttle), 0)
        };
        let mut channels = channels;
        // Channels 5–8 stay the radio's.
        channels[4..].fill(0);
        link.send(&Message::RcChannelsOverride {
            target_system: link.system_id.unwrap_or(1),
            target_component: 1,
            channels,
        })?;
        if done && !link.armed {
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
