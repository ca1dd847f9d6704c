//! How the game is started (the command line's choices, [`PlayOptions`]) and what stops it
//! ([`GameError`]).

use crate::control::FlightMode;
use crate::pilot::PilotKind;
use crate::render::{CameraKind, RenderError};
use std::path::PathBuf;

/// How `gazerace play` starts.
#[derive(Debug, Clone)]
pub struct PlayOptions {
    /// A track to offer (and start on) besides those in `tracks_dir`.
    pub track: Option<PathBuf>,
    /// The folder whose `.ron` files the menu lists.
    pub tracks_dir: PathBuf,
    /// Start racing at once with this input (no menu).
    pub input: Option<PilotKind>,
    /// Exit after this many completed laps (scripted runs); the race is that many laps.
    pub exit_after_laps: Option<u32>,
    /// Exit after this much wall time (scripted runs of the menu or a human race).
    pub exit_after_s: Option<f64>,
    /// Write a screenshot (scene and UI) here when a scripted run ends.
    pub screenshot: Option<PathBuf>,
    /// Keep settings and recordings here instead of the per-user folders.
    pub data_dir: Option<PathBuf>,
    /// Start fullscreen.
    pub fullscreen: bool,
    /// Game time per wall time (1 = real time).
    pub time_scale: f64,
    /// Override the settings' camera.
    pub camera: Option<CameraKind>,
    /// Override the settings' flight mode.
    pub mode: Option<FlightMode>,
    /// Override the settings' pilot name.
    pub pilot_name: Option<String>,
    /// Override the settings' frame cap (0 = none) and turn vsync off.
    pub max_fps: Option<u32>,
    /// Seed of the first attempt (then +1 per attempt).
    pub seed: u64,
    /// Eye input from files instead of the camera: images, a folder, or a recorded sample
    /// stream (`.json`).
    pub gaze_input: Option<PathBuf>,
    /// Eye input from the virtual pilot (this person seed) instead of the camera.
    pub gaze_virtual: Option<u64>,
    /// Camera index for eye input.
    pub camera_index: u32,
    /// The calibration profile for eye input (default: the pilot's, in the data folder).
    pub profile: Option<PathBuf>,
    /// Inference engine for eye input.
    pub engine: crate::gaze::EngineChoice,
    /// Open the eye calibration screen at start.
    pub calibrate: bool,
    /// Open the track editor at start: on the selected track (`Some(true)`) or a new one.
    pub edit: Option<bool>,
    /// Run a study: its folder and the participant's id.
    pub study: Option<(PathBuf, String)>,
    /// Fly through ArduPilot SITL instead of the built-in controller (each attempt's
    /// process works in its own folder under `work_dir`).
    pub autopilot: Option<crate::autopilot::ArduPilotOptions>,
}

impl Default for PlayOptions {
    fn default() -> Self {
        Self {
            track: None,
            tracks_dir: PathBuf::from("tracks"),
            input: None,
            exit_after_laps: None,
            exit_after_s: None,
            screenshot: None,
            data_dir: None,
            fullscreen: false,
            time_scale: 1.0,
            camera: None,
            mode: None,
            pilot_name: None,
            max_fps: None,
            seed: 1,
            gaze_input: None,
            gaze_virtual: None,
            camera_index: 0,
            profile: None,
            engine: crate::gaze::EngineChoice::Auto,
            calibrate: false,
            edit: None,
            study: None,
            autopilot: None,
        }
    }
}

/// Errors that stop the game.
#[derive(Debug, thiserror::Error)]
pub enum GameError {
    /// No window could be opened.
    #[error("cannot open a window: {0}")]
    Window(String),
    /// The GPU could not be set up.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// A scripted run did not do what was asked.
    #[error("{0}")]
    Script(String),
}
