//! One run: a pilot flies a track for N laps in the deterministic sim, with race timing,
//! trajectory recording, the trajectory hash and the replay. Used by the bench, the tests and
//! (step by step) by the game.

pub mod film;

use crate::airframe::Airframe;
use crate::control::{Command, FlightEvent, FlightPhase, TakeoffRefusal};
use crate::hash::TrajectoryHash;
use crate::pilot::{Observation, Pilot};
use crate::race::{
    LapMetrics, REPLAY_FORMAT_VERSION, Race, RaceEvent, Replay, TrajectoryHasher, TrajectorySample,
};
use crate::sim::{CrashReason, Sim, SimConfig};
use crate::track::Track;
use serde::{Deserialize, Serialize};

/// Default trajectory sampling: every 8th step (50 Hz at 400 Hz physics).
pub const DEFAULT_SAMPLE_EVERY_STEPS: u32 = 8;
/// How long a run may go on after the race ends (landing), s.
const AFTER_FINISH_S: f64 = 15.0;

/// Settings of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunConfig {
    /// Simulation settings; its seed is the run's seed.
    pub sim: SimConfig,
    /// Laps to fly.
    pub laps: u32,
    /// The run is abandoned after this much sim time, s.
    pub max_sim_s: f64,
    /// Record a trajectory sample every this many steps (0 = record none).
    pub sample_every_steps: u32,
    /// End the run as [`RunEnd::Stuck`] when it has come no closer to the next gate (by
    /// [`PROGRESS_M`]) for this long, s; `None`: never (a person in the game may hover as
    /// long as they like). The bench uses 60 s.
    #[serde(default)]
    pub stuck_after_s: Option<f64>,
}

/// How much closer to the next gate counts as progress, m.
pub const PROGRESS_M: f32 = 0.5;

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum RunEnd {
    /// Every lap asked for was flown.
    Completed,
    /// The drone crashed.
    Crashed,
    /// The sim time limit passed first.
    TimeLimit,
    /// No progress toward the next gate for [`RunConfig::stuck_after_s`].
    Stuck {
        /// The gate it did not reach (its id).
        gate: String,
        /// Time without progress, s.
        for_s: f64,
    },
    /// Take-off was refused for good (something above the pad): the run ended at once.
    TakeoffRefused(TakeoffRefusal),
    /// Stopped before any of the above (an outcome taken mid-run, or a person who left).
    Unfinished,
}

impl RunEnd {
    /// One line for tables and messages.
    pub fn describe(&self) -> String {
        match self {
            RunEnd::Completed => "completed".into(),
            RunEnd::Crashed => "crashed".into(),
            RunEnd::TimeLimit => "time limit".into(),
            RunEnd::Stuck { gate, for_s } => {
                format!("stuck: no progress toward gate {gate} for {for_s:.0} s")
            }
            RunEnd::TakeoffRefused(r) => format!("take-off refused: {r:?}"),
            RunEnd::Unfinished => "unfinished".into(),
        }
    }

    /// The kind, without details (for counting): `completed`, `crashed`, `time-limit`,
    /// `stuck`, `takeoff-refused`, `unfinished`.
    pub fn kind(&self) -> &'static str {
        match self {
            RunEnd::Completed => "completed",
            RunEnd::Crashed => "crashed",
            RunEnd::TimeLimit => "time-limit",
            RunEnd::Stuck { .. } => "stuck",
            RunEnd::TakeoffRefused(_) => "takeoff-refused",
            RunEnd::Unfinished => "unfinished",
        }
    }
}

impl RunConfig {
    /// The settings a replay was recorded with (physics rate, flight mode, seed, laps), so that
    /// flying it again gives the same trajectory.
    pub fn of_replay(r: &Replay) -> Self {
        Self {
            sim: SimConfig {
                physics_rate_hz: r.physics_rate_hz,
                flight_mode: r.flight_mode,
                seed: r.seed,
                acro: r.acro,
            },
            laps: r.laps,
            ..Self::default()
        }
    }
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            sim: SimConfig::default(),
            laps: 1,
            max_sim_s: 600.0,
            sample_every_steps: DEFAULT_SAMPLE_EVERY_STEPS,
            stuck_after_s: None,
        }
    }
}

