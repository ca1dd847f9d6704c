//! A study run in the game (`--study DIR --participant ID`): the study folder, who flies, and
//! the glue between the game's attempts and forms and the study's records. Each method writes
//! the study folder at once and returns what went wrong as a [`StudyError`], for the game to
//! show.

use crate::pilot::PilotKind;
use crate::run::RunOutcome;
use crate::study::questionnaire::{TlxAnswers, UeqAnswers};
use crate::study::{Answers, Interface, Participant, Study, StudyConfig, StudyError};
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// What a study attempt counts as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StudyAttempt {
    /// Familiarisation: its duration counts towards the practice time.
    Practice,
    /// One of the recorded flights.
    Flight,
}

/// A study being run in the game for one participant.
pub struct StudyRun {
    /// The study folder.
    pub study: Study,
    /// The participant flying.
    pub participant: String,
    /// Where the report went, once written.
    pub report: Option<PathBuf>,
}

impl StudyRun {
    /// Opens (or creates, with `track` as its track) the study in `dir` and the participant
    /// `id` (new ones are counterbalanced by arrival).
    pub fn open(dir: &Path, id: &str, track: PathBuf) -> Result<Self, StudyError> {
        let config = StudyConfig {
            track,
            ..StudyConfig::default()
        };
        let study = Study::create(dir, config).and_then(|mut s| {
            s.participant(id)?;
            Ok(s)
        })?;
        Ok(Self {
            study,
            participant: id.to_owned(),
            report: None,
        })
    }

    /// The participant's record.
    pub fn record(&self) -> Option<&Participant> {
        self.study
            .participants
            .iter()
            .find(|p| p.id == self.participant)
    }

    /// The input a study interface is flown with: the eyes, or the gamepad (the keyboard when
    /// no gamepad is connected).
    pub fn input_for(iface: Interface, gamepad_connected: bool) -> PilotKind {
        match iface {
            Interface::Eye => PilotKind::Eye,
            Interface::RemoteController if gamepad_connected => PilotKind::Gamepad,
            Interface::RemoteController => PilotKind::Keyboard,
        }
    }

    /// Counts a finished study attempt: a flight's outcome, or practice time since `started`.
    pub fn count_attempt(
        &mut self,
        kind: StudyAttempt,
        iface: Interface,
        outcome: &RunOutcome,
        started: SystemTime,
    ) -> Result<(), StudyError> {
        let id = self.participant.clone();
        match kind {
            StudyAttempt::Flight => self.study.add_flight(&id, iface, outcome).map(|_| ()),
            StudyAttempt::Practice => {
                let secs = started.elapsed().map(|d| d.as_secs_f64()).unwrap_or(0.0);
                self.study.add_familiarisation(&id, iface, secs)
            }
        }
    }

    /// Submits the questionnaires about `iface` for the participant.
    pub fn submit(
        &mut self,
        iface: Interface,
        tlx: [u8; 6],
        ueq: [u8; 26],
    ) -> Result<(), StudyError> {
        let answers = Answers {
            interface: iface,
            tlx: TlxAnswers(tlx),
            ueq: UeqAnswers(ueq),
        };
        let id = self.participant.clone();
        self.study.add_answers(&id, answers)
    }

    /// Marks practice with `iface` as done: its practice time becomes the study's.
    pub fn finish_practice(&mut self, iface: Interface) -> Result<(), StudyError> {
        let id = self.participant.clone();
        let need = self.study.config.familiarisation_s;
        self.study.add_familiarisation(&id, iface, need)
    }

    /// Writes the study's report into `<study>/report` and returns that folder.
    pub fn write_report(&mut self) -> Result<PathBuf, StudyError> {
        let out = self.study.dir.join("report");
        crate::study::report(&self.study, &out)?;
        self.report = Some(out.clone());
        Ok(out)
    }
}
