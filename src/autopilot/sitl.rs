//! Starting, talking to and stopping one ArduPilot SITL process (`arducopter`) with its
//! "JSON" physics backend: a working directory of its own (its logs stay there), a free
//! instance number, and the three links — servo packets in, RC frames out, MAVLink on TCP.

use super::AutopilotError;
use super::mavlink::{self, Message, Parser};
use super::sitl_json::{ServoPacket, rc_frame};
use crate::airframe::Airframe;
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream, UdpSocket};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

/// Environment variable naming the `arducopter` binary.
pub const ARDUPILOT_ENV: &str = "ARDUPILOT_SITL";
/// Where the workplace keeps its test build (relative to the repository root).
const WORKPLACE_BINARY: &str = "../shared/tools/ardupilot-sitl/arducopter";
/// Home for the SITL's GPS (ArduPilot's usual test field, CMAC): lat, lon, alt m, heading.
const SITL_HOME: &str = "-35.363261,149.165230,584,0";
/// How fast the SITL may run against the wall clock (our lockstep sets the real pace).
const SPEEDUP: u32 = 100;
/// Instance numbers tried (ports move by 10 per instance).
const MAX_INSTANCES: u32 = 100;
/// How long to wait for the SITL's MAVLink port after starting it, s.
const CONNECT_TIMEOUT_S: u64 = 15;
/// The parameter file GazeRace writes for the SITL.
pub const PARAM_FILE: &str = "gazerace.parm";
/// The SITL's console output, kept in its working directory.
pub const CONSOLE_LOG: &str = "arducopter.log";

/// ArduCopter mode numbers GazeRace uses.
pub mod modes {
    /// Position hold (the paper's mode).
    pub const LOITER: u32 = 5;
    /// Descend and disarm.
    pub const LAND: u32 = 9;
}

/// Mode-switch PWM selecting flight-mode slot 1 (Loiter in GazeRace's parameters), µs.
pub const MODE_SWITCH_LOITER_US: u16 = 1000;
/// Mode-switch PWM selecting flight-mode slot 2 (Land), µs.
pub const MODE_SWITCH_LAND_US: u16 = 1295;

/// The `arducopter` to run: `explicit` if given, else `$ARDUPILOT_SITL`, else `arducopter`
/// on `PATH`, else the workplace's test build beside the repository.
pub fn find_binary(explicit: Option<&Path>) -> Result<PathBuf, AutopilotError> {
    let mut tried = Vec::new();
    let mut candidates: Vec<PathBuf> = Vec::new();
    if let Some(p) = explicit {
        candidates.push(p.to_owned());
    } else {
        if let Some(p) = std::env::var_os(ARDUPILOT_ENV) {
            candidates.push(PathBuf::from(p));
        }
        if let Some(path) = std::env::var_os("PATH") {
            candidates.extend(std::env::split_paths(&path).map(|d| d.join("arducopter")));
        }
        candidates.push(PathBuf::from(WORKPLACE_BINARY));
    }
    for c in candidates {
        if c.is_file() {
            return Ok(c);
        }
        tried.push(c.display().to_string());
    }
    Err(AutopilotError::NotFound { tried })
}

