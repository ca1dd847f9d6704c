//! Hands-free operation's settings: how the eyes confirm an item in the menus, and how long
//! they dwell or hold to go back. The focus ring that uses them is the game's (`game::nav`).

use serde::{Deserialize, Serialize};

/// How the eyes confirm the focused item.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum EyeConfirm {
    /// Hold the brows raised (the filter's held raise, the same as take-off).
    #[default]
    Raise,
    /// Rest the eyes at centre on the focused item for `dwell_s` (raise works too).
    Dwell,
}

/// The hands-free settings (in the settings file, `hands_free`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct HandsFree {
    /// How an item is confirmed.
    pub confirm: EyeConfirm,
    /// Dwell time on an item before it activates, s (with [`EyeConfirm::Dwell`]).
    pub dwell_s: f32,
    /// How long `far-left` is held to go back, s.
    pub cancel_hold_s: f32,
}

impl Default for HandsFree {
    fn default() -> Self {
        Self {
            confirm: EyeConfirm::Raise,
            dwell_s: 1.5,
            cancel_hold_s: 1.0,
        }
    }
}
