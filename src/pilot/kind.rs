//! Who flies: one enum for the settings, the game and the bench, and the recipe that builds a
//! simulated or recorded pilot from it. Names are parsed once, at the edge (command line,
//! settings file); past that a pilot is never a bare string.

use super::{GazeBot, GazeBotParams, InMode, Pilot, ReplayPilot, StickBot, StickBotParams};
use crate::airframe::Airframe;
use crate::race::{RecordError, Replay};
use crate::sim::SimConfig;
use crate::track::Track;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Who flies an attempt or a run.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum PilotKind {
    /// A person on the keyboard (Mode 2 on W/A/S/D and the arrows).
    #[default]
    Keyboard,
    /// A person on a gamepad or a radio in joystick mode.
    Gamepad,
    /// A person's eyes, through the webcam (needs the gaze pipeline and a calibration).
    Eye,
    /// The simulated gamepad pilot.
    StickBot,
    /// The simulated eye-control pilot.
    GazeBot,
    /// The gaze bot's decisions performed by a rendered face and read by the real gaze
    /// pipeline: eye control flown closed loop (built outside the core, by the bench).
    EyeBot,
    /// A recorded run flown again, command for command, from its replay file.
    Replay(PathBuf),
}

impl PilotKind {
    /// The live pilots, in the game menu's order (a replay is chosen from the recordings).
    pub const MENU: [PilotKind; 5] = [
        PilotKind::Keyboard,
        PilotKind::Gamepad,
        PilotKind::Eye,
        PilotKind::StickBot,
        PilotKind::GazeBot,
    ];

    /// The name used on the command line, in tables and in file names (`replay` for any
    /// replay; the command line writes `replay:FILE`).
    pub fn name(&self) -> &'static str {
        match self {
            PilotKind::Keyboard => "keyboard",
            PilotKind::Gamepad => "gamepad",
            PilotKind::Eye => "eye",
            PilotKind::StickBot => "stick-bot",
            PilotKind::GazeBot => "gaze-bot",
            PilotKind::EyeBot => "eye-bot",
            PilotKind::Replay(_) => "replay",
        }
    }

    /// True for a person at the controls (keyboard, gamepad, eyes).
    pub fn is_human(&self) -> bool {
        matches!(
            self,
            PilotKind::Keyboard | PilotKind::Gamepad | PilotKind::Eye
        )
    }

    /// True for the simulated pilots.
    pub fn is_bot(&self) -> bool {
        matches!(
            self,
            PilotKind::StickBot | PilotKind::GazeBot | PilotKind::EyeBot
        )
    }
}

impl std::fmt::Display for PilotKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PilotKind::Replay(p) => write!(f, "replay:{}", p.display()),
            other => f.write_str(other.name()),
        }
    }
}

/// A pilot name that is not one of [`PilotKind`]'s.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown pilot `{0}` (keyboard | gamepad | eye | stick-bot | gaze-bot | eye-bot | replay:FILE)"
)]
pub struct UnknownPilot(pub String);

impl std::str::FromStr for PilotKind {
    type Err = UnknownPilot;
    fn from_str(s: &str) -> Result<Self, UnknownPilot> {
        if let Some(file) = s.strip_prefix("replay:").filter(|f| !f.is_empty()) {
            return Ok(PilotKind::Replay(PathBuf::from(file)));
        }
        PilotKind::MENU
            .into_iter()
            .chain([PilotKind::EyeBot])
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownPilot(s.to_owned()))
    }
}

/// Why a [`PilotRecipe`] cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum RecipeError {
    /// A person's input has nobody at it in a headless run.
    #[error("`{0}` is a person's input: headless runs fly stick-bot, gaze-bot or replay:FILE")]
    Human(&'static str),
    /// The eye bot needs the gaze pipeline and the virtual face, which the core does not know.
    #[error("`eye-bot` flies through the gaze pipeline: the bench builds it, not the core")]
    NeedsGaze,
    /// The replay file could not be read.
    #[error(transparent)]
    Replay(#[from] RecordError),
}

/// The parameters of the simulated pilots.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BotParams {
    /// The stick bot's.
    pub stick: StickBotParams,
    /// The gaze bot's.
    pub gaze: GazeBotParams,
}

