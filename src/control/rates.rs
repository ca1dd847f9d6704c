//! Acro (rate) mode's stick shaping: Betaflight's "actual" rates.
//!
//! In acro a stick asks for a body rate; centred sticks ask for none (the drone keeps its
//! attitude, it does not level). Each axis has Betaflight's three numbers: the centre
//! sensitivity (the curve's slope at centre, deg/s per full stick), the max rate (deg/s at full
//! stick) and the expo (0..1, how much of the curve between is flattened toward the centre).

use serde::{Deserialize, Serialize};

/// Betaflight's "actual" rates of one axis (a file may give any subset; the rest keeps
/// Betaflight's defaults).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct AxisRates {
    /// Centre sensitivity: the slope of the curve at centre stick, deg/s per unit stick
    /// (Betaflight `rc_rate` × 10).
    pub center_dps: f32,
    /// Rate at full stick, deg/s (Betaflight `srate` × 10). Never below `center_dps` in
    /// effect: a smaller value gives a straight line of slope `center_dps`.
    pub max_dps: f32,
    /// Expo, 0..1 (Betaflight `expo` / 100): 0 keeps the curve between centre and max a
    /// quadratic blend, 1 pushes the extra rate out to the stick's end (x⁶).
    pub expo: f32,
}

impl AxisRates {
    /// Betaflight 4.3's defaults for the actual rates: 70 deg/s at centre, 670 deg/s at full
    /// stick, no expo.
    pub const BETAFLIGHT_DEFAULT: AxisRates = AxisRates {
        center_dps: 70.0,
        max_dps: 670.0,
        expo: 0.0,
    };

    /// The rate a stick (−1..1, clamped; non-finite reads as 0) asks for, deg/s
    /// (Betaflight `applyActualRates`):
    /// `x·centre + max(0, max − centre) · |x| · (x⁵·expo + x·(1 − expo))`.
    /// Odd in `x`, 0 at 0, ±`max_dps` at ±1, monotonic for expo in 0..1.
    pub fn rate_dps(&self, stick: f32) -> f32 {
        let x = if stick.is_finite() {
            stick.clamp(-1.0, 1.0)
        } else {
            0.0
        };
        let expo = self.expo.clamp(0.0, 1.0);
        let curved = x.abs() * (x.powi(5) * expo + x * (1.0 - expo));
        let stick_movement = (self.max_dps - self.center_dps).max(0.0);
        x * self.center_dps + stick_movement * curved
    }

    /// The stick (−1..1) that asks for `rate_dps`: the inverse of [`AxisRates::rate_dps`]
    /// (by bisection, to 1e-5 of stick), saturating at ±1 beyond the max rate. For pilots that
    /// think in rates (the bots flying acro).
    pub fn stick_for(&self, rate_dps: f32) -> f32 {
        if !rate_dps.is_finite() {
            return 0.0;
        }
        let target = rate_dps.abs();
        if target >= self.rate_dps(1.0) {
            return rate_dps.signum();
        }
        let (mut lo, mut hi) = (0.0f32, 1.0f32);
        while hi - lo > 1e-5 {
            let mid = 0.5 * (lo + hi);
            if self.rate_dps(mid) < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi) * rate_dps.signum()
    }

    /// True when every number is finite and within what Betaflight accepts (centre 10..2550,
    /// max 0..2550 deg/s, expo 0..1).
    pub fn is_valid(&self) -> bool {
        (10.0..=2550.0).contains(&self.center_dps)
            && (0.0..=2550.0).contains(&self.max_dps)
            && (0.0..=1.0).contains(&self.expo)
    }
}

impl Default for AxisRates {
    fn default() -> Self {
        Self::BETAFLIGHT_DEFAULT
    }
}

/// Acro mode's settings: the rates of each axis and air mode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct AcroRates {
    /// Roll (stick right = roll right).
    pub roll: AxisRates,
    /// Pitch (stick forward = nose down).
    pub pitch: AxisRates,
    /// Yaw (stick right = turn right, clockwise seen from above).
    pub yaw: AxisRates,
    /// Air mode: the mixer keeps full roll, pitch and yaw authority at zero throttle by raising
    /// the motors as needed (flips and dives at idle). Off, zero throttle means the motors at
    /// idle and whatever attitude control still fits under it.
    pub air_mode: bool,
}

