//! Gamepads through gilrs: hot-plug, the active pad's sticks and its buttons. Starts fine with
//! no gamepad and on platforms gilrs does not support (then no pad ever appears).

use super::UiAction;
use super::mapping::{GamepadSettings, PadAxis, PadButton};
use crate::control::Sticks;

/// Something that happened to the gamepads since the last poll.
#[derive(Debug, Clone, PartialEq)]
pub enum GamepadEvent {
    /// A pad was plugged in (its name).
    Connected(String),
    /// A pad was unplugged (its name).
    Disconnected(String),
    /// A mapped button was pressed.
    Action(UiAction),
}

/// The gamepad subsystem. The active pad is the one that last sent input.
pub struct Gamepads {
    gilrs: Option<gilrs::Gilrs>,
    active: Option<gilrs::GamepadId>,
    /// Why gamepads are unavailable, when they are.
    pub unavailable: Option<String>,
}

fn axis(a: PadAxis) -> gilrs::Axis {
    match a {
        PadAxis::LeftStickX => gilrs::Axis::LeftStickX,
        PadAxis::LeftStickY => gilrs::Axis::LeftStickY,
        PadAxis::RightStickX => gilrs::Axis::RightStickX,
        PadAxis::RightStickY => gilrs::Axis::RightStickY,
        PadAxis::LeftZ => gilrs::Axis::LeftZ,
        PadAxis::RightZ => gilrs::Axis::RightZ,
    }
}

fn button(b: PadButton) -> gilrs::Button {
    match b {
        PadButton::South => gilrs::Button::South,
        PadButton::East => gilrs::Button::East,
        PadButton::North => gilrs::Button::North,
        PadButton::West => gilrs::Button::West,
        PadButton::Start => gilrs::Button::Start,
        PadButton::Select => gilrs::Button::Select,
        PadButton::LeftTrigger => gilrs::Button::LeftTrigger,
        PadButton::RightTrigger => gilrs::Button::RightTrigger,
    }
}

impl Gamepads {
    /// Opens the gamepad subsystem; never fails (a reason is kept in `unavailable`).
    pub fn open() -> Self {
        let (gilrs, unavailable) = match gilrs::Gilrs::new() {
            Ok(g) => (Some(g), None),
            Err(gilrs::Error::NotImplemented(g)) => (
                Some(g),
                Some("gamepads are not supported on this platform".into()),
            ),
            Err(e) => (None, Some(format!("gamepads unavailable: {e}"))),
        };
        let active = gilrs
            .as_ref()
            .and_then(|g| g.gamepads().next().map(|(id, _)| id));
        Self {
            gilrs,
            active,
            unavailable,
        }
    }

    /// Drains pending events: hot-plug and mapped button presses.
    pub fn poll(&mut self, settings: &GamepadSettings) -> Vec<GamepadEvent> {
        let mut out = Vec::new();
        let Some(g) = self.gilrs.as_mut() else {
            return out;
        };
        while let Some(ev) = g.next_event() {
            let name = g.gamepad(ev.id).name().to_owned();
            match ev.event {
                gilrs::EventType::Connected => {
                    self.active = Some(ev.id);
                    out.push(GamepadEvent::Connected(name));
                }
                gilrs::EventType::Disconnected => {
                    if self.active == Some(ev.id) {
                        self.active = g.gamepads().map(|(id, _)| id).find(|&id| id != ev.id);
                    }
                    out.push(GamepadEvent::Disconnected(name));
                }
                gilrs::EventType::ButtonPressed(b, _) => {
                    self.active = Some(ev.id);
                    let m = &settings.buttons;
                    let action = [
                        (m.arm, UiAction::ToggleArm),
                        (m.pause, UiAction::Pause),
                        (m.reset, UiAction::Reset),
                        (m.camera, UiAction::NextCamera),
                    ]
                    .into_iter()
                    .find(|(pb, _)| button(*pb) == b)
                    .map(|(_, a)| a);
                    if let Some(a) = action {
                        out.push(GamepadEvent::Action(a));
                    }
                }
                gilrs::EventType::AxisChanged(..) => self.active = Some(ev.id),
                _ => {}
            }
        }
        out
    }

    /// The active pad's name, if one is connected.
    pub fn active_name(&self) -> Option<String> {
        let (g, id) = (self.gilrs.as_ref()?, self.active?);
        let pad = g.gamepad(id);
        pad.is_connected().then(|| pad.name().to_owned())
    }

    /// The active pad's sticks through the mapping, or `None` with no pad (the caller holds).
    pub fn sticks(&self, settings: &GamepadSettings) -> Option<Sticks> {
        let (g, id) = (self.gilrs.as_ref()?, self.active?);
        let pad = g.gamepad(id);
        if !pad.is_connected() {
            return None;
        }
        Some(settings.axes.sticks(|a| pad.value(axis(a))))
    }
}