/// ArduPilot parameters that make the SITL fly this airframe the way GazeRace's own
/// controller does (the same limits), with Loiter on mode slot 1 and Land on slot 2.
pub fn parameters(airframe: &Airframe, physics_rate_hz: u32) -> String {
    let c = &airframe.controller;
    let e = &airframe.esc;
    let cm = |m: f32| (m * 100.0).round();
    let mut p = vec![
        format!(
            "# Written by GazeRace for \"{}\"; read by arducopter --defaults.",
            airframe.name
        ),
        "# Quad X; motor outputs 1-4 are the airframe's rotors in order.".into(),
        "FRAME_CLASS 1".into(),
        "FRAME_TYPE 1".into(),
        format!("SIM_RATE_HZ {physics_rate_hz}"),
        "# The ESCs (the airframe's esc section).".into(),
        format!("MOT_PWM_MIN {}", e.pwm_min_us),
        format!("MOT_PWM_MAX {}", e.pwm_max_us),
        format!("MOT_SPIN_MIN {}", e.spin_min),
        format!("MOT_SPIN_MAX {}", e.spin_max),
        format!(
            "MOT_SPIN_ARM {}",
            (e.spin_min * 0.67 * 100.0).round() / 100.0
        ),
        format!("MOT_THST_EXPO {}", e.thrust_expo),
        format!("MOT_THST_HOVER {:.3}", airframe.hover_throttle()),
        "# Limits of the airframe's controller section, in ArduPilot's units.".into(),
        format!("LOIT_SPEED {}", cm(c.max_speed_mps)),
        format!("LOIT_ACC_MAX {}", cm(c.max_accel_mps2)),
        format!("LOIT_BRK_ACCEL {}", cm(c.brake_accel_mps2)),
        format!("LOIT_BRK_JERK {}", cm(c.max_jerk_mps3)),
        format!("PILOT_SPEED_UP {}", cm(c.max_climb_mps)),
        format!("PILOT_SPEED_DN {}", cm(c.max_descent_mps)),
        format!("PILOT_ACCEL_Z {}", cm(c.max_accel_z_mps2)),
        format!("PILOT_Y_RATE {}", c.max_yaw_rate_dps),
        format!("ANGLE_MAX {}", cm(c.max_tilt_deg)),
        format!("LAND_SPEED {}", cm(c.land_speed_mps)),
        "# The take-off height is flown by the stick (GazeRace eases it off near the height)."
            .into(),
        "PILOT_TKOFF_ALT 0".into(),
        "# Mode switch on channel 5: slot 1 Loiter, slot 2 Land, the rest Loiter.".into(),
        "FLTMODE_CH 5".into(),
        format!("FLTMODE1 {}", modes::LOITER),
        format!("FLTMODE2 {}", modes::LAND),
        format!("FLTMODE3 {}", modes::LOITER),
        format!("FLTMODE4 {}", modes::LOITER),
        format!("FLTMODE5 {}", modes::LOITER),
        format!("FLTMODE6 {}", modes::LOITER),
        "# RC input as GazeRace sends it: 1000-2000 us, centre 1500.".into(),
    ];
    for ch in 1..=8 {
        p.push(format!("RC{ch}_MIN 1000"));
        p.push(format!("RC{ch}_MAX 2000"));
        p.push(format!("RC{ch}_TRIM 1500"));
    }
    p.extend(
        [
            "# A calibrated IMU and compass, as ArduPilot's own SITL defaults give.",
            "INS_ACCOFFS_X 0.001",
            "INS_ACCOFFS_Y 0.001",
            "INS_ACCOFFS_Z 0.001",
            "INS_ACCSCAL_X 1.001",
            "INS_ACCSCAL_Y 1.001",
            "INS_ACCSCAL_Z 1.001",
            "INS_ACC2OFFS_X 0.001",
            "INS_ACC2OFFS_Y 0.001",
            "INS_ACC2OFFS_Z 0.001",
            "INS_ACC2SCAL_X 1.001",
            "INS_ACC2SCAL_Y 1.001",
            "INS_ACC2SCAL_Z 1.001",
            "COMPASS_OFS_X 5",
            "COMPASS_OFS_Y 13",
            "COMPASS_OFS_Z -18",
            "COMPASS_OFS2_X 5",
            "COMPASS_OFS2_Y 13",
            "COMPASS_OFS2_Z -18",
            "COMPASS_OFS3_X 5",
            "COMPASS_OFS3_Y 13",
            "COMPASS_OFS3_Z -18",
            "# Yaw rate gains of ArduPilot's SITL defaults for this class of quad.",
            "ATC_RAT_YAW_P 0.3",
            "ATC_RAT_YAW_I 0.02",
            "# RC lost: ArduPilot's own failsafe (land).",
            "FS_THR_ENABLE 1",
            "# No GPS quality wait beyond the EKF's own (a simulated GPS is good at once).",
            "EK3_GPS_CHECK 0",
            "LOG_DISARMED 0",
        ]
        .map(String::from),
    );
    p.join("\n") + "\n"
}

