//! `gazerace track`: track files.

use super::CliError;
use super::common::load_airframe;
use clap::Subcommand;
use gazerace::plan::{GenerateOptions, PlanOptions, bot_problems, generate, plan, shortest_path};
use gazerace::track::Track;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The `track` subcommands.
#[derive(Subcommand)]
pub enum TrackCmd {
    /// Parse and check a track; print its shortest flyable path. Exit 1 on any error.
    Check {
        /// The track file (.ron).
        file: PathBuf,
        /// Airframe file (default: the built-in Iris).
        #[arg(long)]
        airframe: Option<PathBuf>,
        /// Write the stick bot's racing line here as CSV (pass, x_m, y_m, z_m, corner_mps): one
        /// block per pass of the order, then the way back to the first gate for another lap,
        /// as pass `loop`.
        #[arg(long)]
        line: Option<PathBuf>,
    },
    /// Write a new random track (a bent loop of gates, a few obstacles) that `track check`
    /// accepts; the same seed always gives the same file.
    Generate {
        /// The layout's seed.
        #[arg(long)]
        seed: u64,
        /// Number of gates (3–40).
        #[arg(long, default_value_t = 7)]
        gates: usize,
        /// Number of obstacles (0–20).
        #[arg(long, default_value_t = 2)]
        obstacles: usize,
        /// Write the track here (default: print it).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Airframe the track must fit (default: the built-in Iris).
        #[arg(long)]
        airframe: Option<PathBuf>,
    },
}

/// Runs a `track` subcommand.
pub fn run(cmd: TrackCmd) -> Result<ExitCode, CliError> {
    match cmd {
        TrackCmd::Check {
            file,
            airframe,
            line,
        } => check(&file, airframe.as_deref(), line.as_deref()),
        TrackCmd::Generate {
            seed,
            gates,
            obstacles,
            out,
            airframe,
        } => {
            let a = load_airframe(airframe.as_deref())?;
            let g = generate(seed, GenerateOptions { gates, obstacles }, &a)?;
            match out {
                Some(path) => {
                    std::fs::write(&path, &g.text).map_err(|source| CliError::Io {
                        path: path.clone(),
                        source,
                    })?;
                    println!(
                        "{}: \"{}\", {} gates, {} obstacles",
                        path.display(),
                        g.track.name,
                        g.track.gates.len(),
                        g.track.obstacles.len()
                    );
                }
                None => print!("{}", g.text),
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn check(file: &Path, airframe: Option<&Path>, line: Option<&Path>) -> Result<ExitCode, CliError> {
    let a = load_airframe(airframe)?;
    let t = Track::load(file, a.span_m())?;
    let t0 = std::time::Instant::now();
    let racing = plan(&t, &a, &PlanOptions::racing(&a));
    let plan_ms = t0.elapsed().as_secs_f64() * 1e3;
    let sp = shortest_path(&t, &a);
    if let Some(path) = line {
        let mut text = String::from("pass,x_m,y_m,z_m,corner_mps\n");
        let paths = racing
            .paths
            .iter()
            .enumerate()
            .map(|(k, p)| (k.to_string(), p));
        for (k, p) in paths.chain(std::iter::once(("loop".to_string(), &racing.loop_path))) {
            for (q, c) in p.points.iter().zip(&p.corner_mps) {
                text += &format!("{k},{:.3},{:.3},{:.3},{c:.2}\n", q.x, q.y, q.z);
            }
        }
        std::fs::write(path, text).map_err(|source| CliError::Io {
            path: path.to_owned(),
            source,
        })?;
    }
    let problems = bot_problems(&t, &a);
    let errors = problems.iter().filter(|(_, p)| !p.is_warning()).count();
    for (who, p) in &problems {
        let level = if p.is_warning() { "warning" } else { "error" };
        eprintln!("{}: {level}: {who}{p}", file.display());
    }
    if errors > 0 {
        eprintln!(
            "{}: {errors} error(s): the bots cannot fly this track as it is",
            file.display()
        );
        return Ok(ExitCode::FAILURE);
    }
    println!(
        "{}: ok: \"{}\", {} gates, {} passes in the order{}",
        file.display(),
        t.name,
        t.gates.len(),
        t.order.len(),
        match problems.len() {
            0 => String::new(),
            n => format!(", {n} warning(s)"),
        }
    );
    println!(
        "shortest flyable path: {:.2} m from the start (one more lap: {:.2} m)",
        sp.length_m, sp.loop_length_m
    );
    println!(
        "racing line: {:.2} m (one more lap: {:.2} m), planned in {plan_ms:.1} ms",
        racing.length_m(),
        racing.loop_length_m()
    );
    Ok(ExitCode::SUCCESS)
}
