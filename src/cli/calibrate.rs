//! `gazerace calibrate`: a user's eye actions, calibrated in the terminal.

use super::CliError;
use super::gaze_source::{GazeSourceArgs, open_source, open_tracker};
use clap::Args;
use gazerace::control::GazeAction;
use gazerace::gaze::{Calibration, CalibrationStep, Features, Profile};
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `calibrate`.
#[derive(Args)]
pub struct CalibrateArgs {
    #[command(flatten)]
    source: GazeSourceArgs,
    /// Whose profile this is.
    #[arg(long)]
    user: String,
    /// Where profiles are kept (default: the per-user data folder, `profiles/`).
    #[arg(long)]
    profiles: Option<PathBuf>,
    /// Redo only this action in the user's existing profile.
    #[arg(long)]
    redo: Option<String>,
    /// Seconds to get into each action before capture.
    #[arg(long, default_value_t = 2.0)]
    settle: f64,
    /// Frames captured per action.
    #[arg(long, default_value_t = 30)]
    frames_per_action: usize,
}

/// What to tell the user to do for each action.
fn hint(x: GazeAction) -> &'static str {
    match x {
        GazeAction::Center => "look at the middle of the screen, relaxed",
        GazeAction::Up => "look up (eyes only, keep the head still)",
        GazeAction::Down => "look down",
        GazeAction::Left => "look a little to your left",
        GazeAction::Right => "look a little to your right",
        GazeAction::FarLeft => "look far to your left",
        GazeAction::FarRight => "look far to your right",
        GazeAction::Wide => "open your eyes wide",
        GazeAction::Squint => "squint",
        GazeAction::Raise => "raise your eyebrows",
    }
}

/// Walks the user through every action (or the one to redo), then saves the profile.
pub fn run(a: CalibrateArgs) -> Result<ExitCode, CliError> {
    let dir = a
        .profiles
        .clone()
        .unwrap_or_else(|| gazerace::files::DataDir::for_user().profiles);
    let path = Profile::path_for(&dir, &a.user);
    let redo = match &a.redo {
        Some(name) => Some(
            GazeAction::ALL
                .into_iter()
                .find(|x| x.name() == name)
                .ok_or_else(|| CliError::Usage(format!("unknown action `{name}`")))?,
        ),
        None => None,
    };
    let existing = match redo {
        Some(_) => Some(Profile::load(&path)?),
        None => None,
    };
    let mut source = open_source(&a.source)?;
    eprintln!("source: {}", source.describe());
    let mut tracker = open_tracker(a.source.engine, false)?;
    let mut cal = Calibration::of(redo, a.settle, a.frames_per_action);
    let mut shown = None;
    let mut no_face = 0usize;
    loop {
        let Some(item) = source.next_frame() else {
            return Err(CliError::CalibrationIncomplete);
        };
        let tf = item?;
        let (face, _) = tracker.process(&tf.frame)?;
        let f = face.as_ref().map(Features::of);
        if f.is_none() {
            no_face += 1;
            if no_face % 30 == 1 {
                eprintln!(
                    "  no face in view: sit about 50 cm from the camera, face lit from the front"
                );
            }
        }
        match cal.feed(tf.t_s, f.as_ref()) {
            CalibrationStep::Settle { action, .. } | CalibrationStep::Capture { action, .. }
                if shown != Some(action) =>
            {
                shown = Some(action);
                println!(
                    "{:>9}: {} ({:.1} s to settle, then hold)",
                    action.name(),
                    hint(action),
                    a.settle
                );
            }
            CalibrationStep::Done => break,
            _ => {}
        }
    }
    let fresh = cal.profile(&a.user).expect("done");
    let profile = match existing {
        Some(mut p) => {
            for s in fresh.actions {
                p.redo(s);
            }
            p
        }
        None => fresh,
    };
    println!(
        "\naction means ({}):",
        Features::CLASSIFIER_NAMES.join(", ")
    );
    for s in &profile.actions {
        println!("  {:9} {:?} ± {:?}", s.action.name(), s.mean, s.sd);
    }
    let conf = profile.confusable();
    if conf.is_empty() {
        println!("every pair of actions separates well");
    }
    for c in &conf {
        println!(
            "  {} and {} are hard to tell apart ({:.1} sd): redo one with --redo {}",
            c.pair.0.name(),
            c.pair.1.name(),
            c.separation,
            c.pair.1.name()
        );
    }
    profile.save(&path)?;
    println!("profile saved: {}", path.display());
    Ok(ExitCode::SUCCESS)
}
