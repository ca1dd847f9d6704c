//! One run flown through ArduPilot SITL: the lockstep loop and the arming sequence.
//!
//! A frame is: the autopilot's servo packet arrives → its status messages are read → the
//! pilot decides → its sticks go out as RC → the PWM becomes rotor thrust → the sim steps one
//! fixed step → the new state goes back as the JSON reply. The autopilot's clock advances
//! only by the replies' timestamps, so the sim owns time.

use super::AutopilotError;
use super::mavlink::{MAV_CMD_COMPONENT_ARM_DISARM, MAV_MODE_FLAG_SAFETY_ARMED, Message};
use super::sitl::{MODE_SWITCH_LAND_US, MODE_SWITCH_LOITER_US, Sitl, find_binary, modes};
use super::sitl_json::{SitlState, rc_channels, takeoff_stick, throttle_us};
use crate::airframe::Airframe;
use crate::control::{Command, MotorInput, Sticks};
use crate::pilot::Pilot;
use crate::run::{Run, RunConfig, RunOutcome};
use crate::track::Track;
use glam::Vec3;
use serde::Serialize;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Slowest physics rate ArduPilot accepts: its IMU must sample at 1.8× its 400 Hz loop
/// ("Gyro rate < loop rate" pre-arm failure below), Hz.
pub const MIN_PHYSICS_RATE_HZ: u32 = 720;
/// The physics rate runs through ArduPilot use unless told otherwise (its SIM_RATE_HZ), Hz.
pub const SITL_PHYSICS_RATE_HZ: u32 = 1200;
/// The autopilot's name in replays and tables.
pub const ARDUPILOT_NAME: &str = "ArduPilot";
/// Throttle PWM while disarmed or arming (stick down, as arming wants it), µs.
const THROTTLE_DOWN_US: u16 = 1000;
/// Height below the take-off height at which the pilot gets the sticks, m.
const TAKEOFF_HANDOVER_MARGIN_M: f32 = 0.15;
/// Sim time between retries of a mode change or an arm request, s.
const RETRY_S: f64 = 1.0;
/// Status texts kept for an error message.
const SAID_KEPT: usize = 4;

/// How to run ArduPilot.
#[derive(Debug, Clone)]
pub struct ArduPilotOptions {
    /// The `arducopter` binary; `None`: found as [`super::sitl::find_binary`] says.
    pub binary: Option<PathBuf>,
    /// The SITL's working directory (parameters, console output, ArduPilot's own logs);
    /// kept after the run.
    pub work_dir: PathBuf,
    /// Longest wait for any answer, wall-clock s.
    pub wall_timeout_s: f64,
    /// Longest wait for the pre-arm checks to pass (GPS, EKF) after start, sim s.
    pub ready_timeout_s: f64,
    /// Longest wait from the pilot's arm request to armed, sim s.
    pub arm_timeout_s: f64,
}

impl ArduPilotOptions {
    /// Defaults with the working directory `work_dir`.
    pub fn in_dir(work_dir: PathBuf) -> Self {
        Self {
            binary: None,
            work_dir,
            wall_timeout_s: 10.0,
            ready_timeout_s: 120.0,
            arm_timeout_s: 60.0,
        }
    }
}

/// A text the autopilot sent, with its time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StatusText {
    /// Sim time of the run when it arrived, s (negative: before the run, while warming up).
    pub t_s: f64,
    /// MAV_SEVERITY (0 emergency … 7 debug).
    pub severity: u8,
    /// The text.
    pub text: String,
}

/// What the autopilot did during a run.
#[derive(Debug, Clone, Serialize)]
pub struct AutopilotReport {
    /// Its working directory (console log, ArduPilot's own logs).
    pub dir: PathBuf,
    /// Its instance number.
    pub instance: u32,
    /// Sim time it took to pass its pre-arm checks (GPS, EKF) before the run began, s.
    pub ready_after_s: f64,
    /// Lockstep frames answered during the run.
    pub frames: u64,
    /// Its status texts, in order.
    pub texts: Vec<StatusText>,
    /// Mode and armed changes: (run time s, ArduCopter mode, armed).
    pub modes: Vec<(f64, u32, bool)>,
    /// Wall time of the whole run, start-up included, s.
    pub wall_s: f64,
}

