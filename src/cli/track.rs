//! `gazerace track`: track files.

use super::CliError;
use super::common::load_airframe;
use clap::Subcommand;
use gazerace::track::{PathOptions, Track, shortest_path};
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
    },
}

/// Runs a `track` subcommand.
pub fn run(cmd: TrackCmd) -> Result<ExitCode, CliError> {
    match cmd {
        TrackCmd::Check { file, airframe } => check(&file, airframe.as_deref()),
    }
}

fn check(file: &Path, airframe: Option<&Path>) -> Result<ExitCode, CliError> {
    let a = load_airframe(airframe)?;
    let t = Track::load(file, a.span_m())?;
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
