//! `gazerace bench`: laps flown headless by simulated pilots, render and gaze throughput.

use super::CliError;
use super::common::{check_replay, load_airframe, parse_size, threads_or_all, write_json};
use super::gaze_source::{open_engine_saying, user_tuning};
use clap::{Args, Subcommand};
use gazerace::autopilot::AutopilotChoice;
use gazerace::bench::sweep::{self, Shard};
use gazerace::bench::{
    BenchPilot, Tally, eye_table, render_table, render_throughput, run_batch_each, write_frames,
};
use gazerace::control::{Confusion, FlightMode};
use gazerace::gaze::EngineChoice;
use gazerace::pilot::{BotParams, GazeBotParams, PilotKind, PilotRecipe};
use gazerace::plan::bot_problems;
use gazerace::race::write_trajectory_csv;
use gazerace::render::Shooter;
use gazerace::run::RunConfig;
use gazerace::sim::SimConfig;
use gazerace::track::Track;
use gazerace::virtual_pilot::eye_bot::EyeBotParams;
use glam::UVec2;
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `bench`.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct BenchArgs {
    /// `bench merge`: put the shards of a sweep back together.
    #[command(subcommand)]
    cmd: Option<BenchCmd>,
    /// The track file.
    #[arg(long, default_value = "tracks/gazerace.ron")]
    track: PathBuf,
    /// gaze-bot | stick-bot | eye-bot | replay:FILE (repeat for several pilots). The eye bot
    /// flies the gaze bot's decisions through a rendered face and the real gaze pipeline.
    #[arg(long, required_unless_present_any = ["render", "gaze", "sweep", "controller_steps"])]
    pilot: Vec<PilotKind>,
    /// Fly the grid of runs a sweep file describes (tracks × pilots × parameters × seeds)
    /// instead of --track/--pilot; write it with --json.
    #[arg(long, conflicts_with_all = [
        "pilot", "render", "gaze", "track", "seeds", "laps", "stuck_after_s",
        "misclassification", "confusion", "mode", "rate", "csv", "frames",
    ])]
    sweep: Option<PathBuf>,
    /// With --sweep: fly only shard K of N (1-based), a deterministic slice of the grid; `bench
    /// merge` puts the shards' JSON back together.
    #[arg(long, requires = "sweep", default_value = "1/1")]
    shard: Shard,
    /// Laps per run.
    #[arg(long, default_value_t = 1)]
    laps: u32,
    /// Number of seeds (runs per pilot), seeds 1..=K.
    #[arg(long, default_value_t = 1)]
    seeds: u64,
    /// End a run as `stuck` when it has come no closer to the next gate for this long, s
    /// (0: never; the run goes on to the 600 s limit).
    #[arg(long, default_value_t = 20.0)]
    stuck_after_s: f64,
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
    /// position-hold | angle | acro. The bots think in position hold; in angle and acro their
    /// commands are turned into that mode's sticks from the drone's state (`pilot::InMode`).
    #[arg(long, default_value = "position-hold")]
    mode: FlightMode,
    /// Acro rates of every axis as CENTER,MAX,EXPO (deg/s, deg/s, 0..1; Betaflight's actual
    /// rates; default 70,670,0).
    #[arg(long, value_parser = parse_axis_rates)]
    acro_rates: Option<gazerace::control::AxisRates>,
    /// Acro without air mode (zero throttle idles the motors and limits control).
    #[arg(long)]
    no_air_mode: bool,
    /// The flight controller: builtin (GazeRace's own, deterministic) | ardupilot |
    /// ardupilot:PATH (ArduPilot SITL's arducopter in lockstep with the sim, one process per
    /// run; without PATH: $ARDUPILOT_SITL, then `arducopter` on PATH).
    #[arg(long, default_value = "builtin", conflicts_with = "sweep")]
    autopilot: AutopilotChoice,
    /// Fly the controller-steps sequence (hover, full-speed run and braking, half stick,
    /// climb, yaw) with the built-in controller (both stick responses) and, with
    /// --autopilot ardupilot, with ArduPilot; print the table and write the speed plot here
    /// (PNG).
    #[arg(long)]
    controller_steps: Option<PathBuf>,
    /// With --autopilot ardupilot: keep each run's ArduPilot folder (parameters, console
    /// output, its own logs) under this directory (default: the system's temporary one).
    #[arg(long)]
    autopilot_dir: Option<PathBuf>,
    /// Physics rate, Hz (400..=4000; default 400, or 1200 through ArduPilot, which needs
    /// at least 720).
    #[arg(long, value_parser = clap::value_parser!(u32).range(400..=4000))]
    rate: Option<u32>,
    /// Gaze bot: probability that an action is misrecognised.
    #[arg(long, default_value_t = GazeBotParams::default().misclassification_rate)]
    misclassification: f32,
    /// Eye bot: the pipeline's processing time carried from a frame's capture to its action
    /// reaching the sim, ms (fixed, so runs stay deterministic; `bench --gaze` measures it).
    #[arg(long, default_value_t = gazerace::virtual_pilot::eye_bot::DEFAULT_PROCESSING_S * 1e3)]
    eye_latency_ms: f64,
    /// Eye bot: the inference engine, auto (LiteRT with the single face mesh with attention, or with the two models if that cannot be set up; else ONNX Runtime; else tract) | litert-one (that single model) | litert (LiteRT with the face mesh and iris models) | ort | tract.
    #[arg(long, default_value = "auto")]
    engine: EngineChoice,
    /// Gaze bot: misread actions at the rates of this confusion matrix (the JSON written by
    /// `gazerace gaze eval`) instead of --misclassification.
    #[arg(long)]
    confusion: Option<PathBuf>,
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
    /// Measure the gaze pipeline (per stage p50/p95/p99 ms, frames/s) on every engine
    /// available, on --gaze-input (default: the test face, tracked over 200 frames).
    #[arg(long)]
    gaze: bool,
    /// Images for --gaze.
    #[arg(long)]
    gaze_input: Option<PathBuf>,
    /// With --gaze: the JSON `scripts/gaze/mediapipe_timing.py` wrote for the same frames on
    /// this machine; the table then gives each engine's ratio to MediaPipe. Repeat it (a
    /// timing before and one after the bench) to compare with their mean.
    #[arg(long, requires = "gaze")]
    mediapipe: Vec<PathBuf>,
}

