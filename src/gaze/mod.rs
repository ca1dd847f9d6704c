//! The gaze pipeline: camera or file frames → MediaPipe face and iris landmarks (ONNX models on
//! ONNX Runtime or tract) → the paper's eq. (1) ratios → a per-user calibration → one of the ten
//! actions, with filtering. Its output is a [`crate::control::GazeAction`]: the same seam the
//! bots and the game use.
//!
//! - [`pipeline`] — [`GazePipeline`], the one path from a frame to a filtered action, used by
//!   the game's gaze thread, `gazerace gaze`, `calibrate` and `bench --gaze`.
//! - [`link`] — [`EyeLink`], the gaze thread: a source through the pipeline, as messages.
//! - [`failsafe`] — [`EyeFailsafe`], what the drone does when the eye cannot fly it.
//! - [`pilot`] — [`EyePilot`], the eye as a [`crate::pilot::Pilot`], fed by an [`EyeFeed`].
//! - [`calibrate`], [`setup`] — Algorithm 1, profiles, and what the user is told meanwhile.
//! - [`source`], [`engine`], [`detect`], [`crop`], [`face`], [`features`], [`classify`],
//!   [`overlay`] — the stages.
//!
//! Its tuning (classifier thresholds, filter timing, failsafes, calibration) is
//! [`crate::tuning::Tuning`].

pub mod attention;
pub mod calibrate;
pub mod classify;
pub mod crop;
pub mod detect;
pub mod engine;
pub mod face;
pub mod failsafe;
pub mod features;
pub mod link;
pub mod litert;
pub mod overlay;
pub mod pilot;
pub mod pipeline;
pub mod setup;
pub mod source;

pub use calibrate::{Calibration, CalibrationStep, Profile, instruction};
pub use classify::{ActionFilter, Classifier, FilteredAction, PoseReference, Reading, Rejection};
pub use crop::{RgbFrame, Roi};
pub use engine::{Engine, EngineChoice, Model, ModelSet, UnknownEngine, open_engine};
pub use face::{Eye, Face, FaceTracker, LandmarkModel, StageTimes};
pub use failsafe::{EyeFailsafe, EyeState};
pub use features::{Features, View};
pub use link::{
    CustomSource, EyeLink, EyeMessage, GazeSourceSpec, LinkProblem, Prompter, Thumbnail,
};
pub use pilot::{EyeFeed, EyePilot, Latency, StepClock};
pub use pipeline::{GazePipeline, GazeSample};
pub use setup::{SetupHint, mean_brightness, setup_hints};
pub use source::TimedFrame;

use std::path::PathBuf;

/// What can go wrong in the gaze pipeline.
#[derive(Debug, thiserror::Error)]
pub enum GazeError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// No inference engine could be started.
    #[error("inference engine: {0}")]
    Engine(String),
    /// A frame was given to a pipeline that reads recorded features only
    /// ([`GazePipeline::recorded`]).
    #[error("this pipeline reads recorded features: it has no face tracker")]
    NoTracker,
    /// The operating system would not start the gaze thread.
    #[error("cannot start the gaze thread: {0}")]
    ThreadSpawn(#[source] std::io::Error),
    /// The gaze thread did not say it was ready (its engine loaded) within two minutes, or
    /// stopped before it did.
    #[error("the gaze thread did not start")]
    ThreadNotReady,
    /// A model could not be loaded or run.
    #[error("model {model}: {message}")]
    Model {
        /// The model's file name.
        model: &'static str,
        /// What went wrong.
        message: String,
    },
    /// A calibration profile is broken.
    #[error("profile {path}: {message}")]
    Profile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A profile was calibrated with landmark models this engine cannot run.
    #[error(
        "the profile was calibrated with the landmarks of {}, which {engine} cannot run: \
         calibrate again with this engine, or run LiteRT's single model (--engine litert-one)",
        wanted.name()
    )]
    LandmarkModel {
        /// The profile's landmark models.
        wanted: face::LandmarkModel,
        /// The engine, described.
        engine: String,
    },
    /// There is no camera.
    #[error("no camera found (is one plugged in, and may this user open /dev/video*?)")]
    NoCamera,
    /// The camera may not be opened by this user.
    #[error("camera: permission denied ({0}); add the user to the `video` group")]
    CameraPermission(String),
    /// The camera stopped sending frames.
    #[error("camera disconnected: {0}")]
    CameraDisconnected(String),
    /// The camera failed otherwise (format, driver).
    #[error("camera: {0}")]
    Camera(String),
    /// A recorded sample stream is broken.
    #[error("{path}: {message}")]
    Stream {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// An image could not be decoded.
    #[error("{path}: {message}")]
    Image {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}
