//! One race attempt as the game runs it, with no window: the countdown, the fixed-step sim
//! decoupled from the frame rate (an accumulator, and interpolation for drawing), the pilot
//! asked for a command on every step (a bot, a replay, or a person through
//! [`crate::input::HumanPilot`] and the eye pilot), and the end (finished or crashed).
//! Deterministic given the commands: the frame rate changes when steps happen, never what they
//! compute.

use crate::airframe::Airframe;
use crate::control::{Command, DroneState, FlightPhase};
use crate::gaze::StepClock;
use crate::pilot::Pilot;
use crate::race::RaceEvent;
use crate::run::{Run, RunConfig, RunOutcome};
use crate::scene::{GateLook, RotorSpin, gate_looks};
use crate::sim::CrashReason;
use crate::track::Track;
use glam::Vec3;
use std::time::{Duration, Instant};

/// Length of the countdown before the drone may arm, s.
pub const COUNTDOWN_S: f64 = 3.0;
/// At most this much sim time is stepped per frame; a slower frame makes the game run slow
/// rather than spiral (each step costs wall time).
pub const MAX_STEP_PER_FRAME_S: f64 = 0.25;

/// Where the attempt is.
#[derive(Debug, Clone, PartialEq)]
pub enum Stage {
    /// Counting down; the sim does not run.
    Countdown {
        /// Seconds left.
        left_s: f64,
    },
    /// Flying.
    Racing,
    /// Every lap is done.
    Finished,
    /// The drone crashed.
    Crashed(CrashReason),
}

/// One attempt.
pub struct Session {
    run: Run,
    pilot: Box<dyn Pilot>,
    stage: Stage,
    accumulator_s: f64,
    previous: DroneState,
    spin: RotorSpin,
    looks: Vec<GateLook>,
    trail: Vec<Vec3>,
    last_command: Command,
    events_seen: usize,
    pilot_name: String,
    /// ArduPilot flying the drone, when the attempt goes through it.
    autopilot: Option<Box<crate::autopilot::ArduPilotLink>>,
    /// Why ArduPilot stopped flying this attempt (the built-in controller then lands).
    autopilot_lost: Option<String>,
    /// What ArduPilot did before it was lost.
    lost_report: Option<crate::autopilot::AutopilotReport>,
    /// The wall-clock instant of the step being taken (for pilots fed in real time).
    clock: StepClock,
}

impl Session {
    /// A new attempt on `track` flown by `pilot`, starting with the countdown (`countdown:
    /// false` skips it). `pilot_name` is the person's name the run is recorded under.
    pub fn new(
        track: &Track,
        airframe: &Airframe,
        cfg: RunConfig,
        pilot: Box<dyn Pilot>,
        pilot_name: &str,
        countdown: bool,
    ) -> Self {
        Self::with_run(
            Run::new(track, airframe, pilot_name, cfg),
            airframe,
            pilot,
            pilot_name,
            countdown,
        )
    }

    /// As [`Session::new`], with ArduPilot SITL as the flight controller: starts it and waits
    /// until it is ready (a few seconds), or says why it cannot fly.
    pub fn with_ardupilot(
        track: &Track,
        airframe: &Airframe,
        cfg: RunConfig,
        pilot: Box<dyn Pilot>,
        pilot_name: &str,
        countdown: bool,
        opts: &crate::autopilot::ArduPilotOptions,
    ) -> Result<Self, crate::autopilot::AutopilotError> {
        let run = Run::with_external_autopilot(
            track,
            airframe,
            pilot_name,
            cfg,
            crate::autopilot::ARDUPILOT_NAME,
        );
        let link = crate::autopilot::ArduPilotLink::start(&run, airframe, opts)?;
        let mut session = Self::with_run(run, airframe, pilot, pilot_name, countdown);
        session.autopilot = Some(Box::new(link));
        Ok(session)
    }

