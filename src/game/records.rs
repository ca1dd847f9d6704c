//! The record of every attempt, kept in the data folders ([`crate::files::DataDir`]): one
//! folder per attempt under `recordings/<track>/`, named `<date>_<time>_<pilot>_<input>`,
//! holding the trajectory (CSV), the replay and the metrics (JSON). Best laps are read back
//! from those folders.

use crate::files::{DataDir, slug, utc_stamp};
use crate::hash::TrajectoryHash;
use crate::race::{LapMetrics, RaceEvent, read_trajectory_positions};
use crate::run::RunOutcome;
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// How an attempt ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AttemptEnd {
    /// Every lap was flown.
    Finished,
    /// The drone crashed.
    Crashed,
    /// The pilot restarted, went back to the menu or closed the game.
    Abandoned,
    /// Cut short by a kill, a crash of the game or a power cut: recovered from its journal at
    /// the next start, with the laps flown up to the journal's last flush.
    Interrupted,
}

/// `metrics.json` of one attempt.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AttemptRecord {
    /// Pilot name.
    pub pilot: String,
    /// Input used (`keyboard`, `gamepad`, `eye`, `stick-bot`, ...).
    pub input: String,
    /// Track name.
    pub track: String,
    /// Track file, as given.
    pub track_file: PathBuf,
    /// Wall-clock start, UTC, `YYYY-MM-DD HH:MM:SS`.
    pub started_utc: String,
    /// How it ended.
    pub end: AttemptEnd,
    /// The run's seed.
    pub seed: u64,
    /// Per-lap metrics (Table I).
    pub laps: Vec<LapMetrics>,
    /// Sim time of each lap's start, s (same order as `laps`).
    pub lap_start_s: Vec<f64>,
    /// Everything that happened.
    pub events: Vec<RaceEvent>,
    /// The trajectory hash (equal for identical flights).
    pub trajectory_hash: TrajectoryHash,
    /// Input latency figures, when the input measures them (eye control), ms.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub latency_ms: Option<serde_json::Value>,
}

/// A lap from the recordings, for the best-laps list and the ghost.
#[derive(Debug, Clone, PartialEq)]
pub struct BestLap {
    /// Lap time, s.
    pub time_s: f64,
    /// Attempt date, UTC.
    pub when_utc: String,
    /// Input used.
    pub input: String,
    /// The attempt folder.
    pub dir: PathBuf,
    /// Sim time of the lap's start and end, s (to cut the ghost from the trajectory).
    pub span_s: (f64, f64),
}

/// Errors writing or reading recordings.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// A file or folder could not be written or read.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Writing the trajectory or replay failed.
    #[error(transparent)]
    Record(#[from] crate::race::RecordError),
}

/// Sim time at which each lap started: the take-off, then each previous lap's end.
pub fn lap_starts(outcome: &RunOutcome) -> Vec<f64> {
    let mut t = outcome
        .events
        .iter()
        .find_map(|e| match e {
            RaceEvent::Started { t_s } => Some(*t_s),
            _ => None,
        })
        .unwrap_or(0.0);
    outcome
        .laps
        .iter()
        .map(|l| {
            let start = t;
            t += l.time_s;
            start
        })
        .collect()
}

/// Who flew an attempt, how, when, and how it ended: what a recording says besides the run.
#[derive(Debug, Clone, PartialEq)]
pub struct AttemptInfo<'a> {
    /// The track file, as given.
    pub track_file: &'a Path,
    /// Pilot name.
    pub pilot: &'a str,
    /// Input used.
    pub input: &'a str,
    /// Wall-clock start.
    pub started: SystemTime,
    /// How it ended.
    pub end: AttemptEnd,
    /// Input latency figures (eye control), ms.
    pub latency_ms: Option<serde_json::Value>,
}

