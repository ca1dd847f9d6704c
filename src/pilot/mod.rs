//! Pilots: anything that turns what it sees into a [`Command`] each step. Simulated pilots
//! (the bots) and the replay live here, with [`PilotKind`], the one name for who flies; the
//! people's pilots (keyboard, gamepad, eyes) implement the same trait outside the core, where
//! their devices are.

mod feel;
mod gaze_bot;
mod guidance;
mod in_mode;
mod kind;
mod replay;
mod stick_bot;

pub use feel::Feel;
pub use gaze_bot::{GazeBot, GazeBotParams};
pub use guidance::{Guidance, Progress, Route};
pub use in_mode::{InMode, ModeSticks, converter_accel_mps2, converter_climb_accel_mps2};
pub use kind::{BotParams, PilotKind, PilotRecipe, RecipeError, UnknownPilot};
pub use replay::ReplayPilot;
pub use stick_bot::{StickBot, StickBotParams};

use crate::control::{Command, DroneState, FlightPhase};
use crate::track::Track;

/// What a pilot sees on a step.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// Step index about to be simulated.
    pub step: u64,
    /// Sim time, s.
    pub t_s: f64,
    /// The drone (after the previous step).
    pub state: &'a DroneState,
    /// Flight phase.
    pub phase: FlightPhase,
    /// Index into the order of the next gate to pass; `None` once the race is over.
    pub next_order_index: Option<usize>,
    /// The lap being flown, from 1.
    pub lap: u32,
    /// The track.
    pub track: &'a Track,
}

/// A source of commands, called once per sim step.
pub trait Pilot {
    /// Short name used in tables and files (e.g. "gaze-bot").
    fn name(&self) -> &str;
    /// The command for this step.
    fn command(&mut self, obs: &Observation) -> Command;
}

/// A boxed pilot is a pilot (the recipes hand out boxes).
impl<P: Pilot + ?Sized> Pilot for Box<P> {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn command(&mut self, obs: &Observation) -> Command {
        (**self).command(obs)
    }
}

/// A borrowed pilot is a pilot (a wrapper such as [`InMode`] may hold either).
impl<P: Pilot + ?Sized> Pilot for &mut P {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn command(&mut self, obs: &Observation) -> Command {
        (**self).command(obs)
    }
}
