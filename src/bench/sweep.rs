//! Sweeps: a grid of bench runs (tracks × pilots × parameters × seeds) described in one RON
//! file, cut into deterministic shards that a scheduler (Slurm job arrays, Kubernetes Indexed
//! Jobs) runs anywhere, and merged back into exactly what one unsharded run writes.
//!
//! ```ron
//! Sweep(
//!     tracks: ["../tracks/gazerace.ron"],          // relative to this file
//!     generated: Some((first_seed: 1, count: 50)), // plus `track generate` layouts
//!     pilots: ["stick-bot", "gaze-bot"],
//!     seeds: 10,
//!     misclassification: [0.05, 0.1],              // gaze bot only; empty = its default
//! )
//! ```
//!
//! Every run of the grid has an index, in the order tracks, pilots, parameters, seeds. Shard
//! `K/N` runs the indices `i` with `i % N == K - 1`. Runs are deterministic, and the sweep's
//! JSON leaves out wall-clock figures, so a merge of all shards is byte-identical to the
//! unsharded document.

use super::{BenchPilot, BenchRun, run_batch};
use crate::airframe::Airframe;
use crate::files::SyntaxError;
use crate::hash::TrajectoryHash;
use crate::pilot::{BotParams, GazeBotParams, PilotKind, PilotRecipe};
use crate::plan::{GenerateOptions, generate};
use crate::race::{LapMetrics, RaceEvent};
use crate::run::{RunConfig, RunEnd};
use crate::sim::CrashReason;
use crate::track::Track;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A sweep file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// Track files, relative to the sweep file.
    #[serde(default)]
    pub tracks: Vec<PathBuf>,
    /// Generated tracks added after the files.
    #[serde(default)]
    pub generated: Option<GeneratedTracks>,
    /// Pilots: "stick-bot", "gaze-bot".
    pub pilots: Vec<String>,
    /// Seeds per cell: 1..=seeds.
    pub seeds: u64,
    /// Laps per run.
    #[serde(default = "one_lap")]
    pub laps: u32,
    /// Gaze-bot misrecognition rates to sweep (empty: its default).
    #[serde(default)]
    pub misclassification: Vec<f32>,
    /// A run ends as stuck after this long without coming closer to the next gate, s.
    #[serde(default = "twenty_s")]
    pub stuck_after_s: f64,
}

fn one_lap() -> u32 {
    1
}

fn twenty_s() -> f64 {
    20.0
}

/// Generated tracks of a sweep: `count` layouts from `first_seed` on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeneratedTracks {
    /// The first layout seed.
    pub first_seed: u64,
    /// How many layouts.
    pub count: u64,
    /// Gates per layout.
    #[serde(default = "seven")]
    pub gates: usize,
    /// Obstacles per layout.
    #[serde(default = "two")]
    pub obstacles: usize,
}

fn seven() -> usize {
    7
}

fn two() -> usize {
    2
}

/// Shard `index` (1-based) of `count`: which runs of the grid one job flies. Always
/// `1 ≤ index ≤ count` (checked when parsed or read back).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "ShardFields")]
pub struct Shard {
    /// 1..=count.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

/// A shard as stored, before its check.
#[derive(Deserialize)]
struct ShardFields {
    index: usize,
    count: usize,
}

impl TryFrom<ShardFields> for Shard {
    type Error = String;
    fn try_from(f: ShardFields) -> Result<Self, String> {
        if f.index == 0 || f.index > f.count {
            return Err(format!("shard {}/{} is not 1 ≤ K ≤ N", f.index, f.count));
        }
        Ok(Shard {
            index: f.index,
            count: f.count,
        })
    }
}

impl Shard {
    /// The whole grid.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// True when run `i` of the grid belongs to this shard.
    pub fn owns(&self, i: usize) -> bool {
        i % self.count == self.index - 1
    }
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("`{s}`: a shard is K/N with 1 ≤ K ≤ N, e.g. 3/8");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let fields = ShardFields {
            index: k.trim().parse().map_err(|_| bad())?,
            count: n.trim().parse().map_err(|_| bad())?,
        };
        Shard::try_from(fields).map_err(|_| bad())
    }
}