/// What is known of the vehicle from its MAVLink messages.
#[derive(Debug, Default)]
struct Vehicle {
    armed: bool,
    mode: Option<u32>,
    texts: Vec<StatusText>,
    modes: Vec<(f64, u32, bool)>,
    arm_acks: Vec<u8>,
    heartbeats: u64,
}

impl Vehicle {
    fn absorb(&mut self, msgs: Vec<Message>, t_s: f64) {
        for m in msgs {
            match m {
                Message::Heartbeat {
                    autopilot: 3,
                    base_mode,
                    custom_mode,
                    ..
                } => {
                    let armed = base_mode & MAV_MODE_FLAG_SAFETY_ARMED != 0;
                    if self.mode != Some(custom_mode) || self.armed != armed {
                        self.modes.push((t_s, custom_mode, armed));
                    }
                    self.armed = armed;
                    self.mode = Some(custom_mode);
                    self.heartbeats += 1;
                }
                Message::StatusText { severity, text } => self.texts.push(StatusText {
                    t_s,
                    severity,
                    text,
                }),
                Message::CommandAck {
                    command: MAV_CMD_COMPONENT_ARM_DISARM,
                    result,
                } => self.arm_acks.push(result),
                _ => {}
            }
        }
    }

    fn said(&self) -> Vec<String> {
        let n = self.texts.len();
        self.texts[n.saturating_sub(SAID_KEPT)..]
            .iter()
            .map(|t| t.text.clone())
            .collect()
    }
}

/// Where the bridge is in arming, take-off and landing.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Stage {
    Disarmed,
    Arming { since_s: f64, tried_s: f64 },
    TakingOff,
    Flying,
    Landing,
}

/// ArduPilot SITL as the flight controller of one [`Run`], stepped by whoever steps the run
/// (the bench's loop, or the game's frame loop): [`ArduPilotLink::before_step`] waits for the
/// autopilot's servo packet and hands the run its motor input, the caller steps the run,
/// [`ArduPilotLink::after_step`] sends the new state back. The first `toggle_arm` arms in
/// Loiter and takes off to the take-off height; one while flying switches to Land, which
/// lands and disarms. Dropping the link stops the process; its directory stays.
pub struct ArduPilotLink {
    sitl: Sitl,
    vehicle: Vehicle,
    opts: ArduPilotOptions,
    airframe: Airframe,
    home: Vec3,
    dt_s: f64,
    /// The autopilot's clock, s (warm-up included).
    t_ap: f64,
    reply: String,
    /// A servo packet received during the warm-up and not yet answered.
    pending: Option<super::sitl_json::ServoPacket>,
    stage: Stage,
    prev_velocity: Vec3,
    frames: u64,
    ready_after_s: f64,
    wall0: Instant,
}

impl ArduPilotLink {
    /// Starts the process for `run` (made by [`Run::with_external_autopilot`], not yet
    /// stepped) and waits, answering in lockstep with the drone still on the pad, until it
    /// passes its pre-arm checks.
    pub fn start(
        run: &Run,
        airframe: &Airframe,
        opts: &ArduPilotOptions,
    ) -> Result<ArduPilotLink, AutopilotError> {
        let wall0 = Instant::now();
        let rate_hz = run.config().sim.physics_rate_hz;
        if rate_hz < MIN_PHYSICS_RATE_HZ {
            return Err(AutopilotError::RateTooLow {
                rate_hz,
                min_hz: MIN_PHYSICS_RATE_HZ,
            });
        }
        let binary = find_binary(opts.binary.as_deref())?;
        let sitl = Sitl::start(
            &binary,
            &opts.work_dir,
            airframe,
            rate_hz,
            Duration::from_secs_f64(opts.wall_timeout_s),
        )?;
        let home = run.track().start_position();
        let pad = SitlState::of(run.sim().state(), Vec3::ZERO, home, 0.0);
        let mut link = ArduPilotLink {
            sitl,
            vehicle: Vehicle::default(),
            opts: opts.clone(),
            airframe: airframe.clone(),
            home,
            dt_s: f64::from(run.sim().dt_s()),
            t_ap: 0.0,
            reply: pad.to_json(),
            pending: None,
            stage: Stage::Disarmed,
            prev_velocity: run.sim().state().velocity,
            frames: 0,
            ready_after_s: 0.0,
            wall0,
        };
        link.warm_up(pad)?;
        Ok(link)
    }

