//! `gazerace play`: the game window.

use super::CliError;
use clap::Parser;
use gazerace::control::FlightMode;
use gazerace::render::CameraKind;
use gazerace::virtual_pilot::source::parse_virtual;
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `play` (also parsed on their own when no command is given).
#[derive(Parser)]
pub struct PlayArgs {
    /// A track to race (it is added to the menu's list of `tracks/*.ron`).
    #[arg(long)]
    track: Option<PathBuf>,
    /// The flight controller: builtin | ardupilot | ardupilot:PATH (ArduPilot SITL in
    /// lockstep with the sim; each attempt starts its own process, which takes a few seconds).
    #[arg(long, default_value = "builtin")]
    autopilot: gazerace::autopilot::AutopilotChoice,
    /// Skip the menu and race with: keyboard | gamepad | eye | stick-bot | gaze-bot.
    #[arg(long)]
    input: Option<gazerace::pilot::PilotKind>,
    /// Race this many laps, then record, write the screenshot and exit (0 when all laps were
    /// completed, 1 otherwise). For scripted runs.
    #[arg(long)]
    exit_after_laps: Option<u32>,
    /// Exit after this many seconds (wall time), e.g. to script a look at the menu.
    #[arg(long)]
    exit_after_seconds: Option<f64>,
    /// With --exit-after-laps or --exit-after-seconds: write the last frame (scene and UI)
    /// here as PNG.
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// Keep settings and recordings in this folder instead of the per-user ones.
    #[arg(long)]
    data_dir: Option<PathBuf>,
    /// Start fullscreen (F11 toggles).
    #[arg(long)]
    fullscreen: bool,
    /// Game seconds per wall second (1 = real time).
    #[arg(long, default_value_t = 1.0)]
    time_scale: f64,
    /// fpv | chase | top.
    #[arg(long)]
    camera: Option<CameraKind>,
    /// position-hold | angle | acro (acro rates: the settings, `gazerace rates`).
    #[arg(long)]
    mode: Option<FlightMode>,
    /// Pilot name (recordings and best laps are per pilot).
    #[arg(long)]
    pilot: Option<String>,
    /// Turn vsync off and cap the frame rate (0 = uncapped).
    #[arg(long)]
    max_fps: Option<u32>,
    /// Seed of the first attempt.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Eye input from files instead of the webcam: an image, a folder of images, a sample
    /// stream recorded with `gazerace gaze --json` (.json), or `virtual[:SEED]`, the virtual
    /// pilot: a rendered face that calibrates when asked and flies what a gaze bot decides.
    #[arg(long)]
    gaze_input: Option<String>,
    /// Webcam index for eye input.
    #[arg(long, default_value_t = 0)]
    camera_index: u32,
    /// Calibration profile for eye input (default: the pilot's, in the data folder).
    #[arg(long)]
    profile: Option<PathBuf>,
    /// Inference engine for eye input: auto (LiteRT with the single face mesh with attention, or with the two models if that cannot be set up; else ONNX Runtime; else tract) | litert-one (that single model) | litert (LiteRT with the face mesh and iris models) | ort | tract.
    #[arg(long, default_value = "auto")]
    engine: gazerace::gaze::EngineChoice,
    /// Open the eye calibration screen first.
    #[arg(long)]
    calibrate: bool,
    /// Open the track editor first: on the --track file (or the last raced), or with `new`
    /// on a new track.
    #[arg(long, num_args = 0..=1, default_missing_value = "selected", value_parser = ["selected", "new"])]
    edit: Option<String>,
    /// Run a study in this folder (created if new) for --participant.
    #[arg(long, requires = "participant")]
    study: Option<PathBuf>,
    /// The participant's id in the study, e.g. P03 (new ones are counterbalanced by arrival).
    #[arg(long, requires = "study")]
    participant: Option<String>,
}

/// Opens the game with these options and runs it until it closes.
pub fn run(a: PlayArgs) -> Result<ExitCode, CliError> {
    if a.screenshot.is_some() && a.exit_after_laps.is_none() && a.exit_after_seconds.is_none() {
        return Err(CliError::Usage(
            "--screenshot needs --exit-after-laps or --exit-after-seconds (the shot is the last frame)".into(),
        ));
    }
    if !(a.time_scale > 0.0 && a.time_scale <= 100.0) {
        return Err(CliError::Usage(format!(
            "--time-scale {}: must be in (0, 100]",
            a.time_scale
        )));
    }
    let gaze_virtual = a.gaze_input.as_deref().and_then(parse_virtual);
    if let Some(s) = a.gaze_input.as_deref()
        && s.starts_with("virtual")
        && gaze_virtual.is_none()
    {
        return Err(CliError::Usage(format!(
            "--gaze-input {s}: the virtual pilot is `virtual` or `virtual:SEED`"
        )));
    }
    let opts = gazerace::game::PlayOptions {
        track: a.track,
        input: a.input,
        exit_after_laps: a.exit_after_laps,
        exit_after_s: a.exit_after_seconds,
        screenshot: a.screenshot,
        data_dir: a.data_dir,
        fullscreen: a.fullscreen,
        time_scale: a.time_scale,
        camera: a.camera,
        mode: a.mode,
        pilot_name: a.pilot,
        max_fps: a.max_fps,
        seed: a.seed,
        gaze_virtual,
        gaze_input: a
            .gaze_input
            .filter(|_| gaze_virtual.is_none())
            .map(PathBuf::from),
        camera_index: a.camera_index,
        profile: a.profile,
        engine: a.engine,
        calibrate: a.calibrate,
        edit: a.edit.map(|e| e == "selected"),
        study: a.study.zip(a.participant),
        autopilot: match a.autopilot {
            gazerace::autopilot::AutopilotChoice::BuiltIn => None,
            gazerace::autopilot::AutopilotChoice::ArduPilot(binary) => {
                // Refused before the window opens when there is no binary.
                gazerace::autopilot::sitl::find_binary(binary.as_deref())?;
                Some(gazerace::autopilot::ArduPilotOptions {
                    binary,
                    ..gazerace::autopilot::ArduPilotOptions::in_dir(
                        std::env::temp_dir().join("gazerace-ardupilot"),
                    )
                })
            }
        },
        ..Default::default()
    };
    gazerace::game::play(opts)?;
    Ok(ExitCode::SUCCESS)
}