/// Creates the folder of a new attempt, `recordings/<track>/<date>_<time>_<pilot>_<input>`
/// (`_2`, `_3`… when taken), and writes `attempt.json` (who, what, when, the track file) so
/// that a flight cut short can be recovered from the journal written beside it.
pub fn create_attempt_dir(
    data: &DataDir,
    track_name: &str,
    info: &AttemptInfo,
    study: Option<&StudyFlightRef>,
) -> Result<PathBuf, RecordingError> {
    let stamp = utc_stamp(info.started);
    let base = format!(
        "{}_{}_{}",
        stamp.replace([' ', ':'], "-"),
        slug(info.pilot),
        slug(info.input)
    );
    let parent = data.recordings.join(slug(track_name));
    let mut dir = parent.join(&base);
    let mut k = 2;
    while dir.exists() {
        dir = parent.join(format!("{base}_{k}"));
        k += 1;
    }
    std::fs::create_dir_all(&dir).map_err(|source| RecordingError::Io {
        path: dir.clone(),
        source,
    })?;
    let start = AttemptStart {
        pilot: info.pilot.to_owned(),
        input: info.input.to_owned(),
        track_file: info.track_file.to_owned(),
        started_utc: stamp,
        study: study.cloned(),
    };
    write_atomically(
        &dir.join(ATTEMPT_FILE),
        &serde_json::to_string_pretty(&start).expect("always serialises"),
    )?;
    Ok(dir)
}

/// `attempt.json`: what an attempt folder holds before its metrics exist.
const ATTEMPT_FILE: &str = "attempt.json";

/// Who flew what, where and when: written when an attempt starts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct AttemptStart {
    pilot: String,
    input: String,
    track_file: PathBuf,
    started_utc: String,
    /// The study flight it is, if it is one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    study: Option<StudyFlightRef>,
}

/// Which study flight an attempt is: where a flight cut short is recorded as interrupted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyFlightRef {
    /// The study folder.
    pub study_dir: PathBuf,
    /// The participant's id.
    pub participant: String,
    /// The interface flown.
    pub interface: crate::study::Interface,
    /// The flight number (1-based).
    pub index: usize,
}

/// Writes `text` to `path` through a temporary file and a rename: a reader sees the old file
/// or the new one, never half of one.
fn write_atomically(path: &Path, text: &str) -> Result<(), RecordingError> {
    let tmp = path.with_extension("json.tmp");
    let io = |source| RecordingError::Io {
        path: path.to_owned(),
        source,
    };
    {
        use std::io::Write;
        let mut f = std::fs::File::create(&tmp).map_err(io)?;
        f.write_all(text.as_bytes()).map_err(io)?;
        f.sync_all().map_err(io)?;
    }
    std::fs::rename(&tmp, path).map_err(io)
}

/// Saves an attempt in a new folder (see [`create_attempt_dir`]); returns the folder.
pub fn save_attempt(
    data: &DataDir,
    outcome: &RunOutcome,
    info: AttemptInfo,
) -> Result<PathBuf, RecordingError> {
    let track = outcome
        .replay
        .as_ref()
        .map(|r| r.track_name.clone())
        .unwrap_or_default();
    let dir = create_attempt_dir(data, &track, &info, None)?;
    save_attempt_in(&dir, outcome, info)?;
    Ok(dir)
}

/// Saves an attempt into its folder: the trajectory, the replay and, last and atomically,
/// `metrics.json` (the file that makes the folder a finished recording).
pub fn save_attempt_in(
    dir: &Path,
    outcome: &RunOutcome,
    info: AttemptInfo,
) -> Result<(), RecordingError> {
    let AttemptInfo {
        track_file,
        pilot,
        input,
        started,
        end,
        latency_ms,
    } = info;
    let track = outcome
        .replay
        .as_ref()
        .map(|r| r.track_name.clone())
        .unwrap_or_default();
    outcome.save_files(dir)?;
    let record = AttemptRecord {
        pilot: pilot.to_owned(),
        input: input.to_owned(),
        track,
        track_file: track_file.to_owned(),
        started_utc: utc_stamp(started),
        end,
        seed: outcome.seed,
        laps: outcome.laps.clone(),
        lap_start_s: lap_starts(outcome),
        events: outcome.events.clone(),
        trajectory_hash: outcome.trajectory_hash,
        latency_ms,
    };
    let text = serde_json::to_string_pretty(&record).expect("records always serialise");
    write_atomically(&dir.join("metrics.json"), &text)?;
    std::fs::remove_file(dir.join(ATTEMPT_FILE)).ok();
    Ok(())
}