/// Everything a finished run produced.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunOutcome {
    /// Pilot name.
    pub pilot: String,
    /// The run's seed.
    pub seed: u64,
    /// Closed laps (the last may be incomplete or crashed).
    pub laps: Vec<LapMetrics>,
    /// Race events, in order.
    pub events: Vec<RaceEvent>,
    /// Hash of every step's state: equal for bit-identical runs.
    pub trajectory_hash: TrajectoryHash,
    /// Simulated time, s.
    pub sim_seconds: f64,
    /// Steps simulated.
    pub steps: u64,
    /// The crash, if any.
    pub crash: Option<CrashReason>,
    /// How the run ended.
    #[serde(default = "unfinished")]
    pub end: RunEnd,
    /// Sampled trajectory.
    #[serde(skip)]
    pub trajectory: Vec<TrajectorySample>,
    /// The replay of this run.
    #[serde(skip)]
    pub replay: Option<Replay>,
}

fn unfinished() -> RunEnd {
    RunEnd::Unfinished
}

impl RunOutcome {
    /// Writes the run's `trajectory.csv` and (when there is one) `replay.json` into `dir`,
    /// which must exist.
    pub fn save_files(&self, dir: &std::path::Path) -> Result<(), crate::race::RecordError> {
        crate::race::write_trajectory_csv(&dir.join("trajectory.csv"), &self.trajectory)?;
        if let Some(r) = &self.replay {
            r.save(&dir.join("replay.json"))?;
        }
        Ok(())
    }

    /// True when every lap asked for was completed without a crash.
    pub fn all_laps_completed(&self, laps: u32) -> bool {
        all_completed(&self.laps, laps)
    }
}

/// True when `laps` holds `n` laps, each completed without a crash.
fn all_completed(laps: &[LapMetrics], n: u32) -> bool {
    laps.len() as u32 == n && laps.iter().all(|l| l.completed && !l.crashed)
}

/// A run in progress, advanced one step at a time (the game drives it from its frame loop).
/// It keeps its own copy of the track, so a track reloaded from disk never changes a run.
pub struct Run {
    track: Track,
    cfg: RunConfig,
    sim: Sim,
    race: Race,
    hasher: TrajectoryHasher,
    trajectory: Vec<TrajectorySample>,
    /// The command of the last step, for the trajectory's closing sample.
    last_cmd: Command,
    replay: Replay,
    finish_s: Option<f64>,
    /// The order index being approached, the closest it has come (m) and since when, s.
    progress: Option<(usize, f32, f64)>,
    /// Why the run ended early (stuck, take-off refused).
    ended: Option<RunEnd>,
}

impl Run {
    /// A run on a checked track; the drone sits disarmed on the start pad.
    pub fn new(track: &Track, airframe: &Airframe, pilot_name: &str, cfg: RunConfig) -> Self {
        let sim = Sim::new(track, airframe, cfg.sim);
        Self::with_sim(track, airframe, pilot_name, cfg, sim, None)
    }

    /// As [`Run::new`], with the motors driven by the outside autopilot `autopilot` (its
    /// name goes into the replay): call [`Run::set_motor_input`] before each step
    /// ([`Sim::with_external_autopilot`]).
    pub fn with_external_autopilot(
        track: &Track,
        airframe: &Airframe,
        pilot_name: &str,
        cfg: RunConfig,
        autopilot: &str,
    ) -> Self {
        let sim = Sim::with_external_autopilot(track, airframe, cfg.sim);
        Self::with_sim(
            track,
            airframe,
            pilot_name,
            cfg,
            sim,
            Some(autopilot.to_owned()),
        )
    }

    /// The outside autopilot is gone: the built-in controller lands the drone
    /// ([`Sim::hand_over_to_builtin`]).
    pub fn hand_over_to_builtin(&mut self) -> Option<crate::control::FlightEvent> {
        self.sim.hand_over_to_builtin()
    }

    /// The motor commands of an outside autopilot for the next steps.
    pub fn set_motor_input(&mut self, input: crate::control::MotorInput) {
        self.sim.set_motor_input(input);
    }

