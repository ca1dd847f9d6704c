//! The virtual person flying in the game (`play --input eye --gaze-input virtual`): the gaze
//! bot decides what to do, the decision is prompted to the virtual camera on the gaze thread,
//! and only what the pipeline reads from the rendered face flies the drone — through the same
//! [`EyePilot`](crate::gaze::EyePilot) and failsafes as a person's eyes. Unlike the
//! [`eye_bot`](super::eye_bot) it runs in real time, on the game's clock: for watching, not
//! for measuring.

use crate::control::{Command, GazeAction};
use crate::gaze::Prompter;
use crate::pilot::{GazeBot, Observation, Pilot};

/// A gaze bot's decisions acted out by the virtual person in front of the gaze link's camera;
/// the eyes fly.
pub struct LivePilot {
    bot: GazeBot,
    eyes: Box<dyn Pilot>,
    prompter: Prompter,
    intent: Option<GazeAction>,
}

impl LivePilot {
    /// `bot` decides, `prompter` tells the virtual person, `eyes` (the eye pilot reading the
    /// same link) flies.
    pub fn new(bot: GazeBot, eyes: Box<dyn Pilot>, prompter: Prompter) -> Self {
        Self {
            bot,
            eyes,
            prompter,
            intent: None,
        }
    }
}

impl Pilot for LivePilot {
    fn name(&self) -> &str {
        self.eyes.name()
    }

    fn command(&mut self, obs: &Observation) -> Command {
        let intent = self.bot.command(obs).action.unwrap_or(GazeAction::Center);
        if self.intent != Some(intent) {
            self.prompter.prompt(intent);
            self.intent = Some(intent);
        }
        let cmd = self.eyes.command(obs);
        self.bot.flown(obs.t_s, cmd.sticks);
        cmd
    }
}
