//! Stick shaping and axis mapping: pure functions of raw axis values.

use crate::control::Sticks;
use serde::{Deserialize, Serialize};

/// How one raw axis value (−1..1) becomes a stick deflection: deadzone, then expo, then rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct StickShaping {
    /// Deflections below this (0..1) read as centred; the rest is rescaled to start at 0.
    pub deadzone: f32,
    /// Expo (0..1): 0 is linear, 1 is cubic; softens the centre without losing full deflection.
    pub expo: f32,
    /// Output at full deflection (0..1): lower rates tame a sensitive axis.
    pub rate: f32,
}

impl Default for StickShaping {
    fn default() -> Self {
        Self {
            deadzone: 0.06,
            expo: 0.3,
            rate: 1.0,
        }
    }
}

impl StickShaping {
    /// The shaped value of raw `x`; non-finite input reads as centred. Odd, monotonic, and
    /// maps ±1 to ±rate.
    pub fn apply(&self, x: f32) -> f32 {
        if !x.is_finite() {
            return 0.0;
        }
        let x = x.clamp(-1.0, 1.0);
        let dz = self.deadzone.clamp(0.0, 0.95);
        let mag = ((x.abs() - dz) / (1.0 - dz)).max(0.0);
        let e = self.expo.clamp(0.0, 1.0);
        let shaped = (1.0 - e) * mag + e * mag * mag * mag;
        (shaped * self.rate.clamp(0.0, 1.0)).copysign(x)
    }
}

/// A gamepad axis, named as gilrs names them (kept in settings files).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum PadAxis {
    /// Left stick, right +.
    LeftStickX,
    /// Left stick, up +.
    LeftStickY,
    /// Right stick, right +.
    RightStickX,
    /// Right stick, up +.
    RightStickY,
    /// Left trigger or a third axis.
    LeftZ,
    /// Right trigger or a fourth axis.
    RightZ,
}

impl PadAxis {
    /// Every axis, for menus.
    pub const ALL: [PadAxis; 6] = [
        PadAxis::LeftStickX,
        PadAxis::LeftStickY,
        PadAxis::RightStickX,
        PadAxis::RightStickY,
        PadAxis::LeftZ,
        PadAxis::RightZ,
    ];
}

/// A gamepad button (gilrs names).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum PadButton {
    /// A / cross.
    South,
    /// B / circle.
    East,
    /// Y / triangle.
    North,
    /// X / square.
    West,
    /// Start / options.
    Start,
    /// Select / back / share.
    Select,
    /// Left shoulder.
    LeftTrigger,
    /// Right shoulder.
    RightTrigger,
}

impl PadButton {
    /// Every button, for menus.
    pub const ALL: [PadButton; 8] = [
        PadButton::South,
        PadButton::East,
        PadButton::North,
        PadButton::West,
        PadButton::Start,
        PadButton::Select,
        PadButton::LeftTrigger,
        PadButton::RightTrigger,
    ];
}

/// One stick axis bound to a pad axis, optionally inverted, with its shaping.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AxisBinding {
    /// The pad axis read.
    pub axis: PadAxis,
    /// Negate the value (for pads or radios that report the other way).
    #[serde(default)]
    pub invert: bool,
    /// Deadzone, expo and rate.
    #[serde(default)]
    pub shaping: StickShaping,
}

impl AxisBinding {
    fn new(axis: PadAxis) -> Self {
        Self {
            axis,
            invert: false,
            shaping: StickShaping::default(),
        }
    }

    /// The shaped stick value from a reader of raw axis values.
    pub fn read(&self, raw: impl Fn(PadAxis) -> f32) -> f32 {
        let v = raw(self.axis);
        self.shaping.apply(if self.invert { -v } else { v })
    }
}

/// Which pad axis drives which stick.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AxisMap {
    /// Climb (+) / descend.
    pub throttle: AxisBinding,
    /// Turn right (+) / left.
    pub yaw: AxisBinding,
    /// Forward (+) / back.
    pub pitch: AxisBinding,
    /// Right (+) / left.
    pub roll: AxisBinding,
}

impl AxisMap {
    /// Mode 2, the common layout: left stick throttle (up/down) and yaw (left/right), right
    /// stick pitch (up/down) and roll (left/right).
    pub fn mode2() -> Self {
        Self {
            throttle: AxisBinding::new(PadAxis::LeftStickY),
            yaw: AxisBinding::new(PadAxis::LeftStickX),
            pitch: AxisBinding::new(PadAxis::RightStickY),
            roll: AxisBinding::new(PadAxis::RightStickX),
        }
    }