    fn with_run(
        run: Run,
        airframe: &Airframe,
        pilot: Box<dyn Pilot>,
        pilot_name: &str,
        countdown: bool,
    ) -> Self {
        let track = run.track().clone();
        let track = &track;
        let previous = *run.sim().state();
        let mut looks = Vec::new();
        gate_looks(track, run.race(), &mut looks);
        Self {
            run,
            pilot,
            stage: if countdown {
                Stage::Countdown {
                    left_s: COUNTDOWN_S,
                }
            } else {
                Stage::Racing
            },
            accumulator_s: 0.0,
            previous,
            spin: RotorSpin::for_airframe(airframe),
            looks,
            trail: Vec::new(),
            last_command: Command::HOLD,
            events_seen: 0,
            pilot_name: pilot_name.to_owned(),
            autopilot: None,
            autopilot_lost: None,
            lost_report: None,
            clock: StepClock::default(),
        }
    }

    /// Advances by `dt_s` of game time (wall time × time scale): counts down, then runs as
    /// many fixed sim steps as fit, asking the pilot for each step's command. Returns the race
    /// events that happened. The pilot is never asked during the countdown or after the end.
    pub fn advance(&mut self, dt_s: f64) -> Vec<RaceEvent> {
        self.advance_at(dt_s, Instant::now(), 1.0)
    }

    /// The clock that tells a real-time pilot (the eyes) which wall-clock instant the step
    /// being taken stands for ([`StepClock`]).
    pub fn step_clock(&self) -> StepClock {
        self.clock.clone()
    }

    /// As [`Session::advance`], the frame's batch ending at wall-clock `now`, with
    /// `wall_s_per_sim_s` wall seconds per sim second (1 / the time scale): each step's
    /// instant goes on the [`StepClock`] before the pilot is asked, so that a real-time input
    /// acts at the step of its own arrival.
    pub fn advance_at(&mut self, dt_s: f64, now: Instant, wall_s_per_sim_s: f64) -> Vec<RaceEvent> {
        match &mut self.stage {
            Stage::Countdown { left_s } => {
                *left_s -= dt_s.max(0.0);
                if *left_s <= 0.0 {
                    self.stage = Stage::Racing;
                }
                return Vec::new();
            }
            Stage::Racing => {}
            Stage::Finished | Stage::Crashed(_) => return Vec::new(),
        }
        let step_s = self.run.sim().dt_s() as f64;
        self.accumulator_s += dt_s.clamp(0.0, MAX_STEP_PER_FRAME_S);
        while self.accumulator_s >= step_s && self.stage == Stage::Racing {
            self.accumulator_s -= step_s;
            // This step ends the sim time still owed to `now` earlier.
            let behind = Duration::from_secs_f64((self.accumulator_s * wall_s_per_sim_s).max(0.0));
            self.clock
                .set(Some((now.checked_sub(behind).unwrap_or(now), now)));
            let cmd = self.pilot.command(&self.run.observation());
            self.step(cmd);
        }
        let events = self.run.race().events()[self.events_seen..].to_vec();
        self.events_seen = self.run.race().events().len();
        events
    }

    fn step(&mut self, mut cmd: Command) {
        if self.autopilot_lost.is_some() {
            // The built-in controller only lands a drone ArduPilot was flying.
            cmd.toggle_arm = false;
        }
        self.previous = *self.run.sim().state();
        if let Some(link) = &mut self.autopilot
            && let Err(e) = link.before_step(&mut self.run, &cmd)
        {
            self.lose_autopilot(e);
        }
        self.run.step(cmd);
        if let Some(link) = &mut self.autopilot
            && let Err(e) = link.after_step(&self.run)
        {
            self.lose_autopilot(e);
        }
        self.last_command = cmd;
        let sim = self.run.sim();
        self.spin.advance(sim.dt_s(), sim.rotor_thrusts_n());
        let traj = self.run.trajectory();
        if traj.len() > self.trail.len() {
            self.trail
                .extend(traj[self.trail.len()..].iter().map(|s| s.position));
        }
        gate_looks(self.run.track(), self.run.race(), &mut self.looks);
        if let Some(reason) = self.run.sim().crash() {
            self.stage = Stage::Crashed(reason);
        } else if self.run.race().finished() {
            self.stage = Stage::Finished;
        }
    }

