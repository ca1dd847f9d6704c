//! The `gazerace` command line: track checks, off-screen pictures and the headless bench.

use clap::{Args, Parser, Subcommand};
use gazerace::airframe::Airframe;
use gazerace::bench::{PilotSpec, render_table, render_throughput, run_batch, table, write_frames};
use gazerace::control::FlightMode;
use gazerace::pilot::{GazeBotParams, ReplayPilot, StickBotParams};
use gazerace::race::{Replay, write_trajectory_csv};
use gazerace::render::{CameraKind, CameraSettings, Moment, Shooter, film, save_png};
use gazerace::run::RunConfig;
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
}

#[derive(Args, Default)]
struct PlayArgs {
    /// A track to race (it is added to the menu's list of `tracks/*.ron`).
    #[arg(long)]
    track: Option<PathBuf>,
    /// Skip the menu and race with: keyboard | gamepad | stick-bot | gaze-bot.
    #[arg(long)]
    input: Option<gazerace::settings::InputKind>,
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
    #[arg(long, required_unless_present = "render")]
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
}

fn main() -> ExitCode {
    give_mesa_a_runtime_dir();
    let cli = Cli::parse();
    let result = match cli.command.unwrap_or(Cmd::Play(PlayArgs {
        time_scale: 1.0,
        seed: 1,
        ..PlayArgs::default()
    })) {
        Cmd::Play(args) => play(args),
        Cmd::Track {
            command: TrackCmd::Check { file, airframe },
        } => track_check(&file, airframe.as_deref()),
        Cmd::Bench(args) => bench(args),
        Cmd::Render(args) => render(args),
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
    let mut specs = Vec::new();
    for p in &args.pilot {
        specs.push(match p.as_str() {
            "gaze-bot" => PilotSpec::GazeBot(GazeBotParams {
                misclassification_rate: args.misclassification,
                ..Default::default()
            }),
            "stick-bot" => PilotSpec::StickBot(StickBotParams::default()),
            other => match other.strip_prefix("replay:") {
                Some(f) => {
                    let r = Replay::load(Path::new(f)).map_err(|e| e.to_string())?;
                    if r.track_hash != format!("{:016x}", track.content_hash()) {
                        return Err(format!(
                            "{f}: this replay was recorded on another track (\"{}\")",
                            r.track_name
                        ));
                    }
                    PilotSpec::Replay(Box::new(r))
                }
                None => {
                    return Err(format!(
                        "unknown pilot \"{other}\" (gaze-bot | stick-bot | replay:FILE)"
                    ));
                }
            },
        });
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
        let seeds: Vec<u64> = match spec {
            PilotSpec::Replay(r) => {
                cfg.sim.physics_rate_hz = r.physics_rate_hz;
                cfg.sim.flight_mode = r.flight_mode;
                cfg.laps = r.laps;
                vec![r.seed]
            }
            _ => (1..=args.seeds).collect(),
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
        if let PilotSpec::Replay(r) = spec {
            let same = runs
                .first()
                .map(|x| x.trajectory_hash == r.trajectory_hash)
                .unwrap_or(false);
            println!(
                "replay: trajectory hash {} (recorded {}): {}",
                runs.first()
                    .map(|x| x.trajectory_hash.as_str())
                    .unwrap_or("-"),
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
) -> Result<gazerace::render::Film, String> {
    let r = Replay::load(path).map_err(|e| e.to_string())?;
    if r.track_hash != format!("{:016x}", track.content_hash()) {
        return Err(format!(
            "{}: this replay was recorded on another track (\"{}\")",
            path.display(),
            r.track_name
        ));
    }
    let cfg = RunConfig {
        sim: SimConfig {
            physics_rate_hz: r.physics_rate_hz,
            flight_mode: r.flight_mode,
            seed: r.seed,
        },
        laps: r.laps,
        ..RunConfig::default()
    };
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
            (Moment::hovering(&track, &airframe, p, heading), Vec::new())
        }
        (None, None) => (Moment::at_start(&track, &airframe), Vec::new()),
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
