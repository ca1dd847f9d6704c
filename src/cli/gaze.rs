//! `gazerace gaze`: the gaze pipeline on a camera or image files.

use super::CliError;
use super::common::write_json;
use super::gaze_source::{GazeSourceArgs, open_source, open_tracker, user_tuning};
use clap::Args;
use gazerace::gaze::{GazePipeline, GazeSample, Profile, overlay};
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `gaze`.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct GazeArgs {
    /// `eval`: measure the pipeline on virtual pilots instead.
    #[command(subcommand)]
    command: Option<GazeCmd>,
    #[command(flatten)]
    source: GazeSourceArgs,
    /// A calibration profile: with it, actions are read.
    #[arg(long)]
    profile: Option<PathBuf>,
    /// Write the last frame with landmarks, iris and ratio gauges drawn on it.
    #[arg(long)]
    overlay: Option<PathBuf>,
    /// Write every frame's landmarks summary, features, raw reading, action and times as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Stop after this many frames (default: all files, or until Ctrl-C for a camera).
    #[arg(long)]
    frames: Option<usize>,
    /// List the cameras and exit.
    #[arg(long)]
    list_cameras: bool,
    /// Run the iris model on both eyes (the actions need only the right one).
    #[arg(long)]
    both_eyes: bool,
}

/// What `gaze` can do besides reading a source.
#[derive(clap::Subcommand)]
pub enum GazeCmd {
    /// Measure the pipeline on virtual pilots: a virtual calibration, then a labelled test set;
    /// confusion matrices, recall, precision and false raises, raw and filtered.
    Eval(super::gaze_eval::EvalArgs),
}

/// Lists the cameras, or runs the pipeline and prints a line per frame.
pub fn run(a: GazeArgs) -> Result<ExitCode, CliError> {
    if let Some(GazeCmd::Eval(e)) = a.command {
        return super::gaze_eval::run(e);
    }
    if a.list_cameras {
        let cams = gazerace::gaze::source::list_cameras()?;
        if cams.is_empty() {
            println!("no cameras found");
        }
        for (i, name) in cams {
            println!("{i}: {name}");
        }
        return Ok(ExitCode::SUCCESS);
    }
    let profile = match &a.profile {
        Some(p) => Some(Profile::load(p)?),
        None => None,
    };
    if let Some(p) = &a.source.input
        && p.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"))
    {
        eprintln!(
            "{}: a recorded sample stream holds features, not images: `gaze --input` reads \
             images (a file or a folder); replay a stream with `gazerace play --input eye \
             --gaze-input {}`",
            p.display(),
            p.display()
        );
        return Ok(ExitCode::FAILURE);
    }
    let mut source = open_source(&a.source)?;
    eprintln!("source: {}", source.describe());
    let tracker = open_tracker(a.source.engine, a.both_eyes)?;
    let mut pipe = GazePipeline::new(tracker, profile, &user_tuning())?;
    let classified = pipe.classifier().is_some();
    let mut records = Vec::new();
    let mut last = None;
    let mut n = 0;
    // Frames of the input that could not be decoded (a camera's are retried, not counted).
    let mut unreadable = 0usize;
    while a.frames.is_none_or(|max| n < max) {
        let Some(item) = source.next_frame() else {
            break;
        };
        let tf = match item {
            Ok(f) => f,
            Err(e) => {
                eprintln!("{e}: holding");
                unreadable += 1;
                continue;
            }
        };
        let s = pipe.process(&tf)?;
        n += 1;
        println!("{}", line(&s, classified));
        if a.json.is_some() {
            records.push(record(&s, classified));
        }
        last = Some((tf.frame, s));
    }
    if let Some(path) = &a.json {
        write_json(path, &records)?;
    }
    if let (Some(path), Some((mut frame, s))) = (&a.overlay, last) {
        overlay::draw(&mut frame, s.face.as_ref(), s.features.as_ref());
        let img = image::RgbImage::from_raw(frame.width, frame.height, frame.data)
            .ok_or(CliError::BadFrame)?;
        img.save(path).map_err(|source| CliError::Image {
            path: path.clone(),
            source,
        })?;
        eprintln!("overlay written to {}", path.display());
    }
    // An input file that could not be used is a failure (a face not found on a good image is
    // not: that is a reading).
    if a.source.input.is_some() && unreadable > 0 {
        eprintln!("{unreadable} input frame(s) could not be read ({n} read)");
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}

/// The line printed for a frame: time, action (with a profile), features, stage times.
fn line(s: &GazeSample, classified: bool) -> String {
    let action = match (classified, s.action) {
        (false, _) => "-        ".into(),
        (true, Some(act)) => format!("{:9}", act.name()),
        (true, None) => "no face  ".into(),
    };
    let feat = match &s.features {
        Some(f) => format!(
            "R_h {:.3} R_v {:.3} h {:+.3} v {:+.3} open {:.3} brow {:.3} yaw {:+.0}° pitch {:+.0}°",
            f.r_horizontal,
            f.r_vertical,
            f.horizontal,
            f.vertical,
            f.openness,
            f.brow,
            f.head_yaw.to_degrees(),
            f.head_pitch.to_degrees()
        ),
        None => "no face".into(),
    };
    let t = &s.times;
    let opt = |v: Option<f64>| v.map(|x| format!("{x:.2}")).unwrap_or_else(|| "-".into());
    format!(
        "t {:7.3} s  {action} {feat}  | detect {} landmarks {} iris {} classify {:.2} total {:.2} ms",
        s.t_s,
        opt(t.detect_ms),
        opt(t.landmarks_ms),
        opt(t.iris_ms),
        s.classify_ms,
        t.total_ms
    )
}

/// A frame's JSON record, as `gaze --json` writes it (such a file is a sample stream that
/// `play --gaze-input` replays; `gaze --input` reads only images): the face,
/// features, the filtered action, the raw reading beside it (`raw`: nearest action, distance in
/// standard deviations, confidence, why it was rejected; `null` without a profile, a face or
/// open eyes), whether the eyes were closed, and the times.
fn record(s: &GazeSample, classified: bool) -> serde_json::Value {
    serde_json::json!({
        "t_s": s.t_s,
        "face": s.face.as_ref().map(|f| serde_json::json!({
            "presence": f.presence,
            "right_iris_px": f.right_eye.iris_center.to_array(),
            "left_iris_px": f.left_eye.as_ref().map(|e| e.iris_center.to_array()),
            "landmarks_px": f.landmarks.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
        })),
        "features": s.features,
        "action": s.action.map(|x| x.name()),
        "raw": s.raw.map(|r| serde_json::json!({
            "action": r.action.name(),
            "distance": r.distance,
            "confidence": r.confidence,
            "rejected": r.rejected.map(|x| x.name()),
        })),
        "eyes_closed": classified.then_some(s.eyes_closed),
        "times_ms": s.times,
        "classify_ms": s.classify_ms,
    })
}