static NEXT_INSTANCE: AtomicU32 = AtomicU32::new(0);

fn tcp_free(port: u16) -> bool {
    TcpListener::bind(("127.0.0.1", port)).is_ok()
}

/// One running `arducopter`. Dropping it stops the process; its working directory (logs,
/// console output) is left where it is.
pub struct Sitl {
    child: Child,
    dir: PathBuf,
    instance: u32,
    servo: UdpSocket,
    rc: UdpSocket,
    rc_addr: SocketAddr,
    tcp: TcpStream,
    parser: Parser,
    seq: u8,
    /// Where replies go (the sender of the servo packets).
    peer: Option<SocketAddr>,
    /// The frame count of the last servo packet: one that repeats it means our reply was lost.
    last_frame: Option<u32>,
    wall_timeout: Duration,
}

impl Sitl {
    /// Starts `binary` in `dir` (made if missing; its parameter file written there) for this
    /// airframe at this physics rate, and connects to it. `wall_timeout` bounds every wait
    /// for an answer.
    pub fn start(
        binary: &Path,
        dir: &Path,
        airframe: &Airframe,
        physics_rate_hz: u32,
        wall_timeout: Duration,
    ) -> Result<Sitl, AutopilotError> {
        let io = |what: &str, e: std::io::Error| AutopilotError::Io {
            what: format!("{what} ({})", dir.display()),
            source: e,
        };
        std::fs::create_dir_all(dir).map_err(|e| io("making the SITL's directory", e))?;
        std::fs::write(dir.join(PARAM_FILE), parameters(airframe, physics_rate_hz))
            .map_err(|e| io("writing its parameters", e))?;
        let (instance, servo) = Self::claim_instance()?;
        // Short reads, so a process that died is noticed at once rather than after the
        // whole wait.
        servo
            .set_read_timeout(Some(wall_timeout.min(Duration::from_millis(200))))
            .map_err(|e| io("servo socket", e))?;
        let console = std::fs::File::create(dir.join(CONSOLE_LOG))
            .map_err(|e| io("creating its console log", e))?;
        let console2 = console.try_clone().map_err(|e| io("console log", e))?;
        let binary_abs = std::fs::canonicalize(binary).unwrap_or_else(|_| binary.to_owned());
        let child = Command::new(&binary_abs)
            .current_dir(dir)
            .args(["-w", "-M", "JSON:127.0.0.1", "--speedup"])
            .arg(SPEEDUP.to_string())
            .arg(format!("-I{instance}"))
            .args(["--home", SITL_HOME, "--defaults", PARAM_FILE])
            .stdin(Stdio::null())
            .stdout(console)
            .stderr(console2)
            .spawn()
            .map_err(|source| AutopilotError::Spawn {
                binary: binary_abs.clone(),
                source,
            })?;
        let mut child = KillOnDrop(Some(child));
        let rc = UdpSocket::bind("127.0.0.1:0").map_err(|e| io("RC socket", e))?;
        let tcp = connect_mavlink(5760 + 10 * instance as u16, &mut child, dir)?;
        Ok(Sitl {
            child: child.0.take().expect("still held"),
            dir: dir.to_owned(),
            instance,
            servo,
            rc,
            rc_addr: SocketAddr::from(([127, 0, 0, 1], 5501 + 10 * instance as u16)),
            tcp,
            parser: Parser::default(),
            seq: 0,
            peer: None,
            last_frame: None,
            wall_timeout,
        })
    }

