//! The command line: the top-level parser, one module per subcommand, and their errors.

mod bench;
mod calibrate;
mod common;
mod error;
mod fly;
mod gaze;
mod gaze_eval;
mod gaze_source;
mod play;
mod rates;
mod render;
mod study;
mod track;

pub use error::CliError;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// The `gazerace` command line.
#[derive(Parser)]
#[command(
    name = "gazerace",
    version,
    about = "GazeRace: an eye-controlled drone-racing simulator"
)]
pub struct Cli {
    /// With no command, the game opens (`play`).
    #[command(subcommand)]
    command: Option<Cmd>,
}

#[derive(Subcommand)]
enum Cmd {
    /// Open the game window: menu, races, replays. With --input it starts racing at once.
    Play(play::PlayArgs),
    /// Track files: check them.
    Track {
        #[command(subcommand)]
        command: track::TrackCmd,
    },
    /// Fly laps headless with simulated pilots and print the metrics.
    Bench(bench::BenchArgs),
    /// Render one frame off-screen (no display or GPU needed) and write it as PNG.
    Render(render::RenderArgs),
    /// Run the gaze pipeline on a camera or image files: the live action and per-stage times.
    Gaze(gaze::GazeArgs),
    /// Calibrate a user's eye actions in the terminal (the paper's Algorithm 1).
    Calibrate(calibrate::CalibrateArgs),
    /// Fly a real MAVLink copter (or another SITL) with the eyes or a gamepad, in a
    /// position-holding mode, with a fence and a dead man; every arming is confirmed here.
    Fly(fly::FlyArgs),
    /// Acro mode's rates from the settings: a table and, with --png, the curves.
    Rates(rates::RatesArgs),
    /// Studies: simulate one with bots, or report on one.
    Study {
        #[command(subcommand)]
        command: study::StudyCmd,
    },
}

impl Cli {
    /// Runs the command given (the game when none was), returning the process's exit code.
    pub fn run(self) -> Result<ExitCode, CliError> {
        match self
            .command
            .unwrap_or_else(|| Cmd::Play(play::PlayArgs::parse_from(["play"])))
        {
            Cmd::Play(args) => play::run(args),
            Cmd::Track { command } => track::run(command),
            Cmd::Bench(args) => bench::run(args),
            Cmd::Render(args) => render::run(args),
            Cmd::Gaze(args) => gaze::run(args),
            Cmd::Calibrate(args) => calibrate::run(args),
            Cmd::Fly(args) => fly::run(args),
            Cmd::Rates(args) => rates::run(args),
            Cmd::Study { command } => study::run(command),
        }
    }
}

/// Mesa's software drivers print "XDG_RUNTIME_DIR is invalid" on every start when it is unset
/// (headless machines, CI). Point it at a private directory under the temp dir instead.
pub fn give_mesa_a_runtime_dir() {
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
