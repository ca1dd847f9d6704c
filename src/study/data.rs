//! A study on disk: `study.json` (the design) and one folder per participant holding
//! `participant.json` (order, familiarisation, questionnaires) and one folder per flight
//! (`eye-1/`, `remote-controller-3/`, ...: trajectory, replay, metrics). Every step is written as
//! it happens, so a study can be resumed after a crash or a break.

use super::questionnaire::{TlxAnswers, UeqAnswers};
use crate::race::LapMetrics;
use crate::run::RunOutcome;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The two interfaces the paper compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Interface {
    /// The eye-tracking interface.
    Eye,
    /// The remote controller (gamepad) baseline.
    RemoteController,
}

impl Interface {
    /// Both, eye first.
    pub const BOTH: [Interface; 2] = [Interface::Eye, Interface::RemoteController];

    /// File-name and CSV form.
    pub fn slug(self) -> &'static str {
        match self {
            Interface::Eye => "eye",
            Interface::RemoteController => "remote-controller",
        }
    }

    /// For tables and figures.
    pub fn label(self) -> &'static str {
        match self {
            Interface::Eye => "Eye-tracking interface",
            Interface::RemoteController => "Remote controller",
        }
    }
}

/// Most flights per interface a study may ask for.
pub const MAX_FLIGHTS: usize = 100;
/// Longest lap a study accepts, s (an hour).
pub const MAX_LAP_S: f64 = 3600.0;

/// The study's design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct StudyConfig {
    /// Name for reports.
    pub name: String,
    /// The track file flown.
    pub track: PathBuf,
    /// Flights per interface and participant (the paper: 5).
    pub flights_per_interface: usize,
    /// Best flights kept for the analysis (the paper: 3).
    pub keep_best: usize,
    /// Familiarisation time per interface before the flights, s (the paper: 30 min for both).
    pub familiarisation_s: f64,
}

impl Default for StudyConfig {
    fn default() -> Self {
        Self {
            name: "GazeRace study".into(),
            track: PathBuf::from("tracks/gazerace.ron"),
            flights_per_interface: 5,
            keep_best: 3,
            familiarisation_s: 900.0,
        }
    }
}

/// One recorded flight of a participant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Flight {
    /// The interface.
    pub interface: Interface,
    /// 1-based flight number with this interface.
    pub index: usize,
    /// The lap flown (Table I's metrics).
    pub lap: LapMetrics,
    /// The run's seed.
    pub seed: u64,
    /// Its folder, relative to the participant's.
    pub dir: PathBuf,
}

impl Flight {
    /// True when the lap counts: completed, no crash.
    pub fn valid(&self) -> bool {
        self.lap.completed && !self.lap.crashed
    }
}

/// The questionnaires answered after one interface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Answers {
    /// The interface rated.
    pub interface: Interface,
    /// NASA-TLX.
    pub tlx: TlxAnswers,
    /// UEQ.
    pub ueq: UeqAnswers,
}

/// A participant's record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Participant {
    /// Id, e.g. `P01`.
    pub id: String,
    /// The order of the interfaces (counterbalanced).
    pub order: [Interface; 2],
    /// Familiarisation done per interface, s.
    #[serde(default)]
    pub familiarised_s: Vec<(Interface, f64)>,
    /// Flights so far.
    #[serde(default)]
    pub flights: Vec<Flight>,
    /// Questionnaires so far.
    #[serde(default)]
    pub answers: Vec<Answers>,
    /// Flights cut short (the game was killed, the power went): not counted, kept on record
    /// with their recording, and flown again (the flight number stays free for the redo).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub interrupted: Vec<InterruptedFlight>,
}

/// A study flight that was cut short.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InterruptedFlight {
    /// The interface.
    pub interface: Interface,
    /// The flight number it was flying (1-based), which the redo takes.
    pub index: usize,
    /// The recovered recording (the game's recordings folder).
    pub recording: PathBuf,
    /// What it had flown, s.
    pub flown_s: f64,
}

/// What a participant does next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NextStep {
    /// Familiarise with the interface.
    Familiarise(Interface),
    /// Fly flight `k` (1-based) with it.
    Fly(Interface, usize),
    /// Answer the questionnaires about it.
    Questionnaires(Interface),
    /// Done.
    Done,
}

