//! Replays a recorded command stream step for step.

use super::{Observation, Pilot};
use crate::control::Command;
use crate::race::Replay;

/// Emits exactly the commands of a [`Replay`], by step index.
pub struct ReplayPilot {
    commands: Vec<(u64, Command)>,
    idx: usize,
    name: String,
}

impl ReplayPilot {
    /// A pilot that replays `replay`.
    pub fn new(replay: &Replay) -> Self {
        Self {
            commands: replay.commands.clone(),
            idx: 0,
            name: format!("replay:{}", replay.pilot),
        }
    }
}

impl Pilot for ReplayPilot {
    fn name(&self) -> &str {
        &self.name
    }

    fn command(&mut self, obs: &Observation) -> Command {
        while self.idx + 1 < self.commands.len() && self.commands[self.idx + 1].0 <= obs.step {
            self.idx += 1;
        }
        match self.commands.get(self.idx) {
            Some(&(s, c)) if s <= obs.step => c,
            _ => Command::HOLD,
        }
    }
}
