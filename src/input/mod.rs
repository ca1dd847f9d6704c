//! Human input for the remote-controller baseline: gamepads (gilrs) and the keyboard, shaped
//! (deadzone, expo, rates) and mapped (Mode 2 by default, remappable) into [`Sticks`] — the same
//! seam the bots and the gaze pipeline feed.
//!
//! [`mapping`] is pure and unit-tested; [`gamepad`] and [`keyboard`] read devices; [`pilot`]
//! turns what they hold into a [`crate::pilot::Pilot`] the race asks every step.
//! [`hands_free`] holds the settings of the eyes working the menus.
//!
//! [`Sticks`]: crate::control::Sticks

pub mod gamepad;
pub mod hands_free;
pub mod keyboard;
pub mod mapping;
pub mod pilot;

pub use gamepad::{GamepadEvent, Gamepads};
pub use hands_free::{EyeConfirm, HandsFree};
pub use keyboard::{KEY_HELP, KeyboardSettings, KeyboardSticks, key_action};
pub use mapping::{
    AxisBinding, AxisMap, ButtonMap, GamepadSettings, PadAxis, PadButton, StickShaping,
};
pub use pilot::{HumanPilot, LiveControls};

/// A discrete command from a button or key, outside the sticks: the keyboard
/// ([`key_action`]) and the gamepad's mapped buttons give the same ones.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UiAction {
    /// Arm + take off, or land + disarm.
    ToggleArm,
    /// Pause or resume.
    Pause,
    /// Restart the attempt.
    Reset,
    /// Next camera (FPV → chase → top).
    NextCamera,
}