/// A simulated or recorded pilot ready to be built for any seed: a [`PilotKind`] with its
/// parameters, its replay loaded once.
#[derive(Debug, Clone)]
pub enum PilotRecipe {
    /// The stick bot.
    StickBot(StickBotParams),
    /// The gaze bot.
    GazeBot(GazeBotParams),
    /// A recorded run.
    Replay(Box<Replay>),
}

impl PilotRecipe {
    /// The recipe for `kind` (loading a replay's file); a person's input has none.
    pub fn new(kind: &PilotKind, bots: &BotParams) -> Result<Self, RecipeError> {
        Ok(match kind {
            PilotKind::StickBot => PilotRecipe::StickBot(bots.stick),
            PilotKind::GazeBot => PilotRecipe::GazeBot(bots.gaze.clone()),
            PilotKind::Replay(path) => PilotRecipe::Replay(Box::new(Replay::load(path)?)),
            PilotKind::EyeBot => return Err(RecipeError::NeedsGaze),
            human => return Err(RecipeError::Human(human.name())),
        })
    }

    /// The name used in tables (`stick-bot`, `gaze-bot`, `replay:<who flew it>`).
    pub fn name(&self) -> String {
        match self {
            PilotRecipe::GazeBot(_) => "gaze-bot".into(),
            PilotRecipe::StickBot(_) => "stick-bot".into(),
            PilotRecipe::Replay(r) => format!("replay:{}", r.pilot),
        }
    }

    /// The replay, for a recorded run.
    pub fn replay(&self) -> Option<&Replay> {
        match self {
            PilotRecipe::Replay(r) => Some(r),
            _ => None,
        }
    }

    /// This recipe for a drone whose answer the gaze bot has no copy of (an outside
    /// autopilot flies it): the gaze bot then predicts from the drone's visible motion
    /// ([`super::Feel::Sight`]); other pilots are unchanged.
    pub fn by_sight(&self) -> Self {
        match self {
            PilotRecipe::GazeBot(p) => PilotRecipe::GazeBot(GazeBotParams {
                feel: super::Feel::Sight,
                ..p.clone()
            }),
            other => other.clone(),
        }
    }

    /// A fresh pilot for one seed, flying in `sim`'s flight mode: the bots think in position
    /// hold and are flown in angle or acro through [`InMode`]; a replay gives its recorded
    /// commands (and is flown in the mode it was recorded in, [`crate::run::RunConfig::of_replay`]).
    pub fn build(
        &self,
        track: &Track,
        airframe: &Airframe,
        seed: u64,
        sim: &SimConfig,
    ) -> Box<dyn Pilot> {
        match self {
            PilotRecipe::GazeBot(p) => Box::new(InMode::new(
                GazeBot::new(
                    track,
                    airframe,
                    GazeBotParams {
                        feel: p.feel.within(airframe, sim),
                        ..p.clone()
                    },
                    seed,
                ),
                airframe,
                sim,
            )),
            PilotRecipe::StickBot(p) => Box::new(InMode::new(
                StickBot::new(track, airframe, *p, seed),
                airframe,
                sim,
            )),
            PilotRecipe::Replay(r) => Box::new(ReplayPilot::new(r)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back_and_replays_carry_their_file() {
        for k in PilotKind::MENU {
            assert_eq!(k.name().parse::<PilotKind>(), Ok(k.clone()));
        }
        assert_eq!(
            "replay:runs/a.json".parse::<PilotKind>(),
            Ok(PilotKind::Replay("runs/a.json".into()))
        );
        assert!("replay:".parse::<PilotKind>().is_err());
        assert_eq!("eye-bot".parse::<PilotKind>(), Ok(PilotKind::EyeBot));
        assert!("mouse".parse::<PilotKind>().is_err());
        assert!(matches!(
            PilotRecipe::new(&PilotKind::Eye, &BotParams::default()),
            Err(RecipeError::Human("eye"))
        ));
    }
}
