//! The `gazerace` command line: track checks and the headless bench.

use clap::{Args, Parser, Subcommand};
use gazerace::airframe::Airframe;
use gazerace::bench::{PilotSpec, run_batch, table};
use gazerace::control::FlightMode;
use gazerace::pilot::{GazeBotParams, StickBotParams};
use gazerace::race::{Replay, write_trajectory_csv};
use gazerace::run::RunConfig;
use gazerace::sim::SimConfig;
use gazerace::track::{PathOptions, Track, shortest_path};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "gazerace",
    version,
    about = "GazeRace: an eye-controlled drone-racing simulator"
)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Track files: check them.
    Track {
        #[command(subcommand)]
        command: TrackCmd,
    },
    /// Fly laps headless with simulated pilots and print the metrics.
    Bench(BenchArgs),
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
    #[arg(long, required = true)]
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
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Cmd::Track {
            command: TrackCmd::Check { file, airframe },
        } => track_check(&file, airframe.as_deref()),
        Cmd::Bench(args) => bench(args),
    };
    match result {
        Ok(code) => code,
        Err(msg) => {
            eprintln!("{msg}");
            ExitCode::FAILURE
        }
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
        all.extend(runs);
    }
    if let Some(path) = &args.json {
        let doc = serde_json::json!({
            "track": track.name,
            "airframe": airframe.name,
            "physics_rate_hz": args.rate,
            "threads": threads,
            "runs": all,
        });
        let text = serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?;
        std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(code)
}
