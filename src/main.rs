//! The `gazerace` command line: track checks, off-screen pictures and the headless bench.

use clap::{Args, Parser, Subcommand};
use gazerace::airframe::Airframe;
use gazerace::bench::{render_table, render_throughput, run_batch, table, write_frames};
use gazerace::control::FlightMode;
use gazerace::pilot::{BotParams, GazeBotParams, PilotKind, PilotRecipe, ReplayPilot};
use gazerace::race::{Replay, write_trajectory_csv};
use gazerace::render::{CameraKind, CameraSettings, Shooter, save_png};
use gazerace::run::RunConfig;
use gazerace::run::film::{Film, film, start_moment};
use gazerace::scene::Moment;
use gazerace::sim::SimConfig;
use gazerace::track::{PathOptions, Track, shortest_path};
use glam::{UVec2, Vec3};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "gazerace",
    version,
    about = "GazeRace: an eye-controlled drone-racing simulator"
)]
struct Cli {
    /// With no command, the game opens (`play`).
    #[command(subcommand)]
    command: Option<Cmd>,
}

#[derive(Subcommand)]
enum Cmd {
    /// Open the game window: menu, races, replays. With --input it starts racing at once.
    Play(PlayArgs),
    /// Track files: check them.
    Track {
        #[command(subcommand)]
        command: TrackCmd,
    },
    /// Fly laps headless with simulated pilots and print the metrics.
    Bench(BenchArgs),
    /// Render one frame off-screen (no display or GPU needed) and write it as PNG.
    Render(RenderArgs),
    /// Run the gaze pipeline on a camera or image files: the live action and per-stage times.
    Gaze(GazeArgs),
    /// Calibrate a user's eye actions in the terminal (the paper's Algorithm 1).
    Calibrate(CalibrateArgs),
    /// Studies: simulate one with bots, or report on one.
    Study {
        #[command(subcommand)]
        command: StudyCmd,
    },
}

