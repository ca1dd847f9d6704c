//! `gazerace calibrate`: a user's eye actions, calibrated in the terminal.

use super::CliError;
use super::gaze_source::{GazeSourceArgs, open_source, open_tracker, user_tuning};
use clap::Args;
use gazerace::control::GazeAction;
use gazerace::gaze::{
    Calibration, Features, GazePipeline, Profile, SetupHint, instruction, mean_brightness,
    setup_hints,
};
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
    /// Seconds to get into each action before capture (default: the settings' tuning, 2 s
    /// unless changed there).
    #[arg(long)]
    settle: Option<f64>,
    /// Frames captured per action (default: the settings' tuning, 30 unless changed there).
    #[arg(long)]
    frames_per_action: Option<usize>,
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
    let tuning = user_tuning();
    let mut cal_tuning = tuning.calibration;
    cal_tuning.settle_s = a.settle.unwrap_or(cal_tuning.settle_s);
    cal_tuning.frames_per_action = a.frames_per_action.unwrap_or(cal_tuning.frames_per_action);
    let mut source = open_source(&a.source)?;
    eprintln!("source: {}", source.describe());
    // No profile: the pipeline measures features, and the calibration takes them, on the
    // landmark models of the profile whose actions are redone, else on the engine's best.
    let mut pipe = GazePipeline::new(open_tracker(a.source.engine, false)?, None, &tuning)?;
    pipe.use_landmarks(existing.as_ref().map(|p| p.landmarks))?;
    let mut cal = Calibration::of(redo, cal_tuning).against(&tuning.classifier, existing.as_ref());
    if let Some(action) = cal.step(0.0).action() {
        source.prompt(action);
    }
    let mut shown = None;
    let mut hinted = Vec::new();
    let mut no_face = 0usize;
    loop {
        let Some(item) = source.next_frame() else {
            return Err(CliError::CalibrationIncomplete);
        };
        let tf = item?;
        let s = pipe.process(&tf)?;
        let f = s.features;
        if f.is_none() {
            no_face += 1;
            if no_face % 30 == 1 {
                eprintln!(
                    "  no face in view: sit about 50 cm from the camera, face lit from the front"
                );
            }
        }
        // The other set-up hints, when they change.
        let brightness = mean_brightness(&tf.frame.data, 3);
        let hints: Vec<SetupHint> = setup_hints(f.as_ref(), Some(brightness))
            .into_iter()
            .filter(|h| *h != SetupHint::NoFace)
            .collect();
        if hints != hinted {
            for h in &hints {
                eprintln!("  {h}");
            }
            hinted = hints;
        }
        let skipped = cal.skipped();
        let step = cal.feed(s.t_s, f.as_ref());
        if cal.skipped() > skipped && skipped % 30 == 0 {
            eprintln!(
                "  frames of other landmark models than the calibration's are skipped \
                 ({} so far): a recorded stream of another engine?",
                cal.skipped()
            );
        }
        let Some(action) = step.action() else {
            break;
        };
        source.prompt(action); // a virtual pilot does what it is asked
        if shown != Some(action) {
            shown = Some(action);
            println!(
                "{:>9}: {} ({:.1} s to settle, then hold)",
                action.name(),
                instruction(action),
                cal_tuning.settle_s
            );
        }
    }
    let fresh = cal.profile(&a.user).expect("done");
    let profile = match existing {
        Some(mut p) => {
            p.merge(fresh);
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
    if profile.has_eye_view() {
        println!("eye view (the iris against the iris model's own corners): calibrated");
    } else {
        println!(
            "eye view: not calibrated (the iris model gave no eye contour on some frame, or a \
             redo of a profile without it): every action is read in the face-mesh view"
        );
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
    // A profile that cannot fly (e.g. every frame the same) is not saved.
    if let Err(why) = profile.check() {
        return Err(CliError::Usage(format!(
            "calibration not saved ({}): {why}",
            path.display()
        )));
    }
    profile.save(&path)?;
    println!("profile saved: {}", path.display());
    Ok(ExitCode::SUCCESS)
}