impl Default for AcroRates {
    fn default() -> Self {
        Self {
            roll: AxisRates::BETAFLIGHT_DEFAULT,
            pitch: AxisRates::BETAFLIGHT_DEFAULT,
            yaw: AxisRates::BETAFLIGHT_DEFAULT,
            air_mode: true,
        }
    }
}

impl AcroRates {
    /// The body rates the sticks ask for, rad/s, in the sim's body frame (x forward, y left,
    /// z up): roll right (right side down) is a rotation about +x, pitch forward (nose down)
    /// about +y, a turn right (clockwise seen from above) about −z.
    pub fn body_rates_radps(&self, roll: f32, pitch: f32, yaw: f32) -> glam::Vec3 {
        glam::Vec3::new(
            self.roll.rate_dps(roll).to_radians(),
            self.pitch.rate_dps(pitch).to_radians(),
            -self.yaw.rate_dps(yaw).to_radians(),
        )
    }

    /// The first axis whose rates are out of range, by name, or `None` when all are valid.
    pub fn invalid_axis(&self) -> Option<&'static str> {
        [
            ("roll", self.roll),
            ("pitch", self.pitch),
            ("yaw", self.yaw),
        ]
        .into_iter()
        .find(|(_, r)| !r.is_valid())
        .map(|(n, _)| n)
    }

    /// True for the defaults (used to keep replay files of other modes unchanged).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Betaflight's formula written out independently, with its integer settings
    /// (`rc_rate`, `srate`, `expo` as the configurator shows them).
    fn betaflight(rc_rate: f32, srate: f32, expo_pct: f32, x: f32) -> f32 {
        let expof = expo_pct / 100.0;
        let expof = x.abs() * (x.powf(5.0) * expof + x * (1.0 - expof));
        let center = rc_rate * 10.0;
        let movement = (srate * 10.0 - center).max(0.0);
        x * center + movement * expof
    }

    #[test]
    fn the_curve_is_betaflights_actual_rates_at_many_points() {
        let cases = [
            (7.0, 67.0, 0.0),
            (7.0, 67.0, 54.0),
            (20.0, 80.0, 30.0),
            (10.0, 5.0, 0.0),
        ];
        for (rc, sr, ex) in cases {
            let r = AxisRates {
                center_dps: rc * 10.0,
                max_dps: sr * 10.0,
                expo: ex / 100.0,
            };
            for i in -20..=20 {
                let x = i as f32 / 20.0;
                let want = betaflight(rc, sr, ex, x);
                assert!(
                    (r.rate_dps(x) - want).abs() < 1e-3,
                    "{rc}/{sr}/{ex} at {x}: {} vs {want}",
                    r.rate_dps(x)
                );
            }
        }
        // Points worked by hand for the defaults (70 / 670 / 0): at half stick
        // 0.5·70 + 600·0.25 = 185 deg/s; full stick = 670.
        let d = AxisRates::BETAFLIGHT_DEFAULT;
        assert_eq!(d.rate_dps(0.0), 0.0);
        assert!((d.rate_dps(0.5) - 185.0).abs() < 1e-3);
        assert!((d.rate_dps(-1.0) + 670.0).abs() < 1e-3);
        // Expo 0.5 at half stick: 35 + 600·0.5·(0.03125·0.5 + 0.5·0.5) = 114.6875.
        let e = AxisRates { expo: 0.5, ..d };
        assert!((e.rate_dps(0.5) - 114.6875).abs() < 1e-3);
        // Centre sensitivity is the slope at centre.
        assert!((d.rate_dps(1e-3) / 1e-3 - 70.0).abs() < 1.0);
    }

    #[test]
    fn the_inverse_finds_the_stick_and_bad_sticks_read_as_centre() {
        let r = AxisRates {
            expo: 0.4,
            ..AxisRates::BETAFLIGHT_DEFAULT
        };
        for rate in [-600.0, -185.0, -3.0, 0.0, 10.0, 300.0, 669.0] {
            let s = r.stick_for(rate);
            assert!((r.rate_dps(s) - rate).abs() < 0.05, "{rate}: stick {s}");
        }
        assert_eq!(r.stick_for(5000.0), 1.0);
        assert_eq!(r.stick_for(-5000.0), -1.0);
        assert_eq!(r.rate_dps(f32::NAN), 0.0);
        assert_eq!(r.rate_dps(3.0), r.rate_dps(1.0));
    }
}
