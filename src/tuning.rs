//! Every number that tunes eye control, in one place: how a frame is classified, how the
//! stream of readings is filtered, the failsafes, how strongly each action moves the drone, and
//! how a calibration runs. The defaults are the values the paper's pipeline was tuned with;
//! `settings.ron` may override any subset (every struct is `#[serde(default)]`, so a missing
//! field keeps its default, and an unknown one is an error that says which).
//!
//! Each field carries its unit in its name (`_s`, `_deg`, `_sd`) or in its doc. This module
//! knows nothing of the gaze pipeline or the game: they read it, never the reverse.
//!
//! ```ron
//! tuning: (
//!     filter: (dwell_s: 0.2),
//!     failsafe: (land_after_s: 5.0),
//! ),
//! ```

use crate::control::ActionMagnitudes;
use serde::{Deserialize, Serialize};

/// All eye-control tuning. `Tuning::default()` is what the game and the command line use
/// unless the settings say otherwise.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Tuning {
    /// How one frame's features become a reading.
    pub classifier: ClassifierTuning,
    /// How the stream of readings becomes the action flown.
    pub filter: FilterTuning,
    /// What the drone does when the eye cannot fly it.
    pub failsafe: FailsafeTuning,
    /// How far each action deflects the sticks.
    pub actions: ActionMagnitudes,
    /// How a calibration runs.
    pub calibration: CalibrationTuning,
}

/// Thresholds of the per-frame classifier: when the nearest calibrated action is not trusted
/// and the frame reads as `center` instead.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ClassifierTuning {
    /// The nearest action farther than this, in (floored) standard deviations of its
    /// calibration → `center` ("too far").
    pub reject_distance_sd: f32,
    /// The second-nearest action less than this much farther than the nearest → `center`
    /// ("ambiguous"), in pooled standard deviations. (A ratio of distances, used before,
    /// rejected most frames: offsets in the other features inflate both distances alike.)
    pub ambiguity_margin_sd: f32,
    /// Head yaw or pitch further than this from the calibrated pose → no gaze reading
    /// (`center`, "head moved"), degrees.
    pub max_head_turn_deg: f32,
    /// Gaze relative to the screen is head pose + eye-in-head: how much the features move
    /// per radian of head yaw and pitch away from the calibrated pose while the eyes stay on
    /// the same point (they counter-rotate), so that it can be taken out. Measured on the
    /// virtual pilot (`src/virtual_pilot/`); all zero turns it off.
    pub pose: PoseCompensation,
}

/// The feature shifts a head turn causes while the eyes keep looking at the same point, per
/// radian of the measured head yaw and pitch ([`crate::gaze::Features`]' `head_yaw`,
/// `head_pitch`) away from the calibrated pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PoseCompensation {
    /// `horizontal` (eye widths) per radian of head yaw.
    pub horizontal_per_yaw_rad: f32,
    /// `vertical` (eye widths) per radian of head pitch.
    pub vertical_per_pitch_rad: f32,
    /// `brow` (eye-corner distances) per radian of head pitch.
    pub brow_per_pitch_rad: f32,
    /// `openness` (eye widths) per radian of head pitch.
    pub openness_per_pitch_rad: f32,
}

impl Default for PoseCompensation {
    /// Measured on the virtual pilot's canonical face: the head turned ±10° and tilted ±10°
    /// while looking at the screen's centre (`tests/virtual_pilot.rs` checks the sign).
    fn default() -> Self {
        Self {
            horizontal_per_yaw_rad: -0.45,
            vertical_per_pitch_rad: 0.124,
            brow_per_pitch_rad: -0.128,
            openness_per_pitch_rad: 0.06,
        }
    }
}

impl Default for ClassifierTuning {
    fn default() -> Self {
        Self {
            reject_distance_sd: 12.0,
            ambiguity_margin_sd: 0.5,
            max_head_turn_deg: 20.0,
            pose: PoseCompensation::default(),
        }
    }
}

