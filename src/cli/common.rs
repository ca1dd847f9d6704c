//! Helpers shared by several subcommands.

use super::CliError;
use gazerace::airframe::Airframe;
use gazerace::race::Replay;
use gazerace::track::Track;
use glam::UVec2;
use std::path::Path;

/// Parses `WIDTHxHEIGHT` (also `X` or `×`) for clap.
pub fn parse_size(s: &str) -> Result<UVec2, String> {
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

/// Loads an airframe file, or the built-in Iris when none is given.
pub fn load_airframe(path: Option<&Path>) -> Result<Airframe, CliError> {
    match path {
        Some(p) => Ok(Airframe::load(p)?),
        None => Ok(Airframe::default_iris()),
    }
}

/// Loads a replay and checks it was recorded on `track` with `airframe`.
pub fn load_replay(path: &Path, track: &Track, airframe: &Airframe) -> Result<Replay, CliError> {
    let r = Replay::load(path)?;
    check_replay(path, &r, track, airframe)?;
    Ok(r)
}

/// Checks that the replay read from `path` was recorded on `track` with `airframe`.
pub fn check_replay(
    path: &Path,
    r: &Replay,
    track: &Track,
    airframe: &Airframe,
) -> Result<(), CliError> {
    r.check_flyable_on(track, airframe)
        .map_err(|mismatch| CliError::ReplayMismatch {
            path: path.to_owned(),
            mismatch,
        })
}

/// The worker threads asked for, or all cores.
pub fn threads_or_all(threads: Option<usize>) -> usize {
    threads.unwrap_or_else(gazerace::parallel::default_threads)
}

/// Writes a JSON document as pretty text to `path`.
pub fn write_json(path: &Path, doc: &impl serde::Serialize) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(doc).map_err(|source| CliError::Json {
        path: path.to_owned(),
        source,
    })?;
    std::fs::write(path, text).map_err(|source| CliError::Io {
        path: path.to_owned(),
        source,
    })
}
