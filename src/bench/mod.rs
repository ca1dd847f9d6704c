//! `gazerace bench`: runs laps headless, seeds in parallel, and reports the Table I metrics,
//! trajectory hashes and real-time factors. Outside the core: it reads the wall clock.

use crate::airframe::Airframe;
use crate::autopilot::{ArduPilotOptions, AutopilotError, AutopilotReport};
use crate::hash::TrajectoryHash;
use crate::pilot::{InMode, Pilot, PilotRecipe};
use crate::race::{LapMetrics, Replay};
use crate::run::{RunConfig, RunEnd, fly};
use crate::sim::{CrashReason, SimConfig};
use crate::summary::mean_sd;
use crate::track::Track;
use crate::virtual_pilot::eval::EvalError;
use crate::virtual_pilot::eye_bot::{EyeBot, EyeBotParams};
use serde::Serialize;
use std::io::{IsTerminal, Write};
use std::time::Instant;

/// One run as written to the bench JSON.
#[derive(Debug, Clone, Serialize)]
pub struct BenchRun {
    /// Seed.
    pub seed: u64,
    /// Pilot name.
    pub pilot: String,
    /// Per-lap metrics.
    pub laps: Vec<LapMetrics>,
    /// Trajectory hash.
    pub trajectory_hash: TrajectoryHash,
    /// Simulated time, s.
    pub sim_seconds: f64,
    /// Wall-clock time of the run on its thread, s.
    pub wall_seconds: f64,
    /// sim_seconds / wall_seconds.
    pub realtime_factor: f64,
    /// Physics steps.
    pub steps: u64,
    /// Crash reason, if any.
    pub crash: Option<CrashReason>,
    /// How the run ended (completed, crashed, time limit, stuck, take-off refused).
    pub end: RunEnd,
    /// Race events (gates, misses, collisions), in order; empty unless the batch kept them
    /// ([`Batch::keep_events`]).
    pub events: Vec<crate::race::RaceEvent>,
    /// For the eye bot: what its camera saw and the pipeline read.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eye: Option<Box<EyeSummary>>,
    /// For a run through ArduPilot: its modes, texts and folder.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub autopilot: Option<Box<AutopilotReport>>,
    /// The sampled trajectory and the replay, when the batch kept them
    /// ([`Batch::keep_recordings`]; not serialised).
    #[serde(skip)]
    pub recording: Option<Box<RunRecording>>,
}

/// A run's recordings: what `bench --csv` writes.
#[derive(Debug, Clone)]
pub struct RunRecording {
    /// The trajectory, sampled at the run's rate.
    pub trajectory: Vec<crate::race::TrajectorySample>,
    /// The replay.
    pub replay: Option<Replay>,
}

/// A pilot the bench flies: a simulated or recorded one, or the closed-loop eye bot (which
/// the core cannot build: it needs the gaze pipeline and the virtual face).
#[derive(Debug, Clone)]
pub enum BenchPilot {
    /// A bot or a replay.
    Recipe(PilotRecipe),
    /// The eye bot.
    EyeBot(Box<EyeBotParams>),
}

impl BenchPilot {
    /// The name used in tables.
    pub fn name(&self) -> String {
        match self {
            BenchPilot::Recipe(r) => r.name(),
            BenchPilot::EyeBot(_) => "eye-bot".into(),
        }
    }

    /// The replay, for a recorded run.
    pub fn replay(&self) -> Option<&Replay> {
        match self {
            BenchPilot::Recipe(r) => r.replay(),
            BenchPilot::EyeBot(_) => None,
        }
    }

    /// This pilot for a drone whose answer the gaze bot has no copy of (an outside
    /// autopilot): it predicts from the drone's visible motion
    /// ([`crate::pilot::Feel::Sight`]).
    pub fn by_sight(&self) -> Self {
        match self {
            BenchPilot::Recipe(r) => BenchPilot::Recipe(r.by_sight()),
            BenchPilot::EyeBot(e) => {
                let mut e = e.clone();
                e.bot.feel = crate::pilot::Feel::Sight;
                BenchPilot::EyeBot(e)
            }
        }
    }

    /// A fresh pilot for one seed in `sim`'s flight mode (the eye bot calibrates its virtual
    /// person first).
    pub fn build(
        &self,
        track: &Track,
        airframe: &Airframe,
        seed: u64,
        sim: &SimConfig,
    ) -> Result<Box<dyn Pilot>, EvalError> {
        Ok(match self {
            BenchPilot::Recipe(r) => r.build(track, airframe, seed, sim),
            BenchPilot::EyeBot(p) => Box::new(InMode::new(
                EyeBot::new(track, airframe, &p.flown_in(airframe, sim), seed)?,
                airframe,
                sim,
            )),
        })
    }
}