    fn with_sim(
        track: &Track,
        airframe: &Airframe,
        pilot_name: &str,
        cfg: RunConfig,
        sim: Sim,
        autopilot: Option<String>,
    ) -> Self {
        let replay = Replay {
            version: REPLAY_FORMAT_VERSION,
            seed: cfg.sim.seed,
            pilot: pilot_name.to_owned(),
            track_name: track.name.clone(),
            track_hash: track.content_hash(),
            airframe_hash: airframe.content_hash(),
            physics_rate_hz: cfg.sim.physics_rate_hz,
            flight_mode: cfg.sim.flight_mode,
            acro: if cfg.sim.flight_mode == crate::control::FlightMode::Acro {
                cfg.sim.acro
            } else {
                crate::control::AcroRates::default()
            },
            laps: cfg.laps,
            steps: 0,
            trajectory_hash: TrajectoryHash::default(),
            commands: Vec::new(),
            autopilot,
        };
        Self {
            track: track.clone(),
            cfg,
            sim,
            race: Race::new(track, cfg.laps),
            hasher: TrajectoryHasher::default(),
            trajectory: Vec::new(),
            last_cmd: Command::HOLD,
            replay,
            finish_s: None,
            progress: None,
            ended: None,
        }
    }

    /// What a pilot sees before the next step.
    pub fn observation(&self) -> Observation<'_> {
        Observation {
            step: self.sim.step_index(),
            t_s: self.sim.time_s(),
            state: self.sim.state(),
            phase: self.sim.phase(),
            next_order_index: if self.race.finished() {
                None
            } else {
                Some(self.race.next_order_index())
            },
            lap: self.race.current_lap(),
            track: &self.track,
        }
    }

    /// Advances one step with this command.
    pub fn step(&mut self, cmd: Command) {
        let step = self.sim.step_index();
        let t0 = self.sim.time_s();
        self.replay.push(step, cmd);
        self.last_cmd = cmd;
        let p0 = self.sim.state().position;
        let out = self.sim.step(&cmd);
        if out.flight_event == Some(FlightEvent::TakeoffStarted) {
            self.race.start(t0);
        }
        let s = *self.sim.state();
        let t = self.sim.time_s();
        self.race
            .update(t, p0, s.position, s.velocity.length(), &out);
        self.hasher.add(&s);
        let every = self.cfg.sample_every_steps as u64;
        if every > 0 && step.is_multiple_of(every) {
            self.trajectory
                .push(TrajectorySample::new(t, &s, cmd, self.sim.phase()));
        }
        if let Some(FlightEvent::TakeoffRefused(r @ TakeoffRefusal::Blocked { .. })) =
            out.flight_event
        {
            self.ended = Some(RunEnd::TakeoffRefused(r));
            self.race.abandon(t);
        }
        self.check_progress(t, s.position);
        if t >= self.cfg.max_sim_s {
            self.race.abandon(t);
        }
        if self.race.finished() && self.finish_s.is_none() {
            self.finish_s = Some(t);
        }
    }

    /// Ends the run as stuck when it has come no closer to the next gate for
    /// `stuck_after_s` (before take-off, the clock runs from the start).
    fn check_progress(&mut self, t: f64, position: glam::Vec3) {
        let Some(limit) = self.cfg.stuck_after_s else {
            return;
        };
        if self.race.finished() || self.ended.is_some() {
            return;
        }
        let target = self.race.next_order_index();
        let distance = match (self.race.started(), self.race.next_gate()) {
            (true, Some(g)) => position.distance(glam::Vec3::from(self.track.gates[g].center)),
            _ => f32::INFINITY,
        };
        match &mut self.progress {
            Some((index, best, since)) if *index == target => {
                if distance < *best - PROGRESS_M {
                    *best = distance;
                    *since = t;
                } else if t - *since > limit {
                    let gate = self
                        .race
                        .next_gate()
                        .map(|g| self.track.gates[g].id.clone())
                        .unwrap_or_default();
                    self.ended = Some(RunEnd::Stuck {
                        gate,
                        for_s: t - *since,
                    });
                    self.race.abandon(t);
                }
            }
            _ => self.progress = Some((target, distance, t)),
        }
    }

    /// True when the run is over: the race ended and the drone is down (or gave up landing),
    /// the time limit passed, or it ended early (stuck, take-off refused).
    pub fn done(&self) -> bool {
        if self.ended.is_some() {
            return true;
        }
        let t = self.sim.time_s();
        match self.finish_s {
            Some(f) => {
                matches!(
                    self.sim.phase(),
                    FlightPhase::Disarmed | FlightPhase::Crashed
                ) || t - f > AFTER_FINISH_S
                    || t >= self.cfg.max_sim_s
            }
            None => t >= self.cfg.max_sim_s,
        }
    }

    /// The track this run flies.
    pub fn track(&self) -> &Track {
        &self.track
    }
    /// The settings this run was started with.
    pub fn config(&self) -> &RunConfig {
        &self.cfg
    }
    /// The simulation (read-only).
    pub fn sim(&self) -> &Sim {
        &self.sim
    }
    /// The race (read-only).
    pub fn race(&self) -> &Race {
        &self.race
    }
    /// The trajectory so far.
    pub fn trajectory(&self) -> &[TrajectorySample] {
        &self.trajectory
    }

    /// The command changes so far: (step, command from that step on), step 0 first.
    pub fn commands(&self) -> &[(u64, Command)] {
        &self.replay.commands
    }

    /// Steps flown so far.
    pub fn steps(&self) -> u64 {
        self.sim.step_index()
    }

    /// What the run has produced so far, without ending it: as [`Run::finish`] gives once the
    /// race is over (for a race still on, the lap in progress is left out).
    pub fn outcome(&self, pilot: &str) -> RunOutcome {
        let mut replay = self.replay.clone();
        replay.steps = self.sim.step_index();
        replay.trajectory_hash = self.hasher.finish();
        RunOutcome {
            pilot: pilot.to_owned(),
            seed: self.cfg.sim.seed,
            laps: self.race.laps().to_vec(),
            events: self.race.events().to_vec(),
            trajectory_hash: self.hasher.finish(),
            sim_seconds: self.sim.time_s(),
            steps: self.sim.step_index(),
            crash: self.sim.crash(),
            end: self.end(),
            trajectory: self.trajectory.clone(),
            replay: Some(replay),
        }
    }

    /// How the run has ended so far.
    fn end(&self) -> RunEnd {
        if let Some(e) = &self.ended {
            return e.clone();
        }
        if self.sim.crash().is_some() {
            return RunEnd::Crashed;
        }
        if all_completed(self.race.laps(), self.cfg.laps) {
            return RunEnd::Completed;
        }
        if self.sim.time_s() >= self.cfg.max_sim_s {
            return RunEnd::TimeLimit;
        }
        RunEnd::Unfinished
    }

    /// Ends the run and hands over everything it produced; the trajectory closes with the
    /// final state.
    pub fn finish(mut self, pilot: &str) -> RunOutcome {
        let t = self.sim.time_s();
        self.race.abandon(t);
        // The trajectory ends where the run does, also between two samples (a run cut short
        // at a gate keeps the sample that shows it there).
        let every = self.cfg.sample_every_steps;
        if every > 0
            && self.sim.step_index() > 0
            && self.trajectory.last().is_none_or(|r| r.t_s < t)
        {
            self.trajectory.push(TrajectorySample::new(
                t,
                self.sim.state(),
                self.last_cmd,
                self.sim.phase(),
            ));
        }
        self.outcome(pilot)
    }
}

