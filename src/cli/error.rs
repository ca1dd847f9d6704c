//! What can stop a command: the library's errors, file errors and bad arguments.

use std::path::PathBuf;

/// Every way a `gazerace` command can fail; its `Display` is the line printed on stderr.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A track file did not load or check.
    #[error(transparent)]
    Track(#[from] gazerace::track::TrackError),
    /// A sweep could not be read, flown or merged.
    #[error(transparent)]
    Sweep(#[from] gazerace::bench::sweep::SweepError),
    /// A track could not be generated.
    #[error(transparent)]
    Generate(#[from] gazerace::plan::GenerateError),
    /// An airframe file did not load.
    #[error(transparent)]
    Airframe(#[from] gazerace::airframe::AirframeError),
    /// A replay or trajectory file could not be read or written.
    #[error(transparent)]
    Record(#[from] gazerace::race::RecordError),
    /// Off-screen rendering failed.
    #[error(transparent)]
    Render(#[from] gazerace::render::RenderError),
    /// The gaze pipeline, its source or a calibration profile failed.
    #[error(transparent)]
    Gaze(#[from] gazerace::gaze::GazeError),
    /// A study could not be simulated, opened or reported on.
    #[error(transparent)]
    Study(#[from] gazerace::study::StudyError),
    /// The game stopped with an error.
    #[error(transparent)]
    Game(#[from] gazerace::game::GameError),
    /// A confusion matrix file could not be used.
    #[error(transparent)]
    Confusion(#[from] gazerace::control::ConfusionError),
    /// The virtual pilot's face could not be built.
    #[error(transparent)]
    Face(#[from] gazerace::virtual_pilot::FaceError),
    /// A virtual-pilot evaluation failed.
    #[error(transparent)]
    Eval(#[from] gazerace::virtual_pilot::eval::EvalError),
    /// The outside autopilot cannot be used.
    #[error(transparent)]
    Autopilot(#[from] gazerace::autopilot::AutopilotError),
    /// A bench batch failed.
    #[error(transparent)]
    Bench(#[from] gazerace::bench::BenchError),
    /// A figure could not be written.
    #[error(transparent)]
    Figure(#[from] gazerace::figure::FigureError),
    /// A pilot named on the command line cannot fly here.
    #[error(transparent)]
    Pilot(#[from] gazerace::pilot::RecipeError),
    /// A file or folder could not be written or created.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A JSON document could not be produced for a file.
    #[error("{path}: {source}")]
    Json {
        /// The file it was meant for.
        path: PathBuf,
        /// The serializer's error.
        source: serde_json::Error,
    },
    /// An image could not be written.
    #[error("{path}: {source}")]
    Image {
        /// The image file.
        path: PathBuf,
        /// The encoder's error.
        source: image::ImageError,
    },
    /// A bad value or a bad combination of arguments on the command line.
    #[error("{0}")]
    Usage(String),
    /// A replay was recorded on another track or airframe than the one given.
    #[error("{path}: {mismatch}")]
    ReplayMismatch {
        /// The replay file.
        path: PathBuf,
        /// What differs.
        mismatch: gazerace::race::ReplayMismatch,
    },
    /// A replay to render has no steps to show.
    #[error("the replay has no steps")]
    EmptyReplay,
    /// A frame's pixels do not fill its size, so no image can be made of it.
    #[error("bad frame")]
    BadFrame,
    /// The gaze input ran out before every action was calibrated.
    #[error("the input ended before the calibration was complete")]
    CalibrationIncomplete,
}