    /// Mode 1: left stick pitch and yaw, right stick throttle and roll.
    pub fn mode1() -> Self {
        Self {
            throttle: AxisBinding::new(PadAxis::RightStickY),
            yaw: AxisBinding::new(PadAxis::LeftStickX),
            pitch: AxisBinding::new(PadAxis::LeftStickY),
            roll: AxisBinding::new(PadAxis::RightStickX),
        }
    }

    /// The sticks for the raw axis values `raw` returns.
    pub fn sticks(&self, raw: impl Fn(PadAxis) -> f32 + Copy) -> Sticks {
        Sticks {
            roll: self.roll.read(raw),
            pitch: self.pitch.read(raw),
            yaw: self.yaw.read(raw),
            throttle: self.throttle.read(raw),
        }
    }
}

impl Default for AxisMap {
    fn default() -> Self {
        Self::mode2()
    }
}

/// Which pad button does what.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ButtonMap {
    /// Arm + take off / land + disarm.
    pub arm: PadButton,
    /// Pause.
    pub pause: PadButton,
    /// Restart the attempt.
    pub reset: PadButton,
    /// Next camera.
    pub camera: PadButton,
}

impl Default for ButtonMap {
    fn default() -> Self {
        Self {
            arm: PadButton::South,
            pause: PadButton::Start,
            reset: PadButton::Select,
            camera: PadButton::North,
        }
    }
}

/// Everything about gamepads a pilot can set.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct GamepadSettings {
    /// Axis assignment and shaping.
    pub axes: AxisMap,
    /// Button assignment.
    pub buttons: ButtonMap,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deadzone_reads_small_deflections_as_centre_and_keeps_full_deflection() {
        let s = StickShaping {
            deadzone: 0.1,
            expo: 0.0,
            rate: 1.0,
        };
        assert_eq!(s.apply(0.05), 0.0);
        assert_eq!(s.apply(-0.1), 0.0);
        assert!(
            (s.apply(0.55) - 0.5).abs() < 1e-6,
            "rescaled past the deadzone"
        );
        assert_eq!(s.apply(1.0), 1.0);
        assert_eq!(s.apply(-1.0), -1.0);
        assert_eq!(s.apply(3.0), 1.0, "clamped");
        assert_eq!(s.apply(f32::NAN), 0.0);
    }

    #[test]
    fn expo_softens_the_centre_but_not_the_ends_and_stays_monotonic() {
        let lin = StickShaping {
            deadzone: 0.0,
            expo: 0.0,
            rate: 1.0,
        };
        let expo = StickShaping { expo: 0.6, ..lin };
        assert!(expo.apply(0.3) < lin.apply(0.3) * 0.7);
        assert_eq!(expo.apply(1.0), 1.0);
        assert!((expo.apply(-0.3) + expo.apply(0.3)).abs() < 1e-7, "odd");
        let mut last = -1.0f32;
        for i in 0..=200 {
            let y = expo.apply(-1.0 + i as f32 * 0.01);
            assert!(y >= last - 1e-7, "monotonic");
            last = y;
        }
        let tame = StickShaping { rate: 0.5, ..lin };
        assert_eq!(tame.apply(1.0), 0.5);
    }

    #[test]
    fn mode2_puts_throttle_and_yaw_on_the_left_stick() {
        let map = AxisMap {
            throttle: AxisBinding {
                shaping: StickShaping {
                    deadzone: 0.0,
                    expo: 0.0,
                    rate: 1.0,
                },
                ..AxisBinding::new(PadAxis::LeftStickY)
            },
            ..AxisMap::mode2()
        };
        let left_up = |a: PadAxis| if a == PadAxis::LeftStickY { 0.8 } else { 0.0 };
        let s = map.sticks(left_up);
        assert!((s.throttle - 0.8).abs() < 1e-6);
        assert_eq!((s.pitch, s.roll, s.yaw), (0.0, 0.0, 0.0));
        let right_full = |a: PadAxis| match a {
            PadAxis::RightStickX => 1.0,
            PadAxis::RightStickY => -1.0,
            _ => 0.0,
        };
        let s = map.sticks(right_full);
        assert_eq!((s.roll, s.pitch, s.throttle), (1.0, -1.0, 0.0));
        // Mode 1 reads the left stick's vertical axis as pitch instead.
        assert_eq!(
            AxisMap::mode1().sticks(left_up).pitch,
            AxisMap::mode1().pitch.shaping.apply(0.8)
        );
    }

    #[test]
    fn an_inverted_binding_negates_before_shaping() {
        let b = AxisBinding {
            invert: true,
            ..AxisBinding::new(PadAxis::RightStickY)
        };
        assert_eq!(b.read(|_| 1.0), -1.0);
        assert_eq!(b.read(|_| 0.02), 0.0);
    }
}