    /// A free instance number, holding its servo port.
    fn claim_instance() -> Result<(u32, UdpSocket), AutopilotError> {
        for _ in 0..MAX_INSTANCES {
            let i = NEXT_INSTANCE.fetch_add(1, Ordering::Relaxed) % MAX_INSTANCES;
            let base = 10 * i as u16;
            if !(tcp_free(5760 + base) && tcp_free(5762 + base) && tcp_free(5763 + base)) {
                continue;
            }
            // Its RC input and the port its JSON backend sends from.
            if UdpSocket::bind(("127.0.0.1", 5501 + base)).is_err()
                || UdpSocket::bind(("127.0.0.1", 9003 + base)).is_err()
            {
                continue;
            }
            if let Ok(s) = UdpSocket::bind(("127.0.0.1", 9002 + base)) {
                return Ok((i, s));
            }
        }
        Err(AutopilotError::NoFreeInstance)
    }

    /// The process's exit status if it has stopped.
    fn exited(&mut self) -> Option<String> {
        exit_status(&mut self.child)
    }

    /// The last lines of its console output.
    pub fn console_tail(&self) -> String {
        console_tail(&self.dir)
    }

    /// The working directory (parameters, console log, ArduPilot's `logs/`).
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The instance number (`-I`).
    pub fn instance(&self) -> u32 {
        self.instance
    }

    /// Waits for the next servo packet (a repeated one is answered with `repeat_reply`
    /// without being returned).
    pub fn recv_servo(&mut self, repeat_reply: &str) -> Result<ServoPacket, AutopilotError> {
        let mut buf = [0u8; 256];
        let t0 = Instant::now();
        loop {
            match self.servo.recv_from(&mut buf) {
                Ok((n, from)) => {
                    let parsed = ServoPacket::parse(&buf[..n]);
                    let repeat = parsed.as_ref().is_ok_and(|p| {
                        self.peer.is_some() && self.last_frame == Some(p.frame_count)
                    });
                    if repeat {
                        self.reply(repeat_reply)?;
                    }
                    let p = match parsed {
                        Ok(p) if !repeat => p,
                        // Garbage or repeats: answered (or not), but still within the wait.
                        _ => {
                            if t0.elapsed() >= self.wall_timeout {
                                return Err(AutopilotError::NotAnswering {
                                    waited_s: t0.elapsed().as_secs_f64(),
                                    what: "new servo packets".into(),
                                    log: self.console_tail(),
                                });
                            }
                            continue;
                        }
                    };
                    self.peer = Some(from);
                    self.last_frame = Some(p.frame_count);
                    return Ok(p);
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    if let Some(status) = self.exited() {
                        return Err(AutopilotError::Exited {
                            status,
                            log: self.console_tail(),
                        });
                    }
                    if t0.elapsed() >= self.wall_timeout {
                        return Err(AutopilotError::NotAnswering {
                            waited_s: t0.elapsed().as_secs_f64(),
                            what: "servo packets".into(),
                            log: self.console_tail(),
                        });
                    }
                }
                Err(e) => {
                    return Err(AutopilotError::Io {
                        what: "reading servo packets".into(),
                        source: e,
                    });
                }
            }
        }
    }

    /// Sends the state line to the process that sent the last servo packet.
    pub fn reply(&mut self, json: &str) -> Result<(), AutopilotError> {
        if let Some(peer) = self.peer {
            self.servo
                .send_to(json.as_bytes(), peer)
                .map_err(|e| AutopilotError::Io {
                    what: "sending the state".into(),
                    source: e,
                })?;
        }
        Ok(())
    }

    /// Sends one RC frame (channels 1–8, µs).
    pub fn send_rc(&self, channels: &[u16; 8]) -> Result<(), AutopilotError> {
        self.rc
            .send_to(&rc_frame(channels), self.rc_addr)
            .map(|_| ())
            .map_err(|e| AutopilotError::Io {
                what: "sending RC input".into(),
                source: e,
            })
    }

    /// The MAVLink messages that have arrived since the last call.
    pub fn poll(&mut self) -> Vec<Message> {
        let mut buf = [0u8; 4096];
        let mut out = Vec::new();
        loop {
            match self.tcp.read(&mut buf) {
                Ok(0) => break,
                Ok(n) => out.extend(self.parser.push(&buf[..n])),
                Err(_) => break,
            }
        }
        out
    }

