//! The flight journal: an attempt's replay written as it happens, so that a kill, a crash of
//! the game or a power cut loses at most a second of flight (as ArduPilot's dataflash logs
//! survive a crash).
//!
//! `journal.jsonl` in the attempt's folder: the first line is the [`Replay`] header (settings,
//! hashes; no commands), then one line per flush: `{"step": N, "commands": [...]}`, the command
//! changes since the previous line and the steps flown so far. Each line is written whole and
//! flushed to the disk ([`Journal::FLUSH_EVERY_S`] of sim time, and at every gate). Because the
//! sim is deterministic, the replay rebuilt from the journal ([`read_journal`]) flies the same
//! trajectory, gates and laps again, up to the last flushed step: that is how an interrupted
//! attempt is recovered. A torn last line (the kill came mid-write) is ignored.

use super::record::{RecordError, Replay};
use crate::control::Command;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The journal's file name in an attempt folder.
pub const JOURNAL_FILE: &str = "journal.jsonl";

/// One flush: the command changes since the last one and the steps flown so far.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Entry {
    step: u64,
    commands: Vec<(u64, Command)>,
}

/// An open journal (its file locked while open). Dropping it leaves the file: the attempt's
/// saver removes it once the attempt is saved whole, and recovery reads it otherwise.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: std::fs::File,
    /// Commands already written.
    written: usize,
    /// Step of the last flush.
    flushed_step: u64,
    /// Steps between flushes.
    every_steps: u64,
}

impl Journal {
    /// Sim time between flushes, s: at most this much of a flight is lost to a kill.
    pub const FLUSH_EVERY_S: f64 = 0.5;

    /// Creates `dir/journal.jsonl` with the header of `replay` (its commands are not written
    /// here: [`Journal::update`] writes them).
    pub fn create(dir: &Path, replay: &Replay) -> Result<Self, RecordError> {
        let path = dir.join(JOURNAL_FILE);
        let io = |source| RecordError::Io {
            path: path.clone(),
            source,
        };
        let mut header = replay.clone();
        header.commands.clear();
        header.steps = 0;
        let mut file = std::fs::File::create(&path).map_err(io)?;
        // Held while the attempt flies: a second game starting meanwhile sees a journal in use,
        // not one to recover ([`is_in_use`]).
        file.try_lock().map_err(|e| io(e.into()))?;
        let line = serde_json::to_string(&header).expect("replays always serialise");
        writeln!(file, "{line}").map_err(io)?;
        file.sync_data().map_err(io)?;
        let every_steps = ((f64::from(replay.physics_rate_hz) * Self::FLUSH_EVERY_S) as u64).max(1);
        Ok(Self {
            path,
            file,
            written: 0,
            flushed_step: 0,
            every_steps,
        })
    }

    /// Given the run's command changes so far and its step count, writes what is new when half
    /// a second of sim time has passed since the last write, or at once with `now` (a gate, the
    /// end). Returns whether it wrote.
    pub fn update(
        &mut self,
        commands: &[(u64, Command)],
        step: u64,
        now: bool,
    ) -> Result<bool, RecordError> {
        if !now && step < self.flushed_step + self.every_steps {
            return Ok(false);
        }
        if step == self.flushed_step && commands.len() == self.written {
            return Ok(false);
        }
        let entry = Entry {
            step,
            commands: commands[self.written.min(commands.len())..].to_vec(),
        };
        let line = serde_json::to_string(&entry).expect("entries always serialise");
        let io = |source| RecordError::Io {
            path: self.path.clone(),
            source,
        };
        // One write per line, then to the disk: a kill leaves whole lines and at most a torn
        // last one.
        self.file
            .write_all(format!("{line}\n").as_bytes())
            .map_err(io)?;
        self.file.sync_data().map_err(io)?;
        self.written = commands.len();
        self.flushed_step = step;
        Ok(true)
    }
}

/// True while another open [`Journal`] (this game's or another instance's) holds `path`.
pub fn is_in_use(path: &Path) -> bool {
    match std::fs::File::open(path) {
        Ok(f) => matches!(f.try_lock(), Err(std::fs::TryLockError::WouldBlock)),
        Err(_) => false,
    }
}

/// The replay a journal holds: its header with every flushed command and, as `steps`, the
/// steps flown at the last flush (its `trajectory_hash` is not known: re-flying gives it).
/// A torn last line is skipped; a broken header or a broken line before the last is an error.
pub fn read_journal(path: &Path) -> Result<Replay, RecordError> {
    let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
        path: path.to_owned(),
        source,
    })?;
    // A power cut can leave garbage after the last whole line: read it as text regardless
    // (a broken last line is a torn one; a broken earlier line is an error).
    let text = String::from_utf8_lossy(&bytes);
    let corrupt = |message: String| RecordError::Corrupt {
        path: path.to_owned(),
        message,
    };
    let lines: Vec<&str> = text.lines().collect();
    let first = lines
        .first()
        .ok_or_else(|| corrupt("empty journal".into()))?;
    let mut replay: Replay = serde_json::from_str(first)
        .map_err(|e| corrupt(format!("line 1 column {}: {e}", e.column())))?;
    let torn_tail = !text.ends_with('\n');
    for (i, line) in lines.iter().enumerate().skip(1) {
        let entry: Entry = match serde_json::from_str(line) {
            Ok(e) => e,
            Err(_) if i + 1 == lines.len() && torn_tail => break,
            Err(e) => {
                return Err(corrupt(format!(
                    "line {} column {}: {e}",
                    i + 1,
                    e.column()
                )));
            }
        };
        if entry.step < replay.steps {
            return Err(corrupt(format!("line {}: steps go back", i + 1)));
        }
        replay.commands.extend(entry.commands);
        replay.steps = entry.step;
    }
    if replay.steps > 0 {
        // The same limits as a replay file's: a corrupt step count must not make the recovery
        // fly for ever.
        replay.check().map_err(corrupt)?;
    }
    Ok(replay)
}