    /// ArduPilot failed: it is stopped (what it did is kept for the recording), and the
    /// built-in controller lands the drone; the attempt cannot arm again.
    fn lose_autopilot(&mut self, e: crate::autopilot::AutopilotError) {
        if let Some(link) = self.autopilot.take() {
            self.lost_report = Some(link.report());
        }
        self.run.hand_over_to_builtin();
        self.autopilot_lost = Some(e.to_string());
    }

    /// What ArduPilot is doing, for the HUD: its mode, armed state and last text; or why it
    /// stopped. `None` when the built-in controller flies.
    pub fn autopilot_status(&self) -> Option<String> {
        if let Some(why) = &self.autopilot_lost {
            let first = why.lines().next().unwrap_or_default();
            return Some(format!(
                "ArduPilot lost ({first}): the built-in controller lands"
            ));
        }
        let link = self.autopilot.as_ref()?;
        let (mode, armed) = link.mode();
        let mode = mode.map(crate::autopilot::mode_name).unwrap_or("?");
        let said = link.texts().last().map(|t| t.text.as_str()).unwrap_or("");
        Some(format!(
            "ArduPilot {mode} {} · {said}",
            if armed { "armed" } else { "disarmed" }
        ))
    }

    /// Why ArduPilot stopped flying this attempt, if it did.
    pub fn autopilot_lost(&self) -> Option<&str> {
        self.autopilot_lost.as_deref()
    }

    /// What ArduPilot did so far (up to its loss, if it was lost), when it flew this
    /// attempt.
    pub fn autopilot_report(&self) -> Option<crate::autopilot::AutopilotReport> {
        match &self.autopilot {
            Some(l) => Some(l.report()),
            None => self.lost_report.clone(),
        }
    }

    /// The state to draw: between the last two steps, by how far game time has run past the
    /// last one (so motion is smooth at any frame rate).
    pub fn interpolated_state(&self) -> DroneState {
        let cur = *self.run.sim().state();
        let alpha = (self.accumulator_s / self.run.sim().dt_s() as f64).clamp(0.0, 1.0) as f32;
        DroneState {
            position: self.previous.position.lerp(cur.position, alpha),
            attitude: self.previous.attitude.slerp(cur.attitude, alpha),
            velocity: self.previous.velocity.lerp(cur.velocity, alpha),
            ..cur
        }
    }

    /// The stage.
    pub fn stage(&self) -> &Stage {
        &self.stage
    }
    /// The run (sim, race, trajectory).
    pub fn run(&self) -> &Run {
        &self.run
    }
    /// The flight phase.
    pub fn phase(&self) -> FlightPhase {
        self.run.sim().phase()
    }
    /// How each gate looks now.
    pub fn gate_looks(&self) -> &[GateLook] {
        &self.looks
    }
    /// The trail so far, m.
    pub fn trail(&self) -> &[Vec3] {
        &self.trail
    }
    /// Blade angles, rad.
    pub fn rotor_angles_rad(&self) -> [f32; 4] {
        self.spin.angles_rad()
    }
    /// Sim steps run so far.
    pub fn steps(&self) -> u64 {
        self.run.sim().step_index()
    }
    /// The command of the last step.
    pub fn last_command(&self) -> Command {
        self.last_command
    }
    /// True while the drone may fly (after the countdown, before the end): the only stage in
    /// which a person's arm press counts.
    pub fn is_racing(&self) -> bool {
        self.stage == Stage::Racing
    }
    /// Completed laps so far.
    pub fn laps_done(&self) -> usize {
        self.run
            .race()
            .laps()
            .iter()
            .filter(|l| l.completed)
            .count()
    }
    /// What the attempt produced so far (complete once it is finished or crashed).
    pub fn outcome(&self) -> RunOutcome {
        self.run.outcome(&self.pilot_name)
    }
    /// Ends the attempt and hands over what it produced.
    pub fn finish(self) -> RunOutcome {
        self.run.finish(&self.pilot_name)
    }
}