#[derive(Subcommand)]
enum StudyCmd {
    /// Run a whole study with bots as participants (gaze bot = eye, stick bot = remote
    /// controller) into DIR, then write its report into DIR/report.
    Simulate {
        /// Participants.
        #[arg(long, default_value_t = 10)]
        participants: usize,
        /// The study folder to create.
        #[arg(long)]
        out: PathBuf,
        /// Flights per interface.
        #[arg(long, default_value_t = 5)]
        flights: usize,
        /// Best flights kept.
        #[arg(long, default_value_t = 3)]
        keep: usize,
        /// The track.
        #[arg(long, default_value = "tracks/gazerace.ron")]
        track: PathBuf,
        /// Seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Tables, figures, CSV and a Markdown summary of a study folder.
    Report {
        /// The study folder.
        dir: PathBuf,
        /// Where to write (default: DIR/report).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

#[derive(Args)]
struct GazeSourceArgs {
    /// Camera index (see --list-cameras).
    #[arg(long, conflicts_with = "input")]
    camera: Option<u32>,
    /// An image, or a folder of images (played at --fps), instead of a camera.
    #[arg(long)]
    input: Option<PathBuf>,
    /// Frame rate of file input, or the rate asked of the camera, frames/s.
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// Camera resolution, WIDTHxHEIGHT.
    #[arg(long, default_value = "640x480", value_parser = parse_size)]
    resolution: UVec2,
    /// Inference engine: auto | ort | tract.
    #[arg(long, default_value = "auto")]
    engine: gazerace::gaze::EngineChoice,
}

#[derive(Args)]
struct GazeArgs {
    #[command(flatten)]
    source: GazeSourceArgs,
    /// A calibration profile: with it, actions are read.
    #[arg(long)]
    profile: Option<PathBuf>,
    /// Write the last frame with landmarks, iris and ratio gauges drawn on it.
    #[arg(long)]
    overlay: Option<PathBuf>,
    /// Write every frame's landmarks summary, features, action and times as JSON.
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

#[derive(Args)]
struct CalibrateArgs {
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

#[derive(Parser)]
struct PlayArgs {
    /// A track to race (it is added to the menu's list of `tracks/*.ron`).
    #[arg(long)]
    track: Option<PathBuf>,
    /// Skip the menu and race with: keyboard | gamepad | stick-bot | gaze-bot.
    #[arg(long)]
    input: Option<PilotKind>,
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
    /// position-hold | angle.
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
    /// Eye input from files instead of the webcam: an image, a folder of images, or a sample
    /// stream recorded with `gazerace gaze --json` (.json).
    #[arg(long)]
    gaze_input: Option<PathBuf>,
    /// Webcam index for eye input.
    #[arg(long, default_value_t = 0)]
    camera_index: u32,
    /// Calibration profile for eye input (default: the pilot's, in the data folder).
    #[arg(long)]
    profile: Option<PathBuf>,
    /// Inference engine for eye input: auto | ort | tract.
    #[arg(long, default_value = "auto")]
    engine: gazerace::gaze::EngineChoice,
    /// Open the eye calibration screen first.
    #[arg(long)]
    calibrate: bool,
    /// Run a study in this folder (created if new) for --participant.
    #[arg(long, requires = "participant")]
    study: Option<PathBuf>,
    /// The participant's id in the study, e.g. P03 (new ones are counterbalanced by arrival).
    #[arg(long, requires = "study")]
    participant: Option<String>,
}

#[derive(Args)]
struct RenderArgs {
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

fn parse_size(s: &str) -> Result<UVec2, String> {
    let (w, h) = s
        .split_once(['x', 'X', '×'])
        .ok_or_else(|| format!("size `{s}`: expected WIDTHxHEIGHT, e.g. 640x480"))?;
    let n = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|e| format!("size `{s}`: {e}"))
    };
    Ok(UVec2::new(n(w)?, n(h)?))
}

#[derive(Subcommand)]
enum TrackCmd {
    /// Parse and check a track; print its shortest flyable path. Exit 1 on any error.
    Check {
        /// The track file (.ron).
        file: PathBuf,
        /// Airframe file (default: the built-in Iris).
        #[arg(long)]
        airframe: Option<PathBuf>,
    },
}

#[derive(Args)]
struct BenchArgs {
    /// The track file.
    #[arg(long, default_value = "tracks/gazerace.ron")]
    track: PathBuf,
    /// gaze-bot | stick-bot | replay:FILE (repeat for several pilots).
    #[arg(long, required_unless_present_any = ["render", "gaze"])]
    pilot: Vec<String>,
    /// Laps per run.
    #[arg(long, default_value_t = 1)]
    laps: u32,
    /// Number of seeds (runs per pilot), seeds 1..=K.
    #[arg(long, default_value_t = 1)]
    seeds: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Write per-run results as JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Write each run's trajectory CSV and replay file into this directory.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Airframe file (default: the built-in Iris).
    #[arg(long)]
    airframe: Option<PathBuf>,
    /// position-hold | angle.
    #[arg(long, default_value = "position-hold")]
    mode: FlightMode,
    /// Physics rate, Hz (≥ 400).
    #[arg(long, default_value_t = gazerace::sim::DEFAULT_PHYSICS_RATE_HZ)]
    rate: u32,
    /// Gaze bot: probability that an action is misrecognised.
    #[arg(long, default_value_t = GazeBotParams::default().misclassification_rate)]
    misclassification: f32,
    /// Write FPV frames (PNG) along each run into this directory, one folder per run.
    #[arg(long)]
    frames: Option<PathBuf>,
    /// With --frames: one frame every N trajectory samples (50 Hz), i.e. N = 10 gives 5 frames
    /// per simulated second.
    #[arg(long, default_value_t = 10, requires = "frames")]
    every: u32,
    /// Frame size for --frames (default 640x480), WIDTHxHEIGHT px; with --render, one more
    /// size to measure (e.g. 1920x1080 on a real GPU).
    #[arg(long, value_parser = parse_size)]
    size: Option<UVec2>,
    /// Measure off-screen render throughput (FPV, 640×480 and 1280×720, with and without
    /// readback) instead of, or after, the flights.
    #[arg(long)]
    render: bool,
    /// MSAA samples for rendering, 1 or 4 (default: 4 where the adapter allows).
    #[arg(long)]
    msaa: Option<u32>,
    /// Measure the gaze pipeline (per stage median and p95 ms, frames/s) on every engine
    /// available, on --gaze-input (default: the test face, tracked over 200 frames).
    #[arg(long)]
    gaze: bool,
    /// Images for --gaze.
    #[arg(long)]
    gaze_input: Option<PathBuf>,
}

fn main() -> ExitCode {
    give_mesa_a_runtime_dir();
    let cli = Cli::parse();
    let result = match cli
        .command
        .unwrap_or_else(|| Cmd::Play(PlayArgs::parse_from(["play"])))
    {
        Cmd::Play(args) => play(args),
        Cmd::Track {
            command: TrackCmd::Check { file, airframe },
        } => track_check(&file, airframe.as_deref()),
        Cmd::Bench(args) => bench(args),
        Cmd::Render(args) => render(args),
        Cmd::Gaze(args) => gaze(args),
        Cmd::Calibrate(args) => calibrate(args),
        Cmd::Study { command } => study(command),
    };
    match result {
        Ok(code) => code,
        Err(msg) => {
            eprintln!("{msg}");
            ExitCode::FAILURE
        }
    }
}

/// Mesa's software drivers print "XDG_RUNTIME_DIR is invalid" on every start when it is unset
/// (headless machines, CI). Point it at a private directory under the temp dir instead.
fn give_mesa_a_runtime_dir() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return;
    }
    let user = std::env::var("USER").unwrap_or_else(|_| "user".into());
    let dir = std::env::temp_dir().join(format!("gazerace-runtime-{user}"));
    #[cfg(unix)]
    let made = {
        use std::os::unix::fs::{DirBuilderExt, PermissionsExt};
        let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
        // Only a directory private to this user will do (Mesa checks the same).
        std::fs::metadata(&dir).is_ok_and(|m| m.is_dir() && m.permissions().mode() & 0o077 == 0)
    };
    #[cfg(not(unix))]
    let made = false;
    if made {
        // SAFETY: called first thing in `main`, before any other thread exists.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
    }
}

fn load_airframe(path: Option<&Path>) -> Result<Airframe, String> {
    match path {
        Some(p) => Airframe::load(p).map_err(|e| e.to_string()),
        None => Ok(Airframe::default_iris()),
    }
}

fn track_check(file: &Path, airframe: Option<&Path>) -> Result<ExitCode, String> {
    let a = load_airframe(airframe)?;
    let t = Track::load(file, a.span_m()).map_err(|e| e.to_string())?;
    let sp = shortest_path(
        &t,
        PathOptions {
            airframe_radius_m: a.span_m() / 2.0,
        },
    );
    println!(
        "{}: ok: \"{}\", {} gates, {} passes in the order",
        file.display(),
        t.name,
        t.gates.len(),
        t.order.len()
    );
    println!(
        "shortest flyable path: {:.2} m from the start (one more lap: {:.2} m)",
        sp.length_m, sp.loop_length_m
    );
    Ok(ExitCode::SUCCESS)
}

fn bench(args: BenchArgs) -> Result<ExitCode, String> {
    let airframe = load_airframe(args.airframe.as_deref())?;
    let track = Track::load(&args.track, airframe.span_m()).map_err(|e| e.to_string())?;
    let threads = args.threads.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    let bots = BotParams {
        gaze: GazeBotParams {
            misclassification_rate: args.misclassification,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut specs = Vec::new();
    for p in &args.pilot {
        let kind: PilotKind = p.parse().map_err(|e| format!("{e}"))?;
        let recipe = PilotRecipe::new(&kind, &bots).map_err(|e| e.to_string())?;
        if let (Some(r), PilotKind::Replay(f)) = (recipe.replay(), &kind) {
            r.check_flyable_on(&track, &airframe)
                .map_err(|e| format!("{}: {e}", f.display()))?;
        }
        specs.push(recipe);
    }
    if let Some(dir) = &args.csv {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let mut all = Vec::new();
    let mut code = ExitCode::SUCCESS;
    let mut shooter: Option<Shooter> = None;
    for spec in &specs {
        let mut cfg = RunConfig {
            sim: SimConfig {
                physics_rate_hz: args.rate,
                flight_mode: args.mode,
                seed: 0,
            },
            laps: args.laps,
            ..RunConfig::default()
        };
        let seeds: Vec<u64> = match spec.replay() {
            Some(r) => {
                cfg = RunConfig::of_replay(r);
                vec![r.seed]
            }
            None => (1..=args.seeds).collect(),
        };
        let t0 = std::time::Instant::now();
        let runs = run_batch(&track, &airframe, spec, cfg, &seeds, threads, true);
        let wall = t0.elapsed().as_secs_f64();
        println!("{}", table(&spec.name(), &runs));
        let sim: f64 = runs.iter().map(|r| r.sim_seconds).sum();
        println!(
            "batch: {} runs on {threads} threads in {wall:.2} s wall: {:.0}× real time overall\n",
            runs.len(),
            sim / wall
        );
        if let Some(r) = spec.replay() {
            let same = runs
                .first()
                .map(|x| x.trajectory_hash == r.trajectory_hash)
                .unwrap_or(false);
            println!(
                "replay: trajectory hash {} (recorded {}): {}",
                runs.first()
                    .map(|x| x.trajectory_hash.to_string())
                    .unwrap_or_else(|| "-".into()),
                r.trajectory_hash,
                if same { "identical" } else { "DIFFERENT" }
            );
            if !same {
                code = ExitCode::FAILURE;
            }
        }
        if let Some(dir) = &args.csv {
            for r in &runs {
                let stem = format!("{}-seed{}", spec.name().replace([':', '/'], "_"), r.seed);
                write_trajectory_csv(&dir.join(format!("{stem}.csv")), &r.outcome.trajectory)
                    .map_err(|e| e.to_string())?;
                if let Some(rep) = &r.outcome.replay {
                    rep.save(&dir.join(format!("{stem}.replay.json")))
                        .map_err(|e| e.to_string())?;
                }
            }
        }
        if let Some(dir) = &args.frames {
            let shooter = match &mut shooter {
                Some(s) => s,
                None => shooter.insert(
                    Shooter::new(
                        &track,
                        &airframe,
                        args.size.unwrap_or(UVec2::new(640, 480)),
                        args.msaa,
                    )
                    .map_err(|e| e.to_string())?,
                ),
            };
            for r in &runs {
                let stem = format!("{}-seed{}", spec.name().replace([':', '/'], "_"), r.seed);
                let mut pilot = spec.build(&track, &airframe, r.seed);
                let run_cfg = RunConfig {
                    sim: SimConfig {
                        seed: r.seed,
                        ..cfg.sim
                    },
                    ..cfg
                };
                let t0 = std::time::Instant::now();
                let n = write_frames(
                    shooter,
                    &track,
                    &airframe,
                    pilot.as_mut(),
                    run_cfg,
                    args.every,
                    &dir.join(&stem),
                )?;
                println!(
                    "frames: {n} FPV frames of {stem} in {} ({:.1} s)",
                    dir.join(&stem).display(),
                    t0.elapsed().as_secs_f64()
                );
            }
        }
        all.extend(runs);
    }
    let mut gaze_rows = Vec::new();
    if args.gaze {
        let input = args
            .gaze_input
            .clone()
            .unwrap_or_else(|| PathBuf::from("tests/data/astronaut.png"));
        gaze_rows = gazerace::bench::gaze_bench(&input, 200).map_err(|e| e.to_string())?;
        println!("{}", gazerace::bench::gaze_table(&gaze_rows));
    }
    let mut render_rows = Vec::new();
    if args.render {
        let mut sizes = vec![UVec2::new(640, 480), UVec2::new(1280, 720)];
        if let Some(extra) = args.size.filter(|s| !sizes.contains(s)) {
            sizes.push(extra);
        }
        render_rows = render_throughput(&track, &airframe, &sizes, args.msaa, 2.0)
            .map_err(|e| e.to_string())?;
        println!("{}", render_table(&render_rows));
    }
    if let Some(path) = &args.json {
        let doc = serde_json::json!({
            "track": track.name,
            "airframe": airframe.name,
            "physics_rate_hz": args.rate,
            "threads": threads,
            "runs": all,
            "render": render_rows,
            "gaze": gaze_rows,
        });
        let text = serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?;
        std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(code)
}

fn play(a: PlayArgs) -> Result<ExitCode, String> {
    if a.screenshot.is_some() && a.exit_after_laps.is_none() && a.exit_after_seconds.is_none() {
        return Err("--screenshot needs --exit-after-laps or --exit-after-seconds (the shot is the last frame)".into());
    }
    if !(a.time_scale > 0.0 && a.time_scale <= 100.0) {
        return Err(format!(
            "--time-scale {}: must be in (0, 100]",
            a.time_scale
        ));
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
        gaze_input: a.gaze_input,
        camera_index: a.camera_index,
        profile: a.profile,
        engine: a.engine,
        calibrate: a.calibrate,
        study: a.study.zip(a.participant),
        ..Default::default()
    };
    gazerace::game::play(opts).map_err(|e| e.to_string())?;
    Ok(ExitCode::SUCCESS)
}

fn parse_pose(s: &str) -> Result<(Vec3, f32), String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|x| x.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("pose `{s}`: {e}"))?;
    match v.as_slice() {
        [x, y, z] => Ok((Vec3::new(*x, *y, *z), 0.0)),
        [x, y, z, h] => Ok((Vec3::new(*x, *y, *z), *h)),
        _ => Err(format!("pose `{s}`: expected x,y,z or x,y,z,heading_deg")),
    }
}

/// Films a replay up to `until_s` (the whole run when `None`), checking it belongs to `track`.
fn film_replay(
    path: &Path,
    track: &Track,
    airframe: &Airframe,
    until_s: Option<f64>,
) -> Result<Film, String> {
    let r = Replay::load(path).map_err(|e| e.to_string())?;
    r.check_flyable_on(track, airframe)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let cfg = RunConfig::of_replay(&r);
    let mut pilot = ReplayPilot::new(&r);
    Ok(film(track, airframe, &mut pilot, cfg, u64::MAX, until_s))
}

fn render(args: RenderArgs) -> Result<ExitCode, String> {
    let airframe = load_airframe(args.airframe.as_deref())?;
    let track = Track::load(&args.track, airframe.span_m()).map_err(|e| e.to_string())?;
    let (moment, trail) = match (&args.replay, &args.pose) {
        (Some(path), _) => {
            let f = film_replay(path, &track, &airframe, args.at)?;
            let m = f.moments.last().cloned().ok_or("the replay has no steps")?;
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
    let mut shooter =
        Shooter::new(&track, &airframe, args.size, args.msaa).map_err(|e| e.to_string())?;
    let settings = CameraSettings {
        fpv_uptilt_deg: args.uptilt,
        fpv_fov_deg: args.fov,
        ..CameraSettings::default()
    };
    let camera = shooter.camera(args.camera, &settings, &moment);
    let image = shooter
        .shoot(&camera, &moment, &trail, &ghost, true)
        .map_err(|e| e.to_string())?
        .expect("readback was asked for");
    save_png(&args.out, image).map_err(|e| e.to_string())?;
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

fn open_source(a: &GazeSourceArgs) -> Result<Box<dyn gazerace::gaze::source::FrameSource>, String> {
    use gazerace::gaze::source::{CameraRequest, CameraSource, FileSource};
    match (&a.input, a.camera) {
        (Some(path), _) => Ok(Box::new(
            FileSource::open(path, a.fps, 1).map_err(|e| e.to_string())?,
        )),
        (None, camera) => {
            let req = CameraRequest {
                index: camera.unwrap_or(0),
                width: a.resolution.x,
                height: a.resolution.y,
                fps: a.fps.round().clamp(1.0, 240.0) as u32,
            };
            Ok(Box::new(
                CameraSource::open(req).map_err(|e| e.to_string())?,
            ))
        }
    }
}

fn open_tracker(
    choice: gazerace::gaze::EngineChoice,
    both_eyes: bool,
) -> Result<gazerace::gaze::FaceTracker, String> {
    let (engine, note) = gazerace::gaze::open_engine(choice, &gazerace::gaze::ModelSet::builtin())
        .map_err(|e| e.to_string())?;
    if let Some(n) = note {
        eprintln!("{n}");
    }
    eprintln!("engine: {}", engine.describe());
    Ok(gazerace::gaze::FaceTracker::new(engine).with_both_eyes(both_eyes))
}

fn gaze(a: GazeArgs) -> Result<ExitCode, String> {
    use gazerace::gaze::{Classifier, FilterConfig, Profile, overlay, pipeline::GazePipeline};
    if a.list_cameras {
        let cams = gazerace::gaze::source::list_cameras().map_err(|e| e.to_string())?;
        if cams.is_empty() {
            println!("no cameras found");
        }
        for (i, name) in cams {
            println!("{i}: {name}");
        }
        return Ok(ExitCode::SUCCESS);
    }
    let classifier = match &a.profile {
        Some(p) => Some(Classifier::new(
            Profile::load(p).map_err(|e| e.to_string())?,
        )),
        None => None,
    };
    let mut source = open_source(&a.source)?;
    eprintln!("source: {}", source.describe());
    let mut pipe = GazePipeline::new(
        open_tracker(a.source.engine, a.both_eyes)?,
        classifier,
        FilterConfig::default(),
    );
    let mut records = Vec::new();
    let mut last = None;
    let mut n = 0;
    while a.frames.is_none_or(|max| n < max) {
        let Some(item) = source.next_frame() else {
            break;
        };
        let tf = match item {
            Ok(f) => f,
            Err(e) => {
                eprintln!("{e}: holding");
                continue;
            }
        };
        let s = pipe.process(&tf.frame, tf.t_s).map_err(|e| e.to_string())?;
        n += 1;
        let action = match s.action {
            Some(fa) => match fa.action {
                Some(act) => format!("{:9}", act.name()),
                None => "no face  ".into(),
            },
            None => "-        ".into(),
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
        println!(
            "t {:7.3} s  {action} {feat}  | detect {} landmarks {} iris {} classify {:.2} total {:.2} ms",
            s.t_s,
            opt(t.detect_ms),
            opt(t.landmarks_ms),
            opt(t.iris_ms),
            s.classify_ms,
            t.total_ms
        );
        if a.json.is_some() {
            records.push(serde_json::json!({
                "t_s": s.t_s,
                "face": s.face.as_ref().map(|f| serde_json::json!({
                    "presence": f.presence,
                    "right_iris_px": f.right_eye.iris_center.to_array(),
                    "left_iris_px": f.left_eye.as_ref().map(|e| e.iris_center.to_array()),
                    "landmarks_px": f.landmarks.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
                })),
                "features": s.features,
                "action": s.action.and_then(|x| x.action).map(|x| x.name()),
                "times_ms": s.times,
                "classify_ms": s.classify_ms,
            }));
        }
        last = Some((tf.frame, s));
    }
    if let Some(path) = &a.json {
        let text = serde_json::to_string_pretty(&records).map_err(|e| e.to_string())?;
        std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    if let (Some(path), Some((mut frame, s))) = (&a.overlay, last) {
        overlay::draw(&mut frame, s.face.as_ref(), s.features.as_ref());
        let img =
            image::RgbImage::from_raw(frame.width, frame.height, frame.data).ok_or("bad frame")?;
        img.save(path)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        eprintln!("overlay written to {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn calibrate(a: CalibrateArgs) -> Result<ExitCode, String> {
    use gazerace::control::GazeAction;
    use gazerace::gaze::{Calibration, CalibrationStep, Features, Profile};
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
                .ok_or_else(|| format!("unknown action `{name}`"))?,
        ),
        None => None,
    };
    let existing = match redo {
        Some(_) => Some(Profile::load(&path).map_err(|e| e.to_string())?),
        None => None,
    };
    let mut source = open_source(&a.source)?;
    eprintln!("source: {}", source.describe());
    let mut tracker = open_tracker(a.source.engine, false)?;
    let mut cal = Calibration::of(redo, a.settle, a.frames_per_action);
    let hint = |x: GazeAction| match x {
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
    };
    let mut shown = None;
    let mut no_face = 0usize;
    loop {
        let Some(item) = source.next_frame() else {
            return Err("the input ended before the calibration was complete".into());
        };
        let tf = item.map_err(|e| e.to_string())?;
        let (face, _) = tracker.process(&tf.frame).map_err(|e| e.to_string())?;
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
    profile.save(&path).map_err(|e| e.to_string())?;
    println!("profile saved: {}", path.display());
    Ok(ExitCode::SUCCESS)
}

fn study(cmd: StudyCmd) -> Result<ExitCode, String> {
    use gazerace::study::{Study, StudyConfig, report, simulate};
    let (study, out) = match cmd {
        StudyCmd::Simulate {
            participants,
            out,
            flights,
            keep,
            track,
            seed,
            threads,
        } => {
            let cfg = StudyConfig {
                name: format!("Simulated GazeRace study ({participants} bot participants)"),
                track,
                flights_per_interface: flights.max(1),
                keep_best: keep.max(1).min(flights.max(1)),
                ..StudyConfig::default()
            };
            let threads = threads.unwrap_or_else(|| {
                std::thread::available_parallelism()
                    .map(|n| n.get())
                    .unwrap_or(1)
            });
            let t0 = std::time::Instant::now();
            let study =
                simulate(&out, cfg, participants, seed, threads).map_err(|e| e.to_string())?;
            eprintln!(
                "simulated {participants} participants in {:.1} s",
                t0.elapsed().as_secs_f64()
            );
            (study, out.join("report"))
        }
        StudyCmd::Report { dir, out } => {
            let study = Study::open(&dir).map_err(|e| e.to_string())?;
            (study, out.unwrap_or_else(|| dir.join("report")))
        }
    };
    let r = report(&study, &out).map_err(|e| e.to_string())?;
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap_or_default();
    println!("{md}");
    println!("{} files written to {}", r.files.len(), out.display());
    Ok(ExitCode::SUCCESS)
}