/// Flies a whole run with one pilot until it is done.
pub fn fly(
    track: &Track,
    airframe: &Airframe,
    pilot: &mut dyn Pilot,
    cfg: RunConfig,
) -> RunOutcome {
    let name = pilot.name().to_owned();
    let mut run = Run::new(track, airframe, &name, cfg);
    while !run.done() {
        let cmd = pilot.command(&run.observation());
        run.step(cmd);
    }
    run.finish(&name)
}

/// Flies `replay` again for exactly its `steps` (or until the run ends sooner) and ends the
/// run there: the deterministic sim gives back the trajectory, gates and laps it had at that
/// step. For an attempt cut short whose journal holds the commands
/// ([`crate::race::read_journal`]); the replay must be flyable on `track` and `airframe`.
pub fn refly(track: &Track, airframe: &Airframe, replay: &Replay) -> RunOutcome {
    let mut cfg = RunConfig::of_replay(replay);
    // The journal's steps bound the run, not a time limit.
    cfg.max_sim_s = f64::INFINITY;
    cfg.stuck_after_s = None;
    let mut pilot = crate::pilot::ReplayPilot::new(replay);
    let mut run = Run::new(track, airframe, &replay.pilot, cfg);
    while run.steps() < replay.steps && !run.done() {
        let cmd = pilot.command(&run.observation());
        run.step(cmd);
    }
    run.finish(&replay.pilot)
}
