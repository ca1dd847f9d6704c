//! The keyboard as a stick: Mode 2 on two hands, with a ramp so taps are gentle and holds reach
//! the set deflection.

use super::UiAction;
use crate::control::Sticks;
use serde::{Deserialize, Serialize};
use winit::keyboard::KeyCode;

/// The key bindings, shown on screen: (keys, what they do).
pub const KEY_HELP: [(&str, &str); 10] = [
    ("W / S", "throttle: climb / descend"),
    ("A / D", "yaw: turn left / right"),
    ("↑ / ↓", "pitch: forward / back"),
    ("← / →", "roll: left / right"),
    ("Space", "arm + take off / land + disarm"),
    ("Shift (hold)", "full deflection"),
    ("C", "next camera"),
    ("Esc / P", "pause"),
    ("R", "restart the attempt"),
    ("F11", "fullscreen"),
];

/// The button a key stands for, as [`KEY_HELP`] lists them (Space arm, Esc / P pause, R
/// restart, C camera); `None` for the stick keys and the rest. F11 (fullscreen) belongs to the
/// window, not to the game.
pub fn key_action(code: KeyCode) -> Option<UiAction> {
    match code {
        KeyCode::Space => Some(UiAction::ToggleArm),
        KeyCode::Escape | KeyCode::KeyP => Some(UiAction::Pause),
        KeyCode::KeyR => Some(UiAction::Reset),
        KeyCode::KeyC => Some(UiAction::NextCamera),
        _ => None,
    }
}

/// Keyboard stick feel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct KeyboardSettings {
    /// Deflection of a held key (0..1); Shift gives full deflection.
    pub deflection: f32,
    /// How fast a stick moves towards its key's deflection, full scale per second.
    pub ramp_per_s: f32,
}

impl Default for KeyboardSettings {
    fn default() -> Self {
        Self {
            deflection: 0.6,
            ramp_per_s: 4.0,
        }
    }
}

/// Keys held now and the ramped sticks they give.
#[derive(Debug, Clone, Default)]
pub struct KeyboardSticks {
    held: Vec<KeyCode>,
    sticks: Sticks,
}

impl KeyboardSticks {
    /// Records a key going down or up.
    pub fn key(&mut self, code: KeyCode, pressed: bool) {
        self.held.retain(|&k| k != code);
        if pressed {
            self.held.push(code);
        }
    }

    /// Releases every key (the window lost focus).
    pub fn release_all(&mut self) {
        self.held.clear();
    }

    /// The deflections the held keys ask for.
    pub fn target(&self, settings: &KeyboardSettings) -> Sticks {
        let down = |k| self.held.contains(&k);
        let full = down(KeyCode::ShiftLeft) || down(KeyCode::ShiftRight);
        let d = if full {
            1.0
        } else {
            settings.deflection.clamp(0.0, 1.0)
        };
        let axis = |pos, neg| (down(pos) as i32 - down(neg) as i32) as f32 * d;
        Sticks {
            roll: axis(KeyCode::ArrowRight, KeyCode::ArrowLeft),
            pitch: axis(KeyCode::ArrowUp, KeyCode::ArrowDown),
            yaw: axis(KeyCode::KeyD, KeyCode::KeyA),
            throttle: axis(KeyCode::KeyW, KeyCode::KeyS),
        }
    }

    /// Moves the sticks towards the target by at most `ramp_per_s × dt_s` per axis and returns
    /// them.
    pub fn update(&mut self, dt_s: f32, settings: &KeyboardSettings) -> Sticks {
        let t = self.target(settings);
        let step = settings.ramp_per_s.max(0.0) * dt_s.max(0.0);
        let ramp = |v: f32, to: f32| v + (to - v).clamp(-step, step);
        self.sticks = Sticks {
            roll: ramp(self.sticks.roll, t.roll),
            pitch: ramp(self.sticks.pitch, t.pitch),
            yaw: ramp(self.sticks.yaw, t.yaw),
            throttle: ramp(self.sticks.throttle, t.throttle),
        };
        self.sticks
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn held_keys_ramp_to_their_deflection_and_back() {
        let s = KeyboardSettings::default();
        let mut k = KeyboardSticks::default();
        k.key(KeyCode::ArrowUp, true);
        k.key(KeyCode::KeyA, true);
        let first = k.update(0.05, &s);
        assert!((first.pitch - 0.2).abs() < 1e-6, "{first:?}");
        assert!((first.yaw + 0.2).abs() < 1e-6);
        let held = k.update(1.0, &s);
        assert_eq!((held.pitch, held.yaw), (0.6, -0.6));
        k.key(KeyCode::ShiftLeft, true);
        assert_eq!(k.update(1.0, &s).pitch, 1.0);
        k.release_all();
        assert!(k.update(1.0, &s).is_centered(0.0));
    }

    #[test]
    fn opposite_keys_cancel() {
        let mut k = KeyboardSticks::default();
        k.key(KeyCode::KeyW, true);
        k.key(KeyCode::KeyS, true);
        assert_eq!(k.target(&KeyboardSettings::default()).throttle, 0.0);
        k.key(KeyCode::KeyS, false);
        assert!(k.target(&KeyboardSettings::default()).throttle > 0.0);
    }
}