/// Finds the attempts a kill or a crash cut short (a folder with a journal and no
/// `metrics.json`) and recovers each: its journal's commands are flown again on its track
/// (the sim is deterministic: the same trajectory, gates and laps, up to the last flush) and
/// saved as an `Interrupted` attempt, listed and watchable like any other. An attempt that
/// never flew is removed. Returns one line per attempt for the pilot.
pub fn recover_interrupted(data: &DataDir, airframe: &crate::airframe::Airframe) -> Vec<String> {
    let mut said = Vec::new();
    let Ok(tracks) = std::fs::read_dir(&data.recordings) else {
        return said;
    };
    for dir in tracks
        .filter_map(|e| e.ok())
        .filter_map(|t| std::fs::read_dir(t.path()).ok())
        .flat_map(|d| d.filter_map(|e| e.ok()).map(|e| e.path()))
    {
        let journal = dir.join(crate::race::JOURNAL_FILE);
        if !journal.exists() || dir.join("metrics.json").exists() {
            continue;
        }
        if crate::race::journal::is_in_use(&journal) {
            continue; // a game flying right now (another instance) writes it
        }
        match recover_one(&dir, &journal, airframe) {
            Ok(Some(msg)) => said.push(msg),
            Ok(None) => {}
            Err(e) => said.push(format!(
                "{}: an interrupted attempt could not be recovered: {e} (its journal is kept)",
                dir.display()
            )),
        }
    }
    said
}

fn recover_one(
    dir: &Path,
    journal: &Path,
    airframe: &crate::airframe::Airframe,
) -> Result<Option<String>, String> {
    let replay = crate::race::read_journal(journal).map_err(|e| e.to_string())?;
    if replay.steps == 0 {
        std::fs::remove_dir_all(dir).map_err(|e| e.to_string())?;
        return Ok(None);
    }
    let start_path = dir.join(ATTEMPT_FILE);
    let start: AttemptStart = std::fs::read_to_string(&start_path)
        .map_err(|e| format!("{}: {e}", start_path.display()))
        .and_then(|t| {
            serde_json::from_str(&t).map_err(|e| format!("{}: {e}", start_path.display()))
        })?;
    let track = crate::track::Track::load(&start.track_file, airframe.span_m())
        .map_err(|e| e.to_string())?;
    replay
        .check_flyable_on(&track, airframe)
        .map_err(|e| format!("{}: {e}", start.track_file.display()))?;
    let outcome = crate::run::refly(&track, airframe, &replay);
    let started = crate::files::parse_utc_stamp(&start.started_utc).unwrap_or(SystemTime::now());
    save_attempt_in(
        dir,
        &outcome,
        AttemptInfo {
            track_file: &start.track_file,
            pilot: &start.pilot,
            input: &start.input,
            started,
            end: AttemptEnd::Interrupted,
            latency_ms: None,
        },
    )
    .map_err(|e| e.to_string())?;
    std::fs::remove_file(journal).map_err(|e| e.to_string())?;
    // A study flight: the study records it as interrupted, and the flight is flown again.
    let study_note = match &start.study {
        None => String::new(),
        Some(f) => {
            let recorded = crate::study::Study::open(&f.study_dir).and_then(|mut st| {
                st.add_interrupted(
                    &f.participant,
                    crate::study::data::InterruptedFlight {
                        interface: f.interface,
                        index: f.index,
                        recording: dir.to_owned(),
                        flown_s: outcome.sim_seconds,
                    },
                )
            });
            match recorded {
                Ok(()) => format!(
                    "; study flight {}-{} of {} is recorded as interrupted: fly it again",
                    f.interface.slug(),
                    f.index,
                    f.participant
                ),
                Err(e) => format!("; the study could not record it as interrupted: {e}"),
            }
        }
    };
    Ok(Some(format!(
        "recovered an interrupted attempt ({} by {}, {:.1} s flown, {} laps): {}{study_note}",
        start.input,
        start.pilot,
        outcome.sim_seconds,
        outcome.laps.iter().filter(|l| l.completed).count(),
        dir.display()
    )))
}

/// Every attempt recorded on `track_name`, newest first. Unreadable folders are skipped.
pub fn attempts(data: &DataDir, track_name: &str) -> Vec<(PathBuf, AttemptRecord)> {
    let Ok(entries) = std::fs::read_dir(data.recordings.join(slug(track_name))) else {
        return Vec::new();
    };
    let mut out: Vec<(PathBuf, AttemptRecord)> = entries
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let text = std::fs::read_to_string(e.path().join("metrics.json")).ok()?;
            Some((e.path(), serde_json::from_str(&text).ok()?))
        })
        .collect();
    out.sort_by(|a, b| b.1.started_utc.cmp(&a.1.started_utc).then(b.0.cmp(&a.0)));
    out
}