/// Counterbalancing: participants 1, 3, 5, ... start with the remote controller, 2, 4, ... with
/// the eyes (the paper's half-and-half).
pub fn counterbalanced_order(participant_number: usize) -> [Interface; 2] {
    if participant_number % 2 == 1 {
        [Interface::RemoteController, Interface::Eye]
    } else {
        [Interface::Eye, Interface::RemoteController]
    }
}

impl Participant {
    /// A new participant.
    pub fn new(id: &str, order: [Interface; 2]) -> Self {
        Self {
            id: id.to_owned(),
            order,
            familiarised_s: Vec::new(),
            flights: Vec::new(),
            answers: Vec::new(),
            interrupted: Vec::new(),
        }
    }

    /// The flights with `interface`.
    pub fn flights_with(&self, interface: Interface) -> Vec<&Flight> {
        self.flights
            .iter()
            .filter(|f| f.interface == interface)
            .collect()
    }

    /// The answers about `interface`.
    pub fn answers_for(&self, interface: Interface) -> Option<&Answers> {
        self.answers.iter().find(|a| a.interface == interface)
    }

    /// Practice time recorded with `interface`, s.
    pub fn familiarised(&self, interface: Interface) -> f64 {
        self.familiarised_s
            .iter()
            .find(|(i, _)| *i == interface)
            .map(|(_, s)| *s)
            .unwrap_or(0.0)
    }

    /// The next step, from what is recorded: resumes where the participant left off.
    pub fn next_step(&self, cfg: &StudyConfig) -> NextStep {
        for iface in self.order {
            if self.familiarised(iface) < cfg.familiarisation_s {
                return NextStep::Familiarise(iface);
            }
            let n = self.flights_with(iface).len();
            if n < cfg.flights_per_interface {
                return NextStep::Fly(iface, n + 1);
            }
            if self.answers_for(iface).is_none() {
                return NextStep::Questionnaires(iface);
            }
        }
        NextStep::Done
    }
}

/// The `keep` fastest valid flights (the paper's best-three rule), fastest first.
pub fn best_flights<'a>(flights: &[&'a Flight], keep: usize) -> Vec<&'a Flight> {
    let mut v: Vec<&Flight> = flights.iter().copied().filter(|f| f.valid()).collect();
    v.sort_by(|a, b| {
        a.lap
            .time_s
            .total_cmp(&b.lap.time_s)
            .then(a.index.cmp(&b.index))
    });
    v.truncate(keep);
    v
}

