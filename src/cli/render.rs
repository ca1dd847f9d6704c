//! `gazerace render`: one frame off-screen, written as PNG.

use super::CliError;
use super::common::{load_airframe, load_replay, parse_size};
use clap::Args;
use gazerace::airframe::Airframe;
use gazerace::pilot::ReplayPilot;
use gazerace::render::{CameraKind, CameraSettings, Shooter, save_png};
use gazerace::run::RunConfig;
use gazerace::run::film::{Film, film, start_moment};
use gazerace::scene::Moment;
use gazerace::track::Track;
use glam::{UVec2, Vec3};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The arguments of `render`.
#[derive(Args)]
pub struct RenderArgs {
    /// The track file.
    #[arg(long, default_value = "tracks/gazerace.ron")]
    track: PathBuf,
    /// fpv | chase | top.
    #[arg(long, default_value = "fpv")]
    camera: CameraKind,
    /// Drone hovering at x,y,z (m) with an optional heading in degrees: x,y,z[,heading].
    #[arg(long, conflicts_with = "replay")]
    pose: Option<String>,
    /// A replay file: the frame shows that run at `--at` seconds, with its trail.
    #[arg(long)]
    replay: Option<PathBuf>,
    /// Sim time of the frame in the replay, s (default: the end of the run).
    #[arg(long, requires = "replay")]
    at: Option<f64>,
    /// A second replay drawn as a ghost trajectory.
    #[arg(long)]
    ghost: Option<PathBuf>,
    /// Image size, WIDTHxHEIGHT px.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    size: UVec2,
    /// MSAA samples, 1 or 4 (default: 4 where the adapter allows).
    #[arg(long)]
    msaa: Option<u32>,
    /// FPV camera up-tilt, degrees.
    #[arg(long, default_value_t = CameraSettings::default().fpv_uptilt_deg)]
    uptilt: f32,
    /// FPV horizontal field of view, degrees.
    #[arg(long, default_value_t = CameraSettings::default().fpv_fov_deg)]
    fov: f32,
    /// Airframe file (default: the built-in Iris).
    #[arg(long)]
    airframe: Option<PathBuf>,
    /// Output PNG.
    #[arg(long)]
    out: PathBuf,
}

/// Renders the frame asked for and writes it as PNG.
pub fn run(args: RenderArgs) -> Result<ExitCode, CliError> {
    let airframe = load_airframe(args.airframe.as_deref())?;
    let track = Track::load(&args.track, airframe.span_m())?;
    let (moment, trail) = match (&args.replay, &args.pose) {
        (Some(path), _) => {
            let f = film_replay(path, &track, &airframe, args.at)?;
            let m = f.moments.last().cloned().ok_or(CliError::EmptyReplay)?;
            (m, f.trail)
        }
        (None, Some(pose)) => {
            let (p, heading) = parse_pose(pose)?;
            (
                Moment::hovering(&start_moment(&track, &airframe), &track, p, heading),
                Vec::new(),
            )
        }
        (None, None) => (start_moment(&track, &airframe), Vec::new()),
    };
    let ghost = match &args.ghost {
        Some(path) => film_replay(path, &track, &airframe, None)?.trail,
        None => Vec::new(),
    };
    let mut shooter = Shooter::new(&track, &airframe, args.size, args.msaa)?;
    let settings = CameraSettings {
        fpv_uptilt_deg: args.uptilt,
        fpv_fov_deg: args.fov,
        ..CameraSettings::default()
    };
    let camera = shooter.camera(args.camera, &settings, &moment);
    let image = shooter
        .shoot(&camera, &moment, &trail, &ghost, true)?
        .expect("readback was asked for");
    save_png(&args.out, image)?;
    println!(
        "{}: {}×{} {:?} view at t = {:.2} s on {}",
        args.out.display(),
        args.size.x,
        args.size.y,
        args.camera,
        moment.t_s,
        shooter.describe()
    );
    Ok(ExitCode::SUCCESS)
}

fn parse_pose(s: &str) -> Result<(Vec3, f32), CliError> {
    let v: Vec<f32> = s
        .split(',')
        .map(|x| x.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|e| CliError::Usage(format!("pose `{s}`: {e}")))?;
    match v.as_slice() {
        [x, y, z] => Ok((Vec3::new(*x, *y, *z), 0.0)),
        [x, y, z, h] => Ok((Vec3::new(*x, *y, *z), *h)),
        _ => Err(CliError::Usage(format!(
            "pose `{s}`: expected x,y,z or x,y,z,heading_deg"
        ))),
    }
}

/// Films a replay up to `until_s` (the whole run when `None`), checking it belongs to `track`.
fn film_replay(
    path: &Path,
    track: &Track,
    airframe: &Airframe,
    until_s: Option<f64>,
) -> Result<Film, CliError> {
    let r = load_replay(path, track, airframe)?;
    let cfg = RunConfig::of_replay(&r);
    let mut pilot = ReplayPilot::new(&r);
    Ok(film(track, airframe, &mut pilot, cfg, u64::MAX, until_s))
}