    /// The drone stands still on the pad while the autopilot finds its position. It is ready
    /// when it accepts an arm request (every pre-arm check passed); it is then disarmed
    /// again, and the run begins once a heartbeat says so.
    fn warm_up(&mut self, pad: SitlState) -> Result<(), AutopilotError> {
        let mut tried = f64::NEG_INFINITY;
        let mut disarm_sent_at_beat = None;
        loop {
            let packet = self.sitl.recv_servo(&self.reply)?;
            self.vehicle.absorb(self.sitl.poll(), self.t_ap);
            match disarm_sent_at_beat {
                None if self.vehicle.arm_acks.contains(&0) => {
                    self.sitl.arm(false)?;
                    disarm_sent_at_beat = Some(self.vehicle.heartbeats);
                }
                None if self.t_ap - tried >= RETRY_S => {
                    self.vehicle.arm_acks.clear();
                    if self.vehicle.mode != Some(modes::LOITER) {
                        self.sitl.set_mode(modes::LOITER)?;
                    }
                    self.sitl.arm(true)?;
                    tried = self.t_ap;
                }
                Some(beat) if self.vehicle.heartbeats > beat + 1 && !self.vehicle.armed => {
                    // Answered by the run's first step.
                    self.pending = Some(packet);
                    break;
                }
                _ => {}
            }
            if self.t_ap > self.opts.ready_timeout_s {
                return Err(AutopilotError::NotReady {
                    what: "did not pass its pre-arm checks".into(),
                    waited_s: self.t_ap,
                    said: self.vehicle.said(),
                });
            }
            self.sitl.send_rc(&rc_channels(
                &Sticks::CENTER,
                THROTTLE_DOWN_US,
                MODE_SWITCH_LOITER_US,
            ))?;
            self.t_ap += self.dt_s;
            self.reply = SitlState {
                timestamp_s: self.t_ap,
                ..pad
            }
            .to_json();
            self.sitl.reply(&self.reply)?;
        }
        self.vehicle.arm_acks.clear();
        self.ready_after_s = self.t_ap;
        // Times in the report are run times from here on.
        for t in &mut self.vehicle.texts {
            t.t_s -= self.ready_after_s;
        }
        self.vehicle.modes.clear();
        Ok(())
    }

    /// Before `run` steps with `cmd`: waits for the autopilot's next servo packet, reads its
    /// messages, turns `cmd` into RC input (and arming or landing), and sets the run's motor
    /// input from the PWM.
    pub fn before_step(&mut self, run: &mut Run, cmd: &Command) -> Result<(), AutopilotError> {
        let packet = match self.pending.take() {
            Some(p) => p,
            None => self.sitl.recv_servo(&self.reply)?,
        };
        self.frames += 1;
        let t = run.sim().time_s();
        self.vehicle.absorb(self.sitl.poll(), t);
        let height_m = run.sim().state().height_m;
        let takeoff_m = self.airframe.controller.takeoff_height_m;
        if cmd.toggle_arm {
            self.stage = match self.stage {
                Stage::Disarmed => Stage::Arming {
                    since_s: t,
                    tried_s: f64::NEG_INFINITY,
                },
                Stage::TakingOff | Stage::Flying => Stage::Landing,
                s => s,
            };
        }
        self.stage = match self.stage {
            Stage::Arming { since_s, tried_s } if !self.vehicle.armed => {
                if t - since_s > self.opts.arm_timeout_s {
                    return Err(AutopilotError::NotReady {
                        what: "refused to arm".into(),
                        waited_s: t - since_s,
                        said: self.vehicle.said(),
                    });
                }
                let mut tried_s = tried_s;
                // An accepted arm is given a few heartbeats to show; then it is asked again.
                let accepted = self.vehicle.arm_acks.last() == Some(&0);
                let wait_s = if accepted { 3.0 * RETRY_S } else { RETRY_S };
                if t - tried_s >= wait_s {
                    self.vehicle.arm_acks.clear();
                    if self.vehicle.mode != Some(modes::LOITER) {
                        self.sitl.set_mode(modes::LOITER)?;
                    }
                    self.sitl.arm(true)?;
                    tried_s = t;
                }
                Stage::Arming { since_s, tried_s }
            }
            Stage::Arming { .. } => {
                self.vehicle.arm_acks.clear();
                Stage::TakingOff
            }
            Stage::TakingOff | Stage::Flying | Stage::Landing if !self.vehicle.armed => {
                Stage::Disarmed
            }
            Stage::TakingOff if height_m >= takeoff_m - TAKEOFF_HANDOVER_MARGIN_M => Stage::Flying,
            s => s,
        };
        let (sticks, throttle, mode_switch) = match self.stage {
            Stage::Disarmed | Stage::Arming { .. } => {
                (Sticks::CENTER, THROTTLE_DOWN_US, MODE_SWITCH_LOITER_US)
            }
            Stage::TakingOff => {
                let stick = takeoff_stick(takeoff_m - height_m);
                (Sticks::CENTER, throttle_us(stick), MODE_SWITCH_LOITER_US)
            }
            Stage::Flying => (
                cmd.sticks,
                throttle_us(cmd.sticks.throttle),
                MODE_SWITCH_LOITER_US,
            ),
            Stage::Landing => (cmd.sticks, throttle_us(0.0), MODE_SWITCH_LAND_US),
        };
        self.sitl
            .send_rc(&rc_channels(&sticks, throttle, mode_switch))?;
        let esc = &self.airframe.esc;
        let max_thrust_n = self.airframe.max_thrust_per_rotor_n;
        let thrust_n: [f32; 4] =
            std::array::from_fn(|i| esc.thrust_fraction(packet.pwm_us[i]) * max_thrust_n);
        run.set_motor_input(MotorInput {
            thrust_n,
            armed: self.vehicle.armed,
            landing: self.vehicle.mode == Some(modes::LAND),
        });
        Ok(())
    }