/// Errors reading or writing a study.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A study file is broken.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A recording could not be written.
    #[error(transparent)]
    Record(#[from] crate::race::RecordError),
    /// The track does not load.
    #[error(transparent)]
    Track(#[from] crate::track::TrackError),
    /// A figure could not be drawn or written.
    #[error("figure {0}")]
    Figure(#[from] crate::figure::FigureError),
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, StudyError> {
    let text = std::fs::read_to_string(path).map_err(|source| StudyError::Io {
        path: path.to_owned(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| StudyError::Format {
        path: path.to_owned(),
        message: format!("line {}, column {}: {e}", e.line(), e.column()),
    })
}

/// Writes JSON through a temporary file and a rename, so a crash never leaves half a file.
pub(crate) fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), StudyError> {
    let io = |source| StudyError::Io {
        path: path.to_owned(),
        source,
    };
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).map_err(io)?;
    }
    let tmp = path.with_extension("json.tmp");
    std::fs::write(
        &tmp,
        serde_json::to_string_pretty(value).expect("study files serialise"),
    )
    .map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// A study folder.
#[derive(Debug, Clone)]
pub struct Study {
    /// The folder.
    pub dir: PathBuf,
    /// Its design.
    pub config: StudyConfig,
    /// Its participants, by id.
    pub participants: Vec<Participant>,
}

impl Study {
    /// Creates a study folder (or opens it if it exists with the same design).
    pub fn create(dir: &Path, config: StudyConfig) -> Result<Self, StudyError> {
        let path = dir.join("study.json");
        if path.exists() {
            return Self::open(dir);
        }
        write_json(&path, &config)?;
        Ok(Self {
            dir: dir.to_owned(),
            config,
            participants: Vec::new(),
        })
    }

    /// Opens a study folder with all its participants.
    pub fn open(dir: &Path) -> Result<Self, StudyError> {
        let config: StudyConfig = read_json(&dir.join("study.json"))?;
        let mut participants = Vec::new();
        if let Ok(entries) = std::fs::read_dir(dir) {
            let mut dirs: Vec<PathBuf> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.join("participant.json").is_file())
                .collect();
            dirs.sort();
            for d in dirs {
                participants.push(read_json(&d.join("participant.json"))?);
            }
        }
        let study = Self {
            dir: dir.to_owned(),
            config,
            participants,
        };
        study.check()?;
        Ok(study)
    }

    /// Why this study's files cannot be analysed, or `Ok`: the design's numbers in range
    /// (1..=[`MAX_FLIGHTS`] flights per interface, 1..=that many kept, familiarisation 0..=1
    /// day), every participant folder with a `participant.json` (a folder with flights and
    /// none is a deleted file, not one participant fewer), ids non-empty and unique, an
    /// order of two different interfaces, flights numbered 1..=flights per interface once
    /// each, each with its folder's `metrics.json`, lap numbers finite, non-negative and
    /// within [`MAX_LAP_S`], and questionnaire answers in their scales. The error names the
    /// file.
    pub fn check(&self) -> Result<(), StudyError> {
        let bad = |path: PathBuf, message: String| StudyError::Format { path, message };
        let c = &self.config;
        let study_file = self.dir.join("study.json");
        if !(1..=MAX_FLIGHTS).contains(&c.flights_per_interface) {
            return Err(bad(
                study_file,
                format!(
                    "flights_per_interface = {} (1..={MAX_FLIGHTS})",
                    c.flights_per_interface
                ),
            ));
        }
        if !(1..=c.flights_per_interface).contains(&c.keep_best) {
            return Err(bad(
                study_file,
                format!(
                    "keep_best = {} (1..=flights_per_interface, {})",
                    c.keep_best, c.flights_per_interface
                ),
            ));
        }
        if !(c.familiarisation_s.is_finite() && (0.0..=86_400.0).contains(&c.familiarisation_s)) {
            return Err(bad(
                study_file,
                format!("familiarisation_s = {} (0..=86400 s)", c.familiarisation_s),
            ));
        }
        // A participant folder whose participant.json is gone.
        if let Ok(entries) = std::fs::read_dir(&self.dir) {
            for d in entries.filter_map(|e| e.ok().map(|e| e.path())) {
                let has_flights = std::fs::read_dir(&d).is_ok_and(|mut inner| {
                    inner.any(|e| {
                        e.is_ok_and(|e| {
                            // A flight folder: `eye-3`, `remote-controller-1`.
                            let n = e.file_name().to_string_lossy().into_owned();
                            e.path().is_dir()
                                && Interface::BOTH.iter().any(|i| {
                                    n.strip_prefix(&format!("{}-", i.slug()))
                                        .is_some_and(|k| k.parse::<usize>().is_ok())
                                })
                        })
                    })
                });
                if has_flights && !d.join("participant.json").is_file() {
                    return Err(bad(
                        d.join("participant.json"),
                        "missing, though the folder holds flights: restore it (a participant \
                         is never silently left out)"
                            .into(),
                    ));
                }
            }
        }
        for (i, p) in self.participants.iter().enumerate() {
            let file = self.participant_dir(&p.id).join("participant.json");
            if p.id.trim().is_empty() {
                return Err(bad(file, "empty id".into()));
            }
            if self.participants[..i].iter().any(|o| o.id == p.id) {
                return Err(bad(file, format!("id {} is used twice", p.id)));
            }
            if p.order[0] == p.order[1] {
                return Err(bad(
                    file,
                    format!(
                        "order [{:?}, {:?}]: two different interfaces",
                        p.order[0], p.order[1]
                    ),
                ));
            }
            if let Some((iface, s)) = p
                .familiarised_s
                .iter()
                .find(|(_, s)| !(s.is_finite() && *s >= 0.0))
            {
                return Err(bad(
                    file,
                    format!("familiarised {s} s with {iface:?} (≥ 0)"),
                ));
            }
            for (k, f) in p.flights.iter().enumerate() {
                let what = format!("flight {}-{}", f.interface.slug(), f.index);
                if !(1..=c.flights_per_interface).contains(&f.index)
                    || p.flights[..k]
                        .iter()
                        .any(|o| o.interface == f.interface && o.index == f.index)
                {
                    return Err(bad(
                        file,
                        format!(
                            "{what}: numbered once each within 1..={}",
                            c.flights_per_interface
                        ),
                    ));
                }
                let l = &f.lap;
                let numbers = [l.time_s, l.path_length_m, l.avg_speed_mps, l.max_speed_mps];
                if numbers.iter().any(|v| !(v.is_finite() && *v >= 0.0)) || l.time_s > MAX_LAP_S {
                    return Err(bad(
                        file,
                        format!(
                            "{what}: lap time {} s, path {} m, speeds {} / {} m/s (finite, ≥ 0, a lap within {MAX_LAP_S} s)",
                            l.time_s, l.path_length_m, l.avg_speed_mps, l.max_speed_mps
                        ),
                    ));
                }
                let metrics = self
                    .participant_dir(&p.id)
                    .join(&f.dir)
                    .join("metrics.json");
                if !metrics.is_file() {
                    return Err(bad(metrics, format!("{what}: its metrics.json is missing")));
                }
            }
            for a in &p.answers {
                if let Err(e) = a
                    .tlx
                    .score()
                    .map(|_| ())
                    .and_then(|()| a.ueq.score().map(|_| ()))
                {
                    return Err(bad(file, format!("answers about {:?}: {e}", a.interface)));
                }
            }
        }
        Ok(())
    }

    /// A participant's folder.
    pub fn participant_dir(&self, id: &str) -> PathBuf {
        self.dir.join(crate::files::slug(id))
    }

    /// Adds a participant (counterbalanced by their number), or returns the existing one.
    pub fn participant(&mut self, id: &str) -> Result<&mut Participant, StudyError> {
        if let Some(i) = self.participants.iter().position(|p| p.id == id) {
            return Ok(&mut self.participants[i]);
        }
        let p = Participant::new(id, counterbalanced_order(self.participants.len() + 1));
        self.save_participant(&p)?;
        self.participants.push(p);
        Ok(self.participants.last_mut().expect("just pushed"))
    }

    /// Writes a participant's record.
    pub fn save_participant(&self, p: &Participant) -> Result<(), StudyError> {
        write_json(&self.participant_dir(&p.id).join("participant.json"), p)
    }

    /// Records a flight: its trajectory, replay and metrics go into the participant's folder.
    pub fn add_flight(
        &mut self,
        id: &str,
        interface: Interface,
        outcome: &RunOutcome,
    ) -> Result<Flight, StudyError> {
        let pdir = self.participant_dir(id);
        let p = self.participant(id)?;
        let index = p.flights_with(interface).len() + 1;
        let rel = PathBuf::from(format!("{}-{index}", interface.slug()));
        let dir = pdir.join(&rel);
        std::fs::create_dir_all(&dir).map_err(|source| StudyError::Io {
            path: dir.clone(),
            source,
        })?;
        outcome.save_files(&dir)?;
        let flight = Flight {
            interface,
            index,
            lap: outcome.laps.first().cloned().unwrap_or_default(),
            seed: outcome.seed,
            dir: rel,
        };
        write_json(
            &dir.join("metrics.json"),
            &serde_json::json!({ "flight": flight, "laps": outcome.laps, "events": outcome.events }),
        )?;
        p.flights.push(flight.clone());
        let p = p.clone();
        self.save_participant(&p)?;
        Ok(flight)
    }

    /// Records a flight that was cut short (recovered from its journal at the next start): it
    /// does not count, and the same flight number is flown again.
    pub fn add_interrupted(
        &mut self,
        id: &str,
        flight: InterruptedFlight,
    ) -> Result<(), StudyError> {
        let p = self.participant(id)?;
        p.interrupted.push(flight);
        let p = p.clone();
        self.save_participant(&p)
    }

    /// Records the questionnaires about one interface.
    pub fn add_answers(&mut self, id: &str, answers: Answers) -> Result<(), StudyError> {
        let p = self.participant(id)?;
        p.answers.retain(|a| a.interface != answers.interface);
        p.answers.push(answers);
        let p = p.clone();
        self.save_participant(&p)
    }

    /// Records familiarisation time with one interface, s.
    pub fn add_familiarisation(
        &mut self,
        id: &str,
        interface: Interface,
        seconds: f64,
    ) -> Result<(), StudyError> {
        let p = self.participant(id)?;
        match p.familiarised_s.iter_mut().find(|(i, _)| *i == interface) {
            Some((_, s)) => *s += seconds,
            None => p.familiarised_s.push((interface, seconds)),
        }
        let p = p.clone();
        self.save_participant(&p)
    }
}