/// What the menu lists for a track: every attempt (newest first) with why it cannot be
/// watched, if it cannot, and the folders that could not be read at all.
#[derive(Debug, Default)]
pub struct Listing {
    /// (folder, record, `None` when its replay loads, else why not).
    pub attempts: Vec<(PathBuf, AttemptRecord, Option<String>)>,
    /// (folder, why it could not be read).
    pub broken: Vec<(PathBuf, String)>,
}

/// Every attempt recorded on `track_name`, as [`attempts`] gives them, each with whether its
/// replay loads (checked once per replay file and modification time, so a menu may call this
/// every frame), and the folders that hold no readable `metrics.json` — a folder with a
/// journal and no metrics is an attempt in flight (or one the next start recovers), not
/// broken.
pub fn listing(data: &DataDir, track_name: &str) -> Listing {
    let mut out = Listing::default();
    let Ok(entries) = std::fs::read_dir(data.recordings.join(slug(track_name))) else {
        return out;
    };
    for e in entries.filter_map(|e| e.ok()) {
        let dir = e.path();
        if !dir.is_dir() {
            continue;
        }
        let metrics = dir.join("metrics.json");
        let record = match std::fs::read_to_string(&metrics) {
            Err(_) if dir.join(crate::race::JOURNAL_FILE).is_file() => continue,
            Err(e) => Err(format!("no metrics.json ({e})")),
            Ok(text) => serde_json::from_str::<AttemptRecord>(&text)
                .map_err(|e| format!("metrics.json line {}: {e}", e.line())),
        };
        match record {
            Ok(r) => {
                let problem = replay_problem(&dir.join("replay.json"));
                out.attempts.push((dir, r, problem));
            }
            Err(why) => out.broken.push((dir, why)),
        }
    }
    out.attempts
        .sort_by(|a, b| b.1.started_utc.cmp(&a.1.started_utc).then(b.0.cmp(&a.0)));
    out.broken.sort();
    out
}

/// Why the replay at `path` cannot be watched (`None`: it loads), remembered per path and
/// modification time.
pub fn replay_problem(path: &Path) -> Option<String> {
    use std::collections::HashMap;
    use std::sync::Mutex;
    /// A replay file's modification time and what was wrong with it then.
    type Checked = (Option<SystemTime>, Option<String>);
    static SEEN: Mutex<Option<HashMap<PathBuf, Checked>>> = Mutex::new(None);
    let modified = std::fs::metadata(path).and_then(|m| m.modified()).ok();
    let mut seen = SEEN.lock().unwrap_or_else(|e| e.into_inner());
    let seen = seen.get_or_insert_with(HashMap::new);
    if let Some((m, problem)) = seen.get(path)
        && *m == modified
    {
        return problem.clone();
    }
    let problem = crate::race::Replay::load(path).err().map(|e| e.to_string());
    seen.insert(path.to_owned(), (modified, problem.clone()));
    problem
}

/// The `n` fastest completed, crash-free laps of `pilot` on `track_name`.
pub fn best_laps(data: &DataDir, track_name: &str, pilot: &str, n: usize) -> Vec<BestLap> {
    let mut laps: Vec<BestLap> = attempts(data, track_name)
        .into_iter()
        .filter(|(_, r)| r.pilot == pilot)
        .flat_map(|(dir, r)| {
            r.laps
                .iter()
                .zip(r.lap_start_s.iter())
                .filter(|(l, _)| l.completed && !l.crashed && l.gates_missed == 0)
                .map(|(l, &start)| BestLap {
                    time_s: l.time_s,
                    when_utc: r.started_utc.clone(),
                    input: r.input.clone(),
                    dir: dir.clone(),
                    span_s: (start, start + l.time_s),
                })
                .collect::<Vec<_>>()
        })
        .collect();
    laps.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    laps.truncate(n);
    laps
}

/// The positions of a lap, read from its attempt's `trajectory.csv` (for the ghost); none when
/// the file is missing or broken.
pub fn lap_positions(lap: &BestLap) -> Vec<Vec3> {
    let Ok(rows) = read_trajectory_positions(&lap.dir.join("trajectory.csv")) else {
        return Vec::new();
    };
    rows.into_iter()
        .filter(|(t, _)| *t >= lap.span_s.0 && *t <= lap.span_s.1)
        .map(|(_, p)| p)
        .collect()
}