    /// After `run` stepped: sends its new state to the autopilot.
    pub fn after_step(&mut self, run: &Run) -> Result<(), AutopilotError> {
        self.t_ap += self.dt_s;
        let s = *run.sim().state();
        let accel = (s.velocity - self.prev_velocity) / self.dt_s as f32;
        self.prev_velocity = s.velocity;
        self.reply = SitlState::of(&s, accel, self.home, self.t_ap).to_json();
        self.sitl.reply(&self.reply)
    }

    /// The autopilot's mode (ArduCopter's number) and armed state, as last heard.
    pub fn mode(&self) -> (Option<u32>, bool) {
        (self.vehicle.mode, self.vehicle.armed)
    }

    /// Its status texts so far (run times).
    pub fn texts(&self) -> &[StatusText] {
        &self.vehicle.texts
    }

    /// What it did so far.
    pub fn report(&self) -> AutopilotReport {
        AutopilotReport {
            dir: self.sitl.dir().to_owned(),
            instance: self.sitl.instance(),
            ready_after_s: self.ready_after_s,
            frames: self.frames,
            texts: self.vehicle.texts.clone(),
            modes: self.vehicle.modes.clone(),
            wall_s: self.wall0.elapsed().as_secs_f64(),
        }
    }
}

/// A mode number as ArduCopter names it.
pub fn mode_name(mode: u32) -> &'static str {
    match mode {
        0 => "STABILIZE",
        2 => "ALT_HOLD",
        3 => "AUTO",
        4 => "GUIDED",
        5 => "LOITER",
        6 => "RTL",
        9 => "LAND",
        16 => "POSHOLD",
        _ => "other",
    }
}

/// Flies one run of `pilot` on `track` through ArduPilot, as [`crate::run::fly`] does with the
/// built-in controller ([`ArduPilotLink`] says how).
pub fn fly(
    track: &Track,
    airframe: &Airframe,
    pilot: &mut dyn Pilot,
    cfg: RunConfig,
    opts: &ArduPilotOptions,
) -> Result<(RunOutcome, AutopilotReport), AutopilotError> {
    let name = pilot.name().to_owned();
    let mut run = Run::with_external_autopilot(track, airframe, &name, cfg, ARDUPILOT_NAME);
    let mut link = ArduPilotLink::start(&run, airframe, opts)?;
    while !run.done() {
        let cmd = pilot.command(&run.observation());
        link.before_step(&mut run, &cmd)?;
        run.step(cmd);
        link.after_step(&run)?;
    }
    let report = link.report();
    Ok((run.finish(&name), report))
}