    /// Sends a MAVLink message to the vehicle.
    pub fn send(&mut self, m: &Message) -> Result<(), AutopilotError> {
        let frame = m.encode(self.seq);
        self.seq = self.seq.wrapping_add(1);
        self.tcp.write_all(&frame).map_err(|e| AutopilotError::Io {
            what: "sending MAVLink".into(),
            source: e,
        })
    }

    /// Asks the vehicle to arm (`true`) or disarm.
    pub fn arm(&mut self, arm: bool) -> Result<(), AutopilotError> {
        self.send(&Message::CommandLong {
            target_system: 1,
            target_component: 1,
            command: mavlink::MAV_CMD_COMPONENT_ARM_DISARM,
            confirmation: 0,
            params: [if arm { 1.0 } else { 0.0 }, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        })
    }
}

impl Sitl {
    /// Asks the vehicle to change to ArduCopter mode `mode` ([`modes`]).
    pub fn set_mode(&mut self, mode: u32) -> Result<(), AutopilotError> {
        self.send(&Message::CommandLong {
            target_system: 1,
            target_component: 1,
            command: mavlink::MAV_CMD_DO_SET_MODE,
            confirmation: 0,
            params: [1.0, mode as f32, 0.0, 0.0, 0.0, 0.0, 0.0],
        })
    }
}

impl Drop for Sitl {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn exit_status(child: &mut Child) -> Option<String> {
    match child.try_wait() {
        Ok(Some(s)) => Some(s.to_string()),
        _ => None,
    }
}

/// The last lines of the console output in `dir`.
fn console_tail(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join(CONSOLE_LOG)).unwrap_or_default();
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    lines[lines.len().saturating_sub(8)..].join("\n")
}

/// A child process killed if the start fails half-way.
struct KillOnDrop(Option<Child>);

impl Drop for KillOnDrop {
    fn drop(&mut self) {
        if let Some(c) = &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// Connects to the SITL's MAVLink port, waiting while it starts.
fn connect_mavlink(
    port: u16,
    child: &mut KillOnDrop,
    dir: &Path,
) -> Result<TcpStream, AutopilotError> {
    let t0 = Instant::now();
    loop {
        if let Ok(s) = TcpStream::connect(("127.0.0.1", port)) {
            s.set_nonblocking(true).ok();
            s.set_nodelay(true).ok();
            return Ok(s);
        }
        if let Some(status) = child.0.as_mut().and_then(exit_status) {
            return Err(AutopilotError::Exited {
                status,
                log: console_tail(dir),
            });
        }
        if t0.elapsed() > Duration::from_secs(CONNECT_TIMEOUT_S) {
            return Err(AutopilotError::NotAnswering {
                waited_s: CONNECT_TIMEOUT_S as f64,
                what: format!("its MAVLink port {port}"),
                log: console_tail(dir),
            });
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_parameter_file_carries_the_airframe_in_arducopter_units() {
        let a = Airframe::default_iris();
        let p = parameters(&a, 1200);
        for line in [
            "SIM_RATE_HZ 1200",
            "MOT_SPIN_MIN 0.15",
            "MOT_SPIN_MAX 0.95",
            "MOT_THST_EXPO 0.65",
            "LOIT_SPEED 1250",
            "PILOT_Y_RATE 90",
            "ANGLE_MAX 4500",
            "FLTMODE1 5",
            "FLTMODE2 9",
        ] {
            assert!(p.lines().any(|l| l == line), "missing {line}");
        }
        // Every line is a comment or `NAME value`, as ArduPilot's parser wants.
        for l in p.lines().filter(|l| !l.starts_with('#')) {
            let parts: Vec<&str> = l.split(' ').collect();
            assert_eq!(parts.len(), 2, "{l}");
            assert!(parts[1].parse::<f64>().is_ok(), "{l}");
        }
    }
}