/// Everything that can go wrong with a sweep.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The sweep file does not parse.
    #[error(transparent)]
    Syntax(#[from] SyntaxError),
    /// A track of the sweep does not load.
    #[error(transparent)]
    Track(#[from] crate::track::TrackError),
    /// A generated track could not be made.
    #[error(transparent)]
    Generate(#[from] crate::plan::GenerateError),
    /// A pilot the sweep cannot fly.
    #[error("{path}: pilot \"{pilot}\": a sweep flies stick-bot and gaze-bot")]
    Pilot {
        /// The sweep file.
        path: PathBuf,
        /// The name given.
        pilot: String,
    },
    /// A run failed.
    #[error(transparent)]
    Run(#[from] super::BenchError),
    /// A part is not JSON of a sweep.
    #[error("{path}: not a sweep part: {source}")]
    Json {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        source: serde_json::Error,
    },
    /// The parts do not make one whole sweep.
    #[error("cannot merge: {0}")]
    Merge(String),
    /// The sweep file describes no runs, or impossible ones.
    #[error("{path}: {message}")]
    Invalid {
        /// The sweep file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// One run of a sweep as written (no wall-clock figures, so documents compare exactly).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRun {
    /// Index in the grid.
    pub index: usize,
    /// Track name.
    pub track: String,
    /// Pilot name.
    pub pilot: String,
    /// The gaze bot's misrecognition rate, where swept.
    pub misclassification: Option<f32>,
    /// Seed.
    pub seed: u64,
    /// How the run ended.
    pub end: RunEnd,
    /// Crash reason, if any.
    pub crash: Option<CrashReason>,
    /// Per-lap metrics.
    pub laps: Vec<LapMetrics>,
    /// Trajectory hash.
    pub trajectory_hash: TrajectoryHash,
    /// Simulated time, s.
    pub sim_seconds: f64,
    /// Physics steps.
    pub steps: u64,
    /// Race events, in order.
    pub events: Vec<RaceEvent>,
}

/// A sweep's JSON: the whole grid, or one shard of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepDoc {
    /// The sweep as read (so parts of different sweeps are not merged).
    pub sweep: Sweep,
    /// Number of runs in the whole grid.
    pub grid_runs: usize,
    /// Which shard this is (`1/1` for the whole grid).
    pub shard: Shard,
    /// The runs, by index.
    pub runs: Vec<SweepRun>,
}

/// One cell of the grid before seeds: a track, a pilot and its parameters.
struct Cell {
    track: usize,
    pilot: PilotKind,
    misclassification: Option<f32>,
}

impl Sweep {
    /// Reads and checks a sweep file: at least one track, one pilot and one seed; rates
    /// within 0–1; generated seeds that do not overflow.
    pub fn load(path: &Path) -> Result<Self, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|source| SweepError::Io {
            path: path.to_owned(),
            source,
        })?;
        let sweep: Sweep = crate::files::parse_ron(&text, path)?;
        let invalid = |message: &str| SweepError::Invalid {
            path: path.to_owned(),
            message: message.into(),
        };
        let generated = sweep.generated.map_or(0, |g| g.count);
        if sweep.tracks.is_empty() && generated == 0 {
            return Err(invalid("no tracks: give `tracks` or `generated`"));
        }
        if sweep.pilots.is_empty() || sweep.seeds == 0 {
            return Err(invalid(
                "no runs: `pilots` and `seeds` must not be empty or 0",
            ));
        }
        if sweep
            .generated
            .is_some_and(|g| g.first_seed.checked_add(g.count).is_none())
        {
            return Err(invalid("`generated`: first_seed + count overflows"));
        }
        if !sweep
            .misclassification
            .iter()
            .all(|m| (0.0..=1.0).contains(m))
        {
            return Err(invalid("`misclassification`: rates are within 0–1"));
        }
        Ok(sweep)
    }

    fn cells(&self, path: &Path, tracks: usize) -> Result<Vec<Cell>, SweepError> {
        let mut pilots = Vec::new();
        for p in &self.pilots {
            match p.parse::<PilotKind>() {
                Ok(k @ (PilotKind::StickBot | PilotKind::GazeBot)) => pilots.push(k),
                _ => {
                    return Err(SweepError::Pilot {
                        path: path.to_owned(),
                        pilot: p.clone(),
                    });
                }
            }
        }
        let mut cells = Vec::new();
        for track in 0..tracks {
            for pilot in &pilots {
                let rates: Vec<Option<f32>> =
                    if *pilot == PilotKind::GazeBot && !self.misclassification.is_empty() {
                        self.misclassification.iter().map(|&m| Some(m)).collect()
                    } else {
                        vec![None]
                    };
                for misclassification in rates {
                    cells.push(Cell {
                        track,
                        pilot: pilot.clone(),
                        misclassification,
                    });
                }
            }
        }
        Ok(cells)
    }

    /// The sweep's tracks: the files (relative to `path`'s folder), then the generated ones.
    pub fn tracks(&self, path: &Path, airframe: &Airframe) -> Result<Vec<Track>, SweepError> {
        let dir = path.parent().unwrap_or(Path::new("."));
        let mut out = Vec::new();
        for t in &self.tracks {
            out.push(Track::load(&dir.join(t), airframe.span_m())?);
        }
        if let Some(g) = self.generated {
            for seed in g.first_seed..g.first_seed + g.count {
                let opts = GenerateOptions {
                    gates: g.gates,
                    obstacles: g.obstacles,
                };
                out.push(generate(seed, opts, airframe)?.track);
            }
        }
        Ok(out)
    }
}

/// Flies the runs of `shard` of the sweep read from `path` on `threads` threads.
pub fn run_sweep(
    sweep: &Sweep,
    path: &Path,
    airframe: &Airframe,
    shard: Shard,
    threads: usize,
) -> Result<SweepDoc, SweepError> {
    let tracks = sweep.tracks(path, airframe)?;
    let cells = sweep.cells(path, tracks.len())?;
    let per_cell = sweep.seeds as usize;
    let mut runs = Vec::new();
    for (ci, cell) in cells.iter().enumerate() {
        let seeds: Vec<u64> = (1..=sweep.seeds)
            .filter(|s| shard.owns(ci * per_cell + (*s as usize - 1)))
            .collect();
        if seeds.is_empty() {
            continue;
        }
        let mut bots = BotParams::default();
        if let Some(m) = cell.misclassification {
            bots.gaze = GazeBotParams {
                misclassification_rate: m,
                ..GazeBotParams::default()
            };
        }
        let recipe = PilotRecipe::new(&cell.pilot, &bots).map_err(|_| SweepError::Pilot {
            path: path.to_owned(),
            pilot: cell.pilot.name().into(),
        })?;
        let cfg = RunConfig {
            laps: sweep.laps,
            stuck_after_s: (sweep.stuck_after_s > 0.0).then_some(sweep.stuck_after_s),
            ..RunConfig::default()
        };
        let track = &tracks[cell.track];
        let batch = run_batch(
            track,
            airframe,
            &BenchPilot::Recipe(recipe),
            cfg,
            &seeds,
            super::Batch {
                threads,
                progress: false,
                keep_recordings: false,
                keep_events: true,
                ..Default::default()
            },
        )?;
        for r in batch {
            runs.push(sweep_run(
                ci * per_cell + r.seed as usize - 1,
                track,
                cell,
                r,
            ));
        }
    }
    Ok(SweepDoc {
        sweep: sweep.clone(),
        grid_runs: cells.len() * per_cell,
        shard,
        runs,
    })
}

fn sweep_run(index: usize, track: &Track, cell: &Cell, r: BenchRun) -> SweepRun {
    SweepRun {
        index,
        track: track.name.clone(),
        pilot: r.pilot,
        misclassification: cell.misclassification,
        seed: r.seed,
        end: r.end,
        crash: r.crash,
        laps: r.laps,
        trajectory_hash: r.trajectory_hash,
        sim_seconds: r.sim_seconds,
        steps: r.steps,
        events: r.events,
    }
}

/// Reads a sweep document (a shard or a whole sweep).
pub fn load_doc(path: &Path) -> Result<SweepDoc, SweepError> {
    let text = std::fs::read_to_string(path).map_err(|source| SweepError::Io {
        path: path.to_owned(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|source| SweepError::Json {
        path: path.to_owned(),
        source,
    })
}

/// Merges the shards of one sweep into the document an unsharded run writes. Fails unless
/// the parts are of the same sweep and together hold every shard exactly once.
pub fn merge(parts: Vec<SweepDoc>) -> Result<SweepDoc, SweepError> {
    let first = parts
        .first()
        .ok_or_else(|| SweepError::Merge("no parts given".into()))?;
    let (sweep, grid_runs, count) = (first.sweep.clone(), first.grid_runs, first.shard.count);
    let mut seen = vec![false; count];
    let mut runs = Vec::with_capacity(grid_runs);
    for p in parts {
        if p.sweep != sweep || p.grid_runs != grid_runs || p.shard.count != count {
            return Err(SweepError::Merge(format!(
                "shard {}/{} is of another sweep or another split",
                p.shard.index, p.shard.count
            )));
        }
        let k = p.shard.index - 1;
        if std::mem::replace(&mut seen[k], true) {
            return Err(SweepError::Merge(format!(
                "shard {}/{count} given twice",
                p.shard.index
            )));
        }
        runs.extend(p.runs);
    }
    if let Some(k) = seen.iter().position(|s| !s) {
        return Err(SweepError::Merge(format!(
            "shard {}/{count} missing",
            k + 1
        )));
    }
    runs.sort_by_key(|r| r.index);
    if runs.len() != grid_runs || runs.iter().enumerate().any(|(i, r)| r.index != i) {
        return Err(SweepError::Merge(format!(
            "the parts hold {} runs; the grid has {grid_runs}",
            runs.len()
        )));
    }
    Ok(SweepDoc {
        sweep,
        grid_runs,
        shard: Shard::ALL,
        runs,
    })
}

/// The summary table of a sweep: per pilot (and rate), laps through every gate in order,
/// collisions per lap and how runs ended.
pub fn sweep_table(doc: &SweepDoc) -> String {
    use std::collections::BTreeMap;
    let mut groups: BTreeMap<String, Vec<&SweepRun>> = BTreeMap::new();
    for r in &doc.runs {
        let key = match r.misclassification {
            Some(m) => format!("{} (misrecognition {m})", r.pilot),
            None => r.pilot.clone(),
        };
        groups.entry(key).or_default().push(r);
    }
    let mut out = format!(
        "sweep: {} runs (shard {}/{} of {})\n",
        doc.runs.len(),
        doc.shard.index,
        doc.shard.count,
        doc.grid_runs
    );
    for (name, runs) in groups {
        let laps: Vec<&LapMetrics> = runs.iter().flat_map(|r| &r.laps).collect();
        let clean = runs
            .iter()
            .filter(|r| {
                r.end == RunEnd::Completed
                    && r.laps.iter().all(|l| l.completed && l.gates_missed == 0)
            })
            .count();
        let collisions: u32 = laps.iter().map(|l| l.collisions).sum();
        let mut ends: BTreeMap<&str, usize> = BTreeMap::new();
        for r in &runs {
            *ends.entry(r.end.kind()).or_default() += 1;
        }
        let ends: Vec<String> = ends.iter().map(|(k, v)| format!("{k} {v}")).collect();
        out += &format!(
            "{name}: {clean}/{} runs through every gate in order ({:.1} %), {:.2} collisions per lap; ended: {}\n",
            runs.len(),
            100.0 * clean as f64 / runs.len().max(1) as f64,
            collisions as f64 / laps.len().max(1) as f64,
            ends.join(", ")
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_own_their_slice_and_refuse_nonsense() {
        let s: Shard = "2/3".parse().unwrap();
        assert_eq!(s, Shard { index: 2, count: 3 });
        assert_eq!(
            (0..9).filter(|&i| s.owns(i)).collect::<Vec<_>>(),
            vec![1, 4, 7]
        );
        for bad in ["0/3", "4/3", "1/0", "3", "a/b"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        // A part whose stored shard is impossible does not load.
        assert!(serde_json::from_str::<Shard>(r#"{"index": 0, "count": 2}"#).is_err());
        assert!(serde_json::from_str::<Shard>(r#"{"index": 1, "count": 2}"#).is_ok());
    }

    #[test]
    fn an_empty_sweep_is_refused_with_its_path() {
        let dir = std::env::temp_dir().join(format!("gazerace-sweep-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("empty.ron");
        std::fs::write(
            &f,
            r#"Sweep(tracks: ["t.ron"], pilots: ["stick-bot"], seeds: 0)"#,
        )
        .unwrap();
        let e = Sweep::load(&f).unwrap_err().to_string();
        assert!(
            e.starts_with(&f.display().to_string()) && e.contains("no runs"),
            "{e}"
        );
    }
}