/// How a batch runs.
#[derive(Debug, Clone, Default)]
pub struct Batch {
    /// Threads to fly on (runs are independent; results come back in seed order).
    pub threads: usize,
    /// Draw a progress bar on stderr when it is a terminal.
    pub progress: bool,
    /// Keep each run's sampled trajectory and replay (for `--csv`). Without it a run keeps only
    /// its summary, not the ~0.5 MB a 30 s trajectory and its command log take.
    pub keep_recordings: bool,
    /// Keep each run's race events (for `--json`); without them a run's summary is a few
    /// hundred bytes (laps, end, hash, times).
    pub keep_events: bool,
    /// Fly through ArduPilot SITL instead of the built-in controller: one process per run,
    /// each in its own folder under this one's `work_dir` (`PILOT-seedN`).
    pub ardupilot: Option<ArduPilotOptions>,
}

/// What can stop a batch.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A pilot could not be built (the eye bot's face or pipeline).
    #[error(transparent)]
    Pilot(#[from] EvalError),
    /// ArduPilot failed during a run.
    #[error("{pilot}, seed {seed}, through ArduPilot: {source}")]
    Autopilot {
        /// The pilot.
        pilot: String,
        /// The seed.
        seed: u64,
        /// What went wrong.
        source: AutopilotError,
    },
}

/// Flies one run of `pilot` with seed `seed`.
fn fly_one(
    track: &Track,
    airframe: &Airframe,
    pilot: &BenchPilot,
    mut cfg: RunConfig,
    seed: u64,
    batch: &Batch,
) -> Result<BenchRun, BenchError> {
    cfg.sim.seed = seed;
    // The gaze bot's feel is of the built-in controller: through ArduPilot it flies by sight.
    let by_sight;
    let pilot = if batch.ardupilot.is_some() {
        by_sight = pilot.by_sight();
        &by_sight
    } else {
        pilot
    };
    let t0 = Instant::now();
    let mut autopilot = None;
    let mut fly_with = |p: &mut dyn Pilot| -> Result<crate::run::RunOutcome, BenchError> {
        let Some(ap) = &batch.ardupilot else {
            return Ok(fly(track, airframe, p, cfg));
        };
        let mut opts = ap.clone();
        let folder = format!("{}-seed{seed}", pilot.name().replace([':', '/'], "_"));
        opts.work_dir = ap.work_dir.join(folder);
        let (outcome, report) =
            crate::autopilot::fly(track, airframe, p, cfg, &opts).map_err(|source| {
                BenchError::Autopilot {
                    pilot: pilot.name(),
                    seed,
                    source,
                }
            })?;
        autopilot = Some(Box::new(report));
        Ok(outcome)
    };
    let (outcome, eye) = match pilot {
        BenchPilot::Recipe(r) => (
            fly_with(r.build(track, airframe, seed, &cfg.sim).as_mut())?,
            None,
        ),
        BenchPilot::EyeBot(p) => {
            let p = &p.flown_in(airframe, &cfg.sim);
            let mut bot = InMode::new(EyeBot::new(track, airframe, p, seed)?, airframe, &cfg.sim);
            let outcome = fly_with(&mut bot)?;
            (
                outcome,
                Some(Box::new(EyeSummary::of(bot.inner().log(), p.latency_s))),
            )
        }
    };
    let wall = t0.elapsed().as_secs_f64();
    let recording = batch.keep_recordings.then(|| {
        Box::new(RunRecording {
            trajectory: outcome.trajectory,
            replay: outcome.replay,
        })
    });
    let mut events = if batch.keep_events {
        outcome.events
    } else {
        Vec::new()
    };
    events.shrink_to_fit();
    let mut laps = outcome.laps;
    laps.shrink_to_fit();
    Ok(BenchRun {
        seed,
        pilot: pilot.name(),
        laps,
        trajectory_hash: outcome.trajectory_hash,
        sim_seconds: outcome.sim_seconds,
        wall_seconds: wall,
        realtime_factor: outcome.sim_seconds / wall.max(1e-9),
        steps: outcome.steps,
        crash: outcome.crash,
        end: outcome.end,
        events,
        eye,
        autopilot,
        recording,
    })
}

/// Runs one run per seed of `seeds` as `batch` says, in seed order.
pub fn run_batch(
    track: &Track,
    airframe: &Airframe,
    pilot: &BenchPilot,
    cfg: RunConfig,
    seeds: &[u64],
    batch: Batch,
) -> Result<Vec<BenchRun>, BenchError> {
    let mut runs = Vec::with_capacity(seeds.len());
    run_batch_each(track, airframe, pilot, cfg, seeds, batch, |r| runs.push(r))?;
    Ok(runs)
}

/// As [`run_batch`], handing each run to `on_run` in seed order as soon as it is flown
/// instead of keeping them: a batch of any length then holds only the runs that finished
/// ahead of their turn. Returns the first error (the runs after it are still flown, and not
/// handed over).
pub fn run_batch_each(
    track: &Track,
    airframe: &Airframe,
    pilot: &BenchPilot,
    cfg: RunConfig,
    seeds: &[u64],
    batch: Batch,
    mut on_run: impl FnMut(BenchRun) + Send,
) -> Result<(), BenchError> {
    let show = batch.progress && std::io::stderr().is_terminal();
    let mut first_error = None;
    crate::parallel::for_each_in_order(
        seeds,
        batch.threads,
        |&seed| fly_one(track, airframe, pilot, cfg, seed, &batch),
        |i, r| {
            if show {
                draw_progress(i + 1, seeds.len());
            }
            match r {
                Ok(run) if first_error.is_none() => on_run(run),
                Ok(_) => {}
                Err(e) => {
                    first_error.get_or_insert(e);
                }
            }
        },
    );
    if show {
        eprintln!();
    }
    first_error.map_or(Ok(()), Err)
}

