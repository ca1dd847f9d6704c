//! The gaze pipeline: camera or file frames → MediaPipe face and iris landmarks (ONNX models on
//! ONNX Runtime or tract) → the paper's eq. (1) ratios → a per-user calibration → one of the ten
//! actions, with filtering. Its output is a [`crate::control::GazeAction`]: the same seam the
//! bots and the game use.

pub mod calibrate;
pub mod classify;
pub mod crop;
pub mod detect;
pub mod engine;
pub mod face;
pub mod features;
pub mod overlay;
pub mod pipeline;
pub mod source;

pub use calibrate::{Calibration, CalibrationStep, Profile};
pub use classify::{ActionFilter, Classifier, FilterConfig, FilteredAction, Reading};
pub use crop::{RgbFrame, Roi};
pub use engine::{Engine, EngineChoice, Model, ModelSet, open_engine};
pub use face::{Eye, Face, FaceTracker, StageTimes};
pub use features::Features;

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
