//! `gazerace fly --mavlink …`: the eyes (or a gamepad) fly a real MAVLink copter, with the
//! safety rules of [`gazerace::autopilot::vehicle`]. The operator confirms every arming in
//! the terminal.

use super::CliError;
use super::gaze_source::{GazeSourceArgs, open_source, open_tracker, user_tuning};
use clap::{Args, ValueEnum};
use gazerace::autopilot::vehicle::{FlightLimits, LinkSpec, Reading, VehicleLink, fly_vehicle};
use gazerace::control::{Command, FlightPhase};
use gazerace::gaze::failsafe::EyeState;
use gazerace::gaze::{EyeFailsafe, GazePipeline, Profile};
use gazerace::input::{GamepadEvent, Gamepads, UiAction};
use std::io::{BufRead, IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;

/// What flies the vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FlyInput {
    /// The eyes through the gaze pipeline (a calibrated profile is needed).
    Eye,
    /// A gamepad (its arm button asks to arm).
    Gamepad,
}

/// `gazerace fly`.
#[derive(Args)]
pub struct FlyArgs {
    /// The vehicle: udp:HOST:PORT or tcp:HOST:PORT (e.g. tcp:127.0.0.1:5760 for a SITL).
    #[arg(long)]
    mavlink: LinkSpec,
    /// What flies it.
    #[arg(long, value_enum)]
    input: FlyInput,
    /// The calibration profile for --input eye.
    #[arg(long, required_if_eq("input", "eye"))]
    profile: Option<PathBuf>,
    /// The fence's radius around the take-off point, m (set in the vehicle too).
    #[arg(long, default_value_t = FlightLimits::default().fence_radius_m)]
    fence_radius_m: f32,
    /// The fence's ceiling, m.
    #[arg(long, default_value_t = FlightLimits::default().fence_alt_m)]
    fence_alt_m: f32,
    /// The take-off height, m.
    #[arg(long, default_value_t = FlightLimits::default().takeoff_height_m)]
    takeoff_height_m: f32,
    /// Eye frames from images, a folder or `virtual[:SEED]` instead of the camera.
    #[arg(long)]
    gaze_input: Option<PathBuf>,
    /// Camera index for --input eye.
    #[arg(long, conflicts_with = "gaze_input")]
    camera: Option<u32>,
    /// Inference engine: auto (LiteRT with the single face mesh with attention, or with the two models if that cannot be set up; else ONNX Runtime; else tract) | litert-one (that single model) | litert (LiteRT with the face mesh and iris models) | ort | tract.
    #[arg(long, default_value = "auto")]
    engine: gazerace::gaze::EngineChoice,
}

/// Asks the operator on the terminal; only "arm" confirms. With no terminal nothing is armed.
fn confirm_on_terminal(question: &str) -> bool {
    if !std::io::stdin().is_terminal() {
        eprintln!("gazerace fly: {question} — refused: no terminal to confirm on");
        return false;
    }
    eprint!("gazerace fly: {question}\n  type `arm` and Enter to confirm, anything else refuses: ");
    std::io::stderr().flush().ok();
    let mut line = String::new();
    std::io::stdin().lock().read_line(&mut line).ok();
    line.trim() == "arm"
}

/// Flies until the input ends (Ctrl-C ends the process; the vehicle's own failsafes then
/// take over once the overrides stop).
pub fn run(a: FlyArgs) -> Result<ExitCode, CliError> {
    let limits = FlightLimits {
        fence_radius_m: a.fence_radius_m,
        fence_alt_m: a.fence_alt_m,
        takeoff_height_m: a.takeoff_height_m,
        ..FlightLimits::default()
    };
    let mut link = VehicleLink::connect(&a.mavlink)?;
    eprintln!(
        "gazerace fly: connected to {:?}; waiting for its heartbeat",
        a.mavlink
    );
    let log = match a.input {
        FlyInput::Gamepad => {
            let mut pads = Gamepads::open();
            let settings = gazerace::input::GamepadSettings::default();
            let mut input = |_t: f64, _phase: FlightPhase| {
                let arm = pads
                    .poll(&settings)
                    .iter()
                    .any(|e| matches!(e, GamepadEvent::Action(UiAction::ToggleArm)));
                match pads.sticks(&settings) {
                    Some(sticks) => Reading::Fresh(Command {
                        sticks,
                        toggle_arm: arm,
                        action: None,
                    }),
                    // No pad: the dead man counts.
                    None => Reading::Stale,
                }
            };
            fly_vehicle(&mut link, &mut input, &mut confirm_on_terminal, &limits)?
        }
        FlyInput::Eye => {
            let profile = Profile::load(a.profile.as_deref().expect("required by clap"))?;
            let tuning = user_tuning();
            let source = GazeSourceArgs::new(a.gaze_input.clone(), a.camera, a.engine);
            let tracker = open_tracker(a.engine, false)?;
            let mut pipeline = GazePipeline::new(tracker, Some(profile), &tuning)?;
            let mut frames = open_source(&source)?;
            let mut failsafe = EyeFailsafe::new(tuning.failsafe, tuning.actions);
            let mut input = |t: f64, phase: FlightPhase| {
                match frames.next_frame() {
                    None => return Reading::Done,
                    Some(Ok(frame)) => match pipeline.process(&frame) {
                        // No face is a reading too: the failsafe holds, then lands.
                        Ok(sample) => failsafe.message(t, sample.action),
                        Err(e) => eprintln!("gazerace fly: {e}"),
                    },
                    Some(Err(e)) => eprintln!("gazerace fly: {e}"),
                }
                let cmd = failsafe.command(t, phase, None, false);
                // No face (or no fresh message) is no fresh reading: the link's dead man
                // holds, then lands after 3 s.
                if failsafe.state() == EyeState::Flying {
                    Reading::Fresh(cmd)
                } else {
                    Reading::Stale
                }
            };
            fly_vehicle(&mut link, &mut input, &mut confirm_on_terminal, &limits)?
        }
    };
    for (t, e) in &log.events {
        println!("{t:7.2} s  {e}");
    }
    println!(
        "up to {:.1} m high, {:.1} m from the take-off point",
        log.max_height_m, log.max_distance_m
    );
    Ok(ExitCode::SUCCESS)
}
