//! `gazerace study`: simulate a study with bots, or report on one.

use super::CliError;
use super::common::threads_or_all;
use clap::Subcommand;
use gazerace::study::{Study, StudyConfig, report, simulate};
use std::path::PathBuf;
use std::process::ExitCode;

/// The `study` subcommands.
#[derive(Subcommand)]
pub enum StudyCmd {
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

/// Runs a `study` subcommand: simulates or opens the study, then writes its report.
pub fn run(cmd: StudyCmd) -> Result<ExitCode, CliError> {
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
            let threads = threads_or_all(threads);
            let t0 = std::time::Instant::now();
            let study = simulate(&out, cfg, participants, seed, threads)?;
            eprintln!(
                "simulated {participants} participants in {:.1} s",
                t0.elapsed().as_secs_f64()
            );
            (study, out.join("report"))
        }
        StudyCmd::Report { dir, out } => {
            let study = Study::open(&dir)?;
            (study, out.unwrap_or_else(|| dir.join("report")))
        }
    };
    let r = report(&study, &out)?;
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap_or_default();
    println!("{md}");
    println!("{} files written to {}", r.files.len(), out.display());
    Ok(ExitCode::SUCCESS)
}
