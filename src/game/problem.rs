//! What keeps the game from doing what a person asked, as values: eyes that cannot fly or be
//! calibrated ([`EyeProblem`]) and an attempt that cannot start ([`StartProblem`]). They stay
//! typed up to the edge, where a toast or the banner shows their message (`e.to_string()`).

use crate::gaze::GazeError;
use crate::pilot::RecipeError;
use crate::race::{RecordError, ReplayMismatch};
use std::sync::Arc;

/// Why eye input cannot do what was asked.
#[derive(Debug, Clone, thiserror::Error)]
pub enum EyeProblem {
    /// The gaze link could not start (no engine, no gaze thread). Shared: the eye side keeps
    /// it for the menu's status too.
    #[error("eye input unavailable: {0}")]
    Unavailable(Arc<GazeError>),
    /// The pilot has no profile: the eyes cannot fly before a calibration.
    #[error("calibrate first: eye control needs your profile")]
    NoProfile,
    /// A calibration of some actions only (a redo), with no profile to merge it into.
    #[error("a redo goes into your saved profile, and there is none: calibrate every action first")]
    NothingToRedo,
    /// The calibration gave a profile that cannot fly (e.g. every frame was the same): it is
    /// neither used nor saved.
    #[error("calibration not used: {0}")]
    Unusable(String),
    /// The profile is in use but could not be written to its file.
    #[error(transparent)]
    Save(Arc<GazeError>),
    /// The profile was calibrated with landmark models the engine cannot run
    /// ([`GazeError::LandmarkModel`]): the eyes cannot fly with it, nor can actions be redone
    /// into it; a full calibration can.
    #[error(transparent)]
    Landmarks(Arc<GazeError>),
}

/// Why an attempt cannot start.
#[derive(Debug, thiserror::Error)]
pub enum StartProblem {
    /// The eyes cannot fly.
    #[error(transparent)]
    Eye(#[from] EyeProblem),
    /// The eye bot is offered by the bench only.
    #[error("the eye bot flies in the bench: gazerace bench --pilot eye-bot")]
    EyeBot,
    /// The replay's file could not be read.
    #[error("cannot replay: {0}")]
    ReplayFile(RecordError),
    /// The pilot cannot be made otherwise.
    #[error(transparent)]
    Pilot(RecipeError),
    /// The replay was recorded on another track or airframe.
    #[error(transparent)]
    Mismatch(#[from] ReplayMismatch),
}

impl From<RecipeError> for StartProblem {
    /// A replay file that would not load is a [`StartProblem::ReplayFile`]; anything else
    /// keeps its own message.
    fn from(e: RecipeError) -> Self {
        match e {
            RecipeError::Replay(r) => StartProblem::ReplayFile(r),
            other => StartProblem::Pilot(other),
        }
    }
}
