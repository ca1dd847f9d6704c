//! `gazerace bench`: runs laps headless, seeds in parallel, and reports the Table I metrics,
//! trajectory hashes and real-time factors. Outside the core: it reads the wall clock.

use crate::airframe::Airframe;
use crate::hash::TrajectoryHash;
use crate::pilot::{Pilot, PilotRecipe};
use crate::race::{LapMetrics, Replay};
use crate::run::{RunConfig, RunEnd, fly};
use crate::sim::CrashReason;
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

    /// A fresh pilot for one seed (the eye bot calibrates its virtual person first).
    pub fn build(
        &self,
        track: &Track,
        airframe: &Airframe,
        seed: u64,
    ) -> Result<Box<dyn Pilot>, EvalError> {
        Ok(match self {
            BenchPilot::Recipe(r) => r.build(track, airframe, seed),
            BenchPilot::EyeBot(p) => Box::new(EyeBot::new(track, airframe, p, seed)?),
        })
    }
}

/// How a batch runs.
#[derive(Debug, Clone, Copy)]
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
}

/// Flies one run of `pilot` with seed `seed`.
fn fly_one(
    track: &Track,
    airframe: &Airframe,
    pilot: &BenchPilot,
    mut cfg: RunConfig,
    seed: u64,
    batch: Batch,
) -> Result<BenchRun, EvalError> {
    cfg.sim.seed = seed;
    let t0 = Instant::now();
    let (outcome, eye) = match pilot {
        BenchPilot::Recipe(r) => (
            fly(
                track,
                airframe,
                r.build(track, airframe, seed).as_mut(),
                cfg,
            ),
            None,
        ),
        BenchPilot::EyeBot(p) => {
            let mut bot = EyeBot::new(track, airframe, p, seed)?;
            let outcome = fly(track, airframe, &mut bot, cfg);
            (
                outcome,
                Some(Box::new(EyeSummary::of(bot.log(), p.latency_s))),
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
) -> Result<Vec<BenchRun>, EvalError> {
    let show = batch.progress && std::io::stderr().is_terminal();
    let runs = crate::parallel::map_in_order(
        seeds,
        batch.threads,
        |&seed| fly_one(track, airframe, pilot, cfg, seed, batch),
        |n| {
            if show {
                draw_progress(n, seeds.len());
            }
        },
    );
    if show {
        eprintln!();
    }
    runs.into_iter().collect()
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

/// The Table I summary of a batch as text: mean ± sd over completed laps, and the best lap.
pub fn table(pilot: &str, runs: &[BenchRun]) -> String {
    let laps: Vec<&LapMetrics> = runs
        .iter()
        .flat_map(|r| &r.laps)
        .filter(|l| l.completed && !l.crashed)
        .collect();
    let all_laps: usize = runs.iter().map(|r| r.laps.len()).sum();
    let col =
        |f: &dyn Fn(&LapMetrics) -> f64| mean_sd(&laps.iter().map(|l| f(l)).collect::<Vec<_>>());
    let pm = |v: Option<(f64, f64)>, digits: usize| match v {
        Some((m, sd)) => format!("{m:.digits$} ± {sd:.digits$}"),
        None => "no completed laps".into(),
    };
    let mut s = String::new();
    s += &format!(
        "pilot: {pilot}   runs: {}   laps completed: {}/{}\n",
        runs.len(),
        laps.len(),
        all_laps
    );
    s += &format!("{:<24}{:>18}\n", "metric", "mean ± sd");
    let rows: [(&str, &dyn Fn(&LapMetrics) -> f64); 7] = [
        ("Time, s", &|l| l.time_s),
        ("Path length, m", &|l| l.path_length_m),
        ("Average velocity, m/s", &|l| l.avg_speed_mps),
        ("Maximal velocity, m/s", &|l| l.max_speed_mps),
        ("Gates passed", &|l| l.gates_passed as f64),
        ("Gates missed", &|l| l.gates_missed as f64),
        ("Collisions", &|l| l.collisions as f64),
    ];
    for (name, f) in rows {
        s += &format!("{name:<24}{:>18}\n", pm(col(f), 2));
    }
    if let Some(best) = laps.iter().min_by(|a, b| a.time_s.total_cmp(&b.time_s)) {
        s += &format!(
            "best lap: {:.2} s, {:.2} m, {:.2} m/s average\n",
            best.time_s, best.path_length_m, best.avg_speed_mps
        );
    }
    let mut ends: Vec<(&str, usize)> = Vec::new();
    for r in runs {
        match ends.iter_mut().find(|(k, _)| *k == r.end.kind()) {
            Some((_, n)) => *n += 1,
            None => ends.push((r.end.kind(), 1)),
        }
    }
    let ends = ends
        .iter()
        .map(|(k, n)| format!("{k} {n}"))
        .collect::<Vec<_>>()
        .join(", ");
    s += &format!("runs ended: {ends}\n");
    for r in runs
        .iter()
        .filter(|r| matches!(r.end, RunEnd::Stuck { .. } | RunEnd::TakeoffRefused(_)))
    {
        s += &format!("  seed {}: {}\n", r.seed, r.end.describe());
    }
    let crashes = runs.iter().filter(|r| r.crash.is_some()).count();
    let rtf = mean_sd(&runs.iter().map(|r| r.realtime_factor).collect::<Vec<_>>())
        .map(|(m, sd)| {
            let d = if m < 10.0 { 2 } else { 0 };
            format!("{m:.d$}× ± {sd:.d$}")
        })
        .unwrap_or_else(|| "—".into());
    let sim: f64 = runs.iter().map(|r| r.sim_seconds).sum();
    s += &format!(
        "crashed runs: {crashes}   sim time: {sim:.1} s   realtime factor per run: {rtf}\n"
    );
    s
}

pub mod sweep;

mod render;
pub use render::{RenderBenchRow, render_table, render_throughput, write_frames};

mod gaze;
pub use gaze::{GazeBenchRow, MediaPipeTiming, Percentiles, gaze_bench, gaze_table};

mod eye;
pub use eye::{EyeSummary, eye_table, virtual_render_ms};