/// `bench` subcommands.
#[derive(Subcommand)]
pub enum BenchCmd {
    /// Merge the JSON of every shard of one sweep into the document an unsharded run writes
    /// (same runs, same order, same hashes). Fails on a missing, doubled or foreign shard.
    Merge {
        /// The merged document.
        out: PathBuf,
        /// The shards' documents (`bench --sweep F --shard K/N --json PART`).
        #[arg(required = true)]
        parts: Vec<PathBuf>,
    },
}

/// Flies every pilot's runs and prints their tables, then the gaze and render measurements.
/// Fails (exit 1) when a replay does not reproduce its recorded trajectory.
pub fn run(args: BenchArgs) -> Result<ExitCode, CliError> {
    if let Some(BenchCmd::Merge { out, parts }) = &args.cmd {
        let docs = parts
            .iter()
            .map(|p| sweep::load_doc(p))
            .collect::<Result<Vec<_>, _>>()?;
        let doc = sweep::merge(docs)?;
        print!("{}", sweep::sweep_table(&doc));
        write_json(out, &doc)?;
        println!("merged {} parts into {}", parts.len(), out.display());
        return Ok(ExitCode::SUCCESS);
    }
    let airframe = load_airframe(args.airframe.as_deref())?;
    if let Some(path) = &args.sweep {
        let s = sweep::Sweep::load(path)?;
        let t0 = std::time::Instant::now();
        let doc = sweep::run_sweep(
            &s,
            path,
            &airframe,
            args.shard,
            threads_or_all(args.threads),
        )?;
        print!("{}", sweep::sweep_table(&doc));
        println!("in {:.1} s wall", t0.elapsed().as_secs_f64());
        if let Some(out) = &args.json {
            write_json(out, &doc)?;
        }
        return Ok(ExitCode::SUCCESS);
    }
    let track = Track::load(&args.track, airframe.span_m())?;
    // What `track check` would say, before the runs show it.
    for (who, p) in bot_problems(&track, &airframe) {
        let level = if p.is_warning() { "warning" } else { "error" };
        eprintln!("{}: {level}: {who}{p}", args.track.display());
    }
    if args.mode != FlightMode::Acro && (args.acro_rates.is_some() || args.no_air_mode) {
        return Err(CliError::Usage(
            "--acro-rates and --no-air-mode are for --mode acro".into(),
        ));
    }
    let ardupilot = match &args.autopilot {
        AutopilotChoice::BuiltIn => None,
        AutopilotChoice::ArduPilot(_) if args.mode != FlightMode::PositionHold => {
            return Err(CliError::Usage(format!(
                "--mode {}: through ArduPilot the drone flies Loiter (position hold); angle and \
                 acro are the built-in controller's",
                args.mode.name()
            )));
        }
        AutopilotChoice::ArduPilot(binary) => {
            // Fail before flying when there is no binary.
            gazerace::autopilot::sitl::find_binary(binary.as_deref())?;
            let dir = args
                .autopilot_dir
                .clone()
                .unwrap_or_else(|| std::env::temp_dir().join("gazerace-ardupilot"));
            Some(gazerace::autopilot::ArduPilotOptions {
                binary: binary.clone(),
                ..gazerace::autopilot::ArduPilotOptions::in_dir(dir)
            })
        }
    };
    if let Some(out) = &args.controller_steps {
        use gazerace::autopilot::compare;
        let mut rows = Vec::new();
        if let Some(ap) = &ardupilot {
            let mut ap = ap.clone();
            ap.work_dir = ap.work_dir.join("controller-steps");
            rows.push(compare::ardupilot(&airframe, &ap)?);
        }
        for r in [
            gazerace::airframe::StickResponse::Loiter,
            gazerace::airframe::StickResponse::Velocity,
        ] {
            rows.push(compare::built_in(&airframe, r));
        }
        print!("{}", compare::table(&rows));
        gazerace::figure::svg_to_png(&compare::plot_svg(&rows), out)?;
        println!("plot: {}", out.display());
        if args.pilot.is_empty() {
            return Ok(ExitCode::SUCCESS);
        }
    }
    let rate = args.rate.unwrap_or(if ardupilot.is_some() {
        gazerace::autopilot::SITL_PHYSICS_RATE_HZ
    } else {
        gazerace::sim::DEFAULT_PHYSICS_RATE_HZ
    });
    let threads = threads_or_all(args.threads);
    let bots = BotParams {
        gaze: GazeBotParams {
            misclassification_rate: args.misclassification,
            confusion: match &args.confusion {
                Some(path) => Some(std::sync::Arc::new(Confusion::load(path)?)),
                None => None,
            },
            ..Default::default()
        },
        ..Default::default()
    };
    let mut specs = Vec::new();
    for kind in &args.pilot {
        if *kind == PilotKind::EyeBot {
            drop(open_engine_saying(args.engine)?);
            let mut tuning = user_tuning();
            tuning.actions = bots.gaze.magnitudes;
            specs.push(BenchPilot::EyeBot(Box::new(EyeBotParams {
                latency_s: args.eye_latency_ms / 1e3,
                tuning,
                engine: args.engine,
                ..EyeBotParams::default()
            })));
            continue;
        }
        let recipe = PilotRecipe::new(kind, &bots)?;
        if let (Some(r), PilotKind::Replay(path)) = (recipe.replay(), kind) {
            check_replay(path, r, &track, &airframe)?;
        }
        specs.push(BenchPilot::Recipe(recipe));
    }
    if let Some(dir) = &args.csv {
        std::fs::create_dir_all(dir).map_err(|source| CliError::Io {
            path: dir.clone(),
            source,
        })?;
    }
    // Every run, for --json only.
    let mut all = Vec::new();
    let mut runs_flown = 0;
    let mut code = ExitCode::SUCCESS;
    let mut shooter: Option<Shooter> = None;
    for spec in &specs {
        let mut cfg = RunConfig {
            sim: SimConfig {
                physics_rate_hz: rate,
                flight_mode: args.mode,
                seed: 0,
                acro: acro_rates(&args),
            },
            laps: args.laps,
            stuck_after_s: (args.stuck_after_s > 0.0).then_some(args.stuck_after_s),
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
        let batch = gazerace::bench::Batch {
            threads,
            progress: true,
            keep_recordings: args.csv.is_some(),
            keep_events: args.json.is_some(),
            ardupilot: ardupilot.clone(),
        };
        // Each run is counted, written (--csv) and kept (--json, the eye bot's table) as it
        // comes, then dropped: a batch of any length holds only its tally.
        let mut tally = Tally::default();
        let mut eye_runs = Vec::new();
        let mut first_hash = None;
        let mut csv_error = None;
        let stem = |seed: u64| format!("{}-seed{}", spec.name().replace([':', '/'], "_"), seed);
        run_batch_each(&track, &airframe, spec, cfg, &seeds, batch, |mut r| {
            tally.add(&r);
            first_hash.get_or_insert(r.trajectory_hash);
            if let (Some(dir), Some(rec)) = (&args.csv, r.recording.take())
                && csv_error.is_none()
            {
                let written = write_trajectory_csv(
                    &dir.join(format!("{}.csv", stem(r.seed))),
                    &rec.trajectory,
                )
                .and_then(|()| match &rec.replay {
                    Some(rep) => rep.save(&dir.join(format!("{}.replay.json", stem(r.seed)))),
                    None => Ok(()),
                });
                csv_error = written.err();
            }
            if r.eye.is_some() {
                eye_runs.push(r.clone());
            }
            if args.json.is_some() {
                all.push(r);
            }
        })?;
        if let Some(e) = csv_error {
            return Err(e.into());
        }
        let wall = t0.elapsed().as_secs_f64();
        println!("{}", tally.text(&spec.name()));
        if !eye_runs.is_empty() {
            println!("{}", eye_table(&eye_runs));
        }
        let sim = tally.sim_seconds();
        println!(
            "batch: {} runs on {threads} threads in {wall:.2} s wall: {:.prec$}× real time overall\n",
            tally.runs(),
            sim / wall,
            prec = if sim / wall < 10.0 { 2 } else { 0 }
        );
        runs_flown += tally.runs();
        if let Some(r) = spec.replay() {
            let same = first_hash == Some(r.trajectory_hash);
            println!(
                "replay: trajectory hash {} (recorded {}): {}",
                first_hash
                    .map(|h| h.to_string())
                    .unwrap_or_else(|| "-".into()),
                r.trajectory_hash,
                if same { "identical" } else { "DIFFERENT" }
            );
            if !same {
                code = ExitCode::FAILURE;
            }
        }
        if let Some(dir) = &args.frames {
            let shooter = match &mut shooter {
                Some(s) => s,
                None => shooter.insert(Shooter::new(
                    &track,
                    &airframe,
                    args.size.unwrap_or(UVec2::new(640, 480)),
                    args.msaa,
                )?),
            };
            for &seed in &seeds {
                let stem = stem(seed);
                let run_cfg = RunConfig {
                    sim: SimConfig { seed, ..cfg.sim },
                    ..cfg
                };
                let mut pilot = spec.build(&track, &airframe, seed, &run_cfg.sim)?;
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
    }
    let mut gaze_rows = Vec::new();
    if args.gaze {
        let input = args
            .gaze_input
            .clone()
            .unwrap_or_else(|| PathBuf::from("tests/data/astronaut.png"));
        let timings = args
            .mediapipe
            .iter()
            .map(|p| gazerace::bench::MediaPipeTiming::load(p))
            .collect::<Result<Vec<_>, _>>()?;
        let mediapipe = gazerace::bench::MediaPipeTiming::mean(&timings);
        gaze_rows = gazerace::bench::gaze_bench(&input, 200)?;
        println!(
            "{}",
            gazerace::bench::gaze_table(&gaze_rows, mediapipe.as_ref())
        );
        let (p50, p95) = gazerace::bench::virtual_render_ms(200)?;
        // Against the pipeline the virtual pilot feeds by default (`auto`: the fastest engine)
        // and against the two models'.
        let fastest = |two_models: bool| {
            gaze_rows
                .iter()
                .filter(|r| !(two_models && r.one_model))
                .map(|r| r.frame_ms.p50)
                .fold(f64::INFINITY, f64::min)
        };
        let (tracked, two) = (fastest(false), fastest(true));
        println!(
            "virtual pilot: a rendered 640×480 frame takes {p50:.2} ms (p95 {p95:.2}), {:.0} % of the fastest tracked frame ({tracked:.2} ms), {:.0} % of the fastest two-model one ({two:.2} ms)\n",
            100.0 * p50 / tracked,
            100.0 * p50 / two
        );
    }
    let mut render_rows = Vec::new();
    if args.render {
        let mut sizes = vec![UVec2::new(640, 480), UVec2::new(1280, 720)];
        if let Some(extra) = args.size.filter(|s| !sizes.contains(s)) {
            sizes.push(extra);
        }
        render_rows = render_throughput(&track, &airframe, &sizes, args.msaa, 2.0)?;
        println!("{}", render_table(&render_rows));
    }
    if let Some(path) = &args.json {
        let doc = serde_json::json!({
            "track": track.name,
            "airframe": airframe.name,
            "physics_rate_hz": rate,
            "threads": threads,
            "runs": all,
            "render": render_rows,
            "gaze": gaze_rows,
        });
        write_json(path, &doc)?;
    }
    if runs_flown > 0
        && let Some(mb) = gazerace::bench::peak_rss_mb()
    {
        println!(
            "memory: peak resident {mb:.1} MB for {runs_flown} runs (runs kept for --json: {})",
            if args.json.is_some() { "yes" } else { "no" }
        );
    }
    Ok(code)
}

/// Parses `CENTER,MAX,EXPO` (deg/s, deg/s, 0..1) into one axis's acro rates.
fn parse_axis_rates(s: &str) -> Result<gazerace::control::AxisRates, String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|x| x.trim().parse::<f32>().map_err(|e| format!("{x:?}: {e}")))
        .collect::<Result<_, _>>()?;
    let [center_dps, max_dps, expo] = v[..] else {
        return Err(format!("{s:?}: want CENTER,MAX,EXPO, e.g. 70,670,0"));
    };
    let r = gazerace::control::AxisRates {
        center_dps,
        max_dps,
        expo,
    };
    if !r.is_valid() {
        return Err(format!(
            "{s:?}: centre 10..2550 deg/s, max 0..2550 deg/s, expo 0..1"
        ));
    }
    Ok(r)
}

/// The acro rates the flags ask for.
fn acro_rates(args: &BenchArgs) -> gazerace::control::AcroRates {
    let axis = args.acro_rates.unwrap_or_default();
    gazerace::control::AcroRates {
        roll: axis,
        pitch: axis,
        yaw: axis,
        air_mode: !args.no_air_mode,
    }
}