/// Timing of the temporal filter over frame readings. Times are on the frame source's clock.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FilterTuning {
    /// A new action must be read this long before it is output, s (the latency it adds).
    pub dwell_s: f64,
    /// `raise` must be read this long before it is output, s: the drone never lands by
    /// accident.
    pub raise_hold_s: f64,
    /// Eyes closed for less than this are a blink and change nothing, s; longer, the output
    /// goes to `center`.
    pub blink_max_s: f64,
    /// The output falls back to `center` when it has not been read for this long, s: readings
    /// that alternate between other actions never hold an old action (a yaw, say) on.
    pub fallback_s: f64,
}

impl Default for FilterTuning {
    fn default() -> Self {
        Self {
            dwell_s: 0.15,
            raise_hold_s: 0.7,
            blink_max_s: 0.4,
            fallback_s: 0.5,
        }
    }
}

/// The failsafes between the eye and the drone. Times are game (sim) time: a paused game
/// does not count.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FailsafeTuning {
    /// No face (or no fresh message) for this long while airborne → land, s. Before that the
    /// drone holds.
    pub land_after_s: f64,
    /// A message older than this counts as none (the link stalled), s.
    pub stale_after_s: f64,
    /// A gamepad stick deflected beyond this fraction of full stick (0..1) takes over.
    pub takeover_deflection: f32,
    /// The gamepad keeps control this long after its sticks centre, s.
    pub takeover_hold_s: f64,
}

impl Default for FailsafeTuning {
    fn default() -> Self {
        Self {
            land_after_s: 3.0,
            stale_after_s: 0.5,
            takeover_deflection: 0.2,
            takeover_hold_s: 2.0,
        }
    }
}

/// How a calibration runs (the paper's Algorithm 1): for each action a settle time, then a
/// number of frames captured.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CalibrationTuning {
    /// Time to get into each action before its frames are captured, s.
    pub settle_s: f64,
    /// Frames captured per action (at least 2 are used).
    pub frames_per_action: usize,
}

impl Default for CalibrationTuning {
    fn default() -> Self {
        Self {
            settle_s: 2.0,
            frames_per_action: 30,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_subset_overrides_and_the_rest_keeps_its_defaults() {
        let t: Tuning = ron::from_str("(filter: (dwell_s: 0.2), failsafe: (land_after_s: 5.0))")
            .expect("parses");
        assert_eq!(t.filter.dwell_s, 0.2);
        assert_eq!(t.filter.raise_hold_s, FilterTuning::default().raise_hold_s);
        assert_eq!(t.failsafe.land_after_s, 5.0);
        assert_eq!(t.classifier, ClassifierTuning::default());
        assert_eq!(t.calibration, CalibrationTuning::default());
        assert!(ron::from_str::<Tuning>("(filter: (dwel_s: 0.2))").is_err());
    }

    #[test]
    fn the_defaults_are_the_documented_values_and_round_trip() {
        let t = Tuning::default();
        assert_eq!(
            (
                t.classifier.reject_distance_sd,
                t.classifier.ambiguity_margin_sd,
                t.classifier.max_head_turn_deg
            ),
            (12.0, 0.5, 20.0)
        );
        assert_eq!(
            (
                t.filter.dwell_s,
                t.filter.raise_hold_s,
                t.filter.blink_max_s,
                t.filter.fallback_s
            ),
            (0.15, 0.7, 0.4, 0.5)
        );
        assert_eq!(
            (
                t.failsafe.land_after_s,
                t.failsafe.stale_after_s,
                t.failsafe.takeover_deflection,
                t.failsafe.takeover_hold_s
            ),
            (3.0, 0.5, 0.2, 2.0)
        );
        assert_eq!(
            (t.calibration.settle_s, t.calibration.frames_per_action),
            (2.0, 30)
        );
        assert_eq!(t.actions, ActionMagnitudes::default());
        let text = ron::ser::to_string_pretty(&t, ron::ser::PrettyConfig::default()).unwrap();
        assert_eq!(ron::from_str::<Tuning>(&text).unwrap(), t);
    }
}