/// This process's peak resident memory so far, MB (`VmHWM` of /proc/self/status; `None`
/// where there is no such file).
pub fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn draw_progress(done: usize, total: usize) {
    let width = 30;
    let filled = done * width / total.max(1);
    eprint!(
        "\r[{}{}] {done}/{total} runs",
        "#".repeat(filled),
        "-".repeat(width - filled)
    );
    let _ = std::io::stderr().flush();
}

/// The Table I summary of a batch (mean ± sd over completed laps, the best lap, how runs
/// ended), gathered one run at a time so a batch need not be kept in memory: per
/// completed lap its seven metrics, per run its end and real-time factor.
#[derive(Debug, Clone, Default)]
pub struct Tally {
    runs: usize,
    all_laps: usize,
    /// Per completed, uncrashed lap: time, path, average and top speed, gates passed and
    /// missed, collisions.
    laps: Vec<[f64; 7]>,
    ends: Vec<(&'static str, usize)>,
    /// "seed N: why" for runs that ended stuck or refused to take off.
    notes: Vec<String>,
    crashes: usize,
    realtime_factors: Vec<f64>,
    sim_s: f64,
}

impl Tally {
    /// Counts one run.
    pub fn add(&mut self, r: &BenchRun) {
        self.runs += 1;
        self.all_laps += r.laps.len();
        for l in r.laps.iter().filter(|l| l.completed && !l.crashed) {
            self.laps.push([
                l.time_s,
                l.path_length_m,
                l.avg_speed_mps,
                l.max_speed_mps,
                l.gates_passed as f64,
                l.gates_missed as f64,
                l.collisions as f64,
            ]);
        }
        match self.ends.iter_mut().find(|(k, _)| *k == r.end.kind()) {
            Some((_, n)) => *n += 1,
            None => self.ends.push((r.end.kind(), 1)),
        }
        if matches!(r.end, RunEnd::Stuck { .. } | RunEnd::TakeoffRefused(_)) {
            self.notes
                .push(format!("  seed {}: {}\n", r.seed, r.end.describe()));
        }
        self.crashes += usize::from(r.crash.is_some());
        self.realtime_factors.push(r.realtime_factor);
        self.sim_s += r.sim_seconds;
    }

    /// Runs counted.
    pub fn runs(&self) -> usize {
        self.runs
    }

    /// Sim time of every run counted, s.
    pub fn sim_seconds(&self) -> f64 {
        self.sim_s
    }

    /// The table's text, headed by `pilot`.
    pub fn text(&self, pilot: &str) -> String {
        let col = |k: usize| mean_sd(&self.laps.iter().map(|l| l[k]).collect::<Vec<_>>());
        let pm = |v: Option<(f64, f64)>, digits: usize| match v {
            Some((m, sd)) => format!("{m:.digits$} ± {sd:.digits$}"),
            None => "no completed laps".into(),
        };
        let mut s = String::new();
        s += &format!(
            "pilot: {pilot}   runs: {}   laps completed: {}/{}\n",
            self.runs,
            self.laps.len(),
            self.all_laps
        );
        s += &format!("{:<24}{:>18}\n", "metric", "mean ± sd");
        let names = [
            "Time, s",
            "Path length, m",
            "Average velocity, m/s",
            "Maximal velocity, m/s",
            "Gates passed",
            "Gates missed",
            "Collisions",
        ];
        for (k, name) in names.iter().enumerate() {
            s += &format!("{name:<24}{:>18}\n", pm(col(k), 2));
        }
        if let Some(best) = self.laps.iter().min_by(|a, b| a[0].total_cmp(&b[0])) {
            s += &format!(
                "best lap: {:.2} s, {:.2} m, {:.2} m/s average\n",
                best[0], best[1], best[2]
            );
        }
        let ends = self
            .ends
            .iter()
            .map(|(k, n)| format!("{k} {n}"))
            .collect::<Vec<_>>()
            .join(", ");
        s += &format!("runs ended: {ends}\n");
        for n in &self.notes {
            s += n;
        }
        let rtf = mean_sd(&self.realtime_factors)
            .map(|(m, sd)| {
                let d = if m < 10.0 { 2 } else { 0 };
                format!("{m:.d$}× ± {sd:.d$}")
            })
            .unwrap_or_else(|| "—".into());
        s += &format!(
            "crashed runs: {}   sim time: {:.1} s   realtime factor per run: {rtf}\n",
            self.crashes, self.sim_s
        );
        s
    }
}

pub mod sweep;

mod render;
pub use render::{RenderBenchRow, render_table, render_throughput, write_frames};

mod gaze;
pub use gaze::{GazeBenchRow, MediaPipeTiming, Percentiles, gaze_bench, gaze_table};

mod eye;
pub use eye::{EyeSummary, eye_table, virtual_render_ms};
