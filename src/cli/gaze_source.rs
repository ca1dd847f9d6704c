//! Where `gaze` and `calibrate` get their frames, their face tracker and their tuning.

use super::CliError;
use super::common::parse_size;
use clap::Args;
use gazerace::gaze::source::{CameraRequest, CameraSource, FileSource, FrameSource};
use gazerace::gaze::{EngineChoice, FaceTracker, ModelSet, open_engine};
use gazerace::settings::{Settings, SettingsError};
use gazerace::tuning::Tuning;
use gazerace::virtual_pilot::source::{VirtualSource, parse_virtual};
use glam::UVec2;
use std::path::PathBuf;

/// The frame source and inference engine arguments shared by `gaze` and `calibrate`.
#[derive(Args)]
pub struct GazeSourceArgs {
    /// Camera index (see --list-cameras).
    #[arg(long, conflicts_with = "input")]
    camera: Option<u32>,
    /// An image, or a folder of images (played at --fps), or `virtual[:SEED]` (a rendered
    /// virtual pilot), instead of a camera.
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Frame rate of file input, or the rate asked of the camera, frames/s.
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// Camera resolution, WIDTHxHEIGHT.
    #[arg(long, default_value = "640x480", value_parser = parse_size)]
    resolution: UVec2,
    /// Inference engine: auto (LiteRT with the single face mesh with attention, or with the two models if that cannot be set up; else ONNX Runtime; else tract) | litert-one (that single model) | litert (LiteRT with the face mesh and iris models) | ort | tract.
    #[arg(long, default_value = "auto")]
    pub engine: EngineChoice,
}

impl GazeSourceArgs {
    /// Frames from `input` (images, a folder, `virtual[:SEED]`) or else camera `camera`, at
    /// 30 frames/s and 640×480, on `engine`.
    pub fn new(input: Option<PathBuf>, camera: Option<u32>, engine: EngineChoice) -> Self {
        Self {
            camera,
            input,
            fps: 30.0,
            resolution: UVec2::new(640, 480),
            engine,
        }
    }
}

/// Opens the image files given, or else the camera (index 0 unless one was given).
pub fn open_source(a: &GazeSourceArgs) -> Result<Box<dyn FrameSource>, CliError> {
    let virtual_seed = a
        .input
        .as_ref()
        .filter(|p| !p.exists())
        .and_then(|p| p.to_str())
        .and_then(parse_virtual);
    if let Some(seed) = virtual_seed {
        return Ok(Box::new(VirtualSource::new(seed, None)?));
    }
    match (&a.input, a.camera) {
        (Some(path), _) => Ok(Box::new(FileSource::open(path, a.fps, 1)?)),
        (None, camera) => {
            let req = CameraRequest {
                index: camera.unwrap_or(0),
                width: a.resolution.x,
                height: a.resolution.y,
                fps: a.fps.round().clamp(1.0, 240.0) as u32,
            };
            Ok(Box::new(CameraSource::open(req)?))
        }
    }
}

/// Opens the inference engine chosen and a face tracker on it, saying on stderr which it is.
pub fn open_tracker(choice: EngineChoice, both_eyes: bool) -> Result<FaceTracker, CliError> {
    let engine = open_engine_saying(choice)?;
    Ok(FaceTracker::new(engine).with_both_eyes(both_eyes))
}

/// Opens the inference engine chosen, saying on stderr which it is (and, for `auto`, what
/// was passed over and why): for commands that open their engines themselves, once per
/// person or run (`gaze eval`, the eye bot's `bench`), this is opened to say it and dropped.
pub fn open_engine_saying(
    choice: EngineChoice,
) -> Result<Box<dyn gazerace::gaze::Engine>, CliError> {
    let (engine, note) = open_engine(choice, &ModelSet::builtin())?;
    if let Some(n) = note {
        eprintln!("{n}");
    }
    eprintln!("engine: {}", engine.describe());
    Ok(engine)
}

/// The eye-control tuning the game flies with: the user's settings' (`tuning` in
/// `settings.ron`), or the defaults (with a message on stderr when the file is broken).
pub fn user_tuning() -> Tuning {
    let file = gazerace::files::DataDir::for_user().settings_file;
    let (settings, problem) = Settings::load_or_default(&file);
    match problem {
        // Only the input was not kept: the file's tuning is in use.
        None | Some(SettingsError::Input { .. } | SettingsError::Clamped { .. }) => {}
        Some(e) => eprintln!("gazerace: {e} — using the default tuning"),
    }
    settings.tuning
}
