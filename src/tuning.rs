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
//!     filter: (window_s: 0.4),
//!     failsafe: (land_after_s: 5.0),
//! ),
//! ```

use crate::control::ActionMagnitudes;
use crate::gaze::LandmarkModel;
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
    /// The nearest action farther than this → `center` ("too far"), in the classifier's
    /// standard deviations (the calibrated spread, floored, with [`Self::nuisance_sd`]).
    pub reject_distance_sd: f32,
    /// The second-nearest action less than this much farther than the nearest → `center`
    /// ("ambiguous"), in the classifier's standard deviations: a tie. (A ratio of distances,
    /// used before, rejected most frames; a margin of half a standard deviation turned 3 % of
    /// posed frames that were read right into `center`.)
    pub ambiguity_margin_sd: f32,
    /// The margin a `raise` must win by instead, in the same standard deviations: a raise
    /// lands and disarms the drone, so a frame between `raise` and another action (a `wide`
    /// with the head turned, a `center` of a person whose brows lift little) reads `center`
    /// rather than `raise`. Chosen on the virtual persons the pose compensation was fitted
    /// on (101–116): 0.5 keeps 93 % of their raise frames read as raise and drops 65 % of the
    /// frames wrongly read as raise (`scripts/gaze/classifier_trials.py`).
    pub raise_margin_sd: f32,
    /// Head yaw or pitch further than this from the calibrated pose → no gaze reading
    /// (`center`, "head moved"), degrees.
    pub max_head_turn_deg: f32,
    /// How the features of the face mesh and iris models move with the head.
    pub face_mesh_and_iris: LandmarkFit,
    /// How the features of the single face mesh with attention move with the head: its
    /// landmarks are its own, so it has its own fit.
    pub face_mesh_with_attention: LandmarkFit,
}

impl ClassifierTuning {
    /// The fit for features measured on `model`'s landmarks.
    pub fn fit(&self, model: LandmarkModel) -> &LandmarkFit {
        match model {
            LandmarkModel::FaceMeshAndIris => &self.face_mesh_and_iris,
            LandmarkModel::FaceMeshWithAttention => &self.face_mesh_with_attention,
        }
    }
}

/// How one landmark model's features move with the head and how steady they are beyond what a
/// frontal calibration sees: fitted on virtual persons 101–116 (`scripts/gaze/fit_pose.py`).
/// A fit is one whole: `settings.ron` gives all its fields or none (no field of one model's
/// fit is filled in from another's).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LandmarkFit {
    /// Gaze relative to the screen is head pose + eye-in-head: how the features move when the
    /// head turns away from the calibrated pose while the eyes stay on the same point (they
    /// counter-rotate), so that it can be taken out. All zero turns it off. For the face-mesh
    /// view (`Features::vector`).
    pub pose: PoseCompensation,
    /// The same for the eye view (`Features::eye_vector`: the iris against the eye model's
    /// own eye corners), whose features move differently with the head.
    pub eye_pose: PoseCompensation,
    /// The features' spread under head pose, distance, light and noise beyond what a frontal
    /// calibration sees (horizontal, vertical, openness in eye widths; brow in eye-corner
    /// distances): added in quadrature to the calibrated spread, so that distances weigh each
    /// feature by how steady it really is. Measured on the virtual pilot: the residual spread
    /// of compensated features on the fitting persons, the grid value that reads them best.
    pub nuisance_sd: [f32; 4],
    /// Openness below which the eye counts as closed, as a share of the calibrated squint's
    /// (`Classifier::closed_openness`). The iris model's lids read a closed eye at about half
    /// a squint: 0.7 flags 68 % of the fitting persons' blink frames (upper lid under 0.3)
    /// and 0.6 % of their open ones. The single model's lids close further on a blink but
    /// also narrow with the eye turned far right: 0.4 flags 73 % of the blink frames and
    /// 0.6 % of the open ones, where 0.7 flagged 13.5 % of the held far-right frames.
    pub closed_of_squint: f32,
}

impl LandmarkFit {
    /// The face mesh and iris models' fit.
    pub fn face_mesh_and_iris() -> Self {
        Self {
            pose: PoseCompensation::mesh(),
            eye_pose: PoseCompensation::eye(),
            nuisance_sd: [0.02, 0.02, 0.01, 0.003],
            closed_of_squint: 0.7,
        }
    }

    /// The single face mesh with attention's fit (`scripts/gaze/two_views.py --prefix
    /// ATTENTION_` on persons 101–116 read with `--engine litert-one`).
    pub fn attention() -> Self {
        Self {
            pose: PoseCompensation {
                horizontal: COEF_ATTENTION_HORIZONTAL,
                vertical: COEF_ATTENTION_VERTICAL,
                openness: COEF_ATTENTION_OPENNESS,
                brow: COEF_ATTENTION_BROW,
            },
            eye_pose: PoseCompensation {
                horizontal: COEF_ATTENTION_EYE_HORIZONTAL,
                vertical: COEF_ATTENTION_EYE_VERTICAL,
                openness: COEF_ATTENTION_EYE_OPENNESS,
                brow: COEF_ATTENTION_EYE_BROW,
            },
            nuisance_sd: ATTENTION_NUISANCE_SD,
            closed_of_squint: 0.4,
        }
    }
}

/// Number of terms in the pose compensation ([`PoseCompensation::terms`]).
pub const POSE_TERMS: usize = 11;

/// How each classifier feature shifts with a head turn while the eyes keep looking at the
/// same point: per feature, a weight on each of [`PoseCompensation::terms`]. The shift depends
/// on where the eye looks (an eye turned far to one side moves differently from one at the
/// centre), hence the products with the features. A linear model, small enough to read and
/// fitted by least squares (`scripts/gaze/fit_pose.py` on `gazerace gaze eval --frames`); in
/// `settings.ron`, all four rows or none.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseCompensation {
    /// Weights of `horizontal`'s shift (eye widths).
    pub horizontal: [f32; POSE_TERMS],
    /// Weights of `vertical`'s shift (eye widths).
    pub vertical: [f32; POSE_TERMS],
    /// Weights of `openness`'s shift (eye widths).
    pub openness: [f32; POSE_TERMS],
    /// Weights of `brow`'s shift (eye-corner distances).
    pub brow: [f32; POSE_TERMS],
}

impl PoseCompensation {
    /// The terms for a head turned `yaw_rad`, `pitch_rad` from the calibrated pose, with
    /// features `x` minus the calibrated `center`'s (horizontal, vertical, openness, brow), in
    /// this order: yaw, pitch, yaw·horizontal, pitch·horizontal, yaw·vertical, pitch·vertical,
    /// yaw², pitch², yaw·pitch, yaw·openness, pitch·openness.
    pub fn terms(yaw_rad: f32, pitch_rad: f32, x: [f32; 4]) -> [f32; POSE_TERMS] {
        let (y, p) = (yaw_rad, pitch_rad);
        [
            y,
            p,
            y * x[0],
            p * x[0],
            y * x[1],
            p * x[1],
            y * y,
            p * p,
            y * p,
            y * x[2],
            p * x[2],
        ]
    }

    /// The shift of each feature (horizontal, vertical, openness, brow) for `terms`.
    pub fn shift(&self, terms: &[f32; POSE_TERMS]) -> [f32; 4] {
        let dot = |w: &[f32; POSE_TERMS]| w.iter().zip(terms).map(|(a, b)| a * b).sum::<f32>();
        [
            dot(&self.horizontal),
            dot(&self.vertical),
            dot(&self.openness),
            dot(&self.brow),
        ]
    }
}

impl PoseCompensation {
    /// The face mesh and iris models' face-mesh view ([`LandmarkFit::pose`]): fitted on
    /// virtual persons 101–116 (6 blocks each with the head within ±10°, 35–70 cm, light and
    /// noise varied; calibrated frontally) as December 15's renderer drew them, and measured
    /// on persons 1–25, who were not in the fit (README, "Virtual pilot").
    pub fn mesh() -> Self {
        Self {
            horizontal: COEF_HORIZONTAL,
            vertical: COEF_VERTICAL,
            openness: COEF_OPENNESS,
            brow: COEF_BROW,
        }
    }

    /// Their eye view's ([`LandmarkFit::eye_pose`]): fitted as [`PoseCompensation::mesh`]
    /// was, on the same persons as December 23's renderer draws them
    /// (`scripts/gaze/fit_pose.py --eye`).
    pub fn eye() -> Self {
        Self {
            horizontal: COEF_EYE_HORIZONTAL,
            vertical: COEF_EYE_VERTICAL,
            openness: COEF_EYE_OPENNESS,
            brow: COEF_EYE_BROW,
        }
    }
}

// Written by `scripts/gaze/fit_pose.py` (its docstring says how the frames were made).
const COEF_HORIZONTAL: [f32; POSE_TERMS] = [
    -0.2905, 0.04301, -0.3514, -0.1776, 0.6387, 0.5058, 0.1628, 0.1086, -0.2691, -0.498, 0.1248,
];
const COEF_VERTICAL: [f32; POSE_TERMS] = [
    0.1433, 0.1123, -0.05587, 0.1631, -1.85, -0.2651, 1.35, 0.3695, 0.3025, 0.242, 0.4261,
];
const COEF_OPENNESS: [f32; POSE_TERMS] = [
    -0.06389, 0.0182, 0.2002, 0.1512, -0.02225, -0.659, -0.002276, -0.04153, 0.04224, -0.4702,
    -0.3219,
];
const COEF_BROW: [f32; POSE_TERMS] = [
    0.1161, -0.1129, -0.04515, -0.02872, -0.2277, -0.4121, 0.2325, 0.0319, 0.3755, 0.1087, -0.04518,
];

// Written by `scripts/gaze/fit_pose.py --eye`.
const COEF_EYE_HORIZONTAL: [f32; POSE_TERMS] = [
    -0.2636, -0.005785, -0.5084, -0.5242, 1.27, 0.3894, -0.1479, 0.02097, -0.3968, 0.3668, -0.4076,
];
const COEF_EYE_VERTICAL: [f32; POSE_TERMS] = [
    0.04971, 0.04548, -0.05756, 0.2011, -0.4416, 0.05149, 0.4168, 0.1953, 0.1293, 0.137, 0.4102,
];
const COEF_EYE_OPENNESS: [f32; POSE_TERMS] = [
    -0.06565, 0.01457, 0.2512, 0.1959, -0.1021, -0.8297, 0.02989, -0.06932, 0.05251, -0.4802,
    -0.3078,
];
const COEF_EYE_BROW: [f32; POSE_TERMS] = [
    0.113, -0.1148, -0.04799, -0.008857, -0.164, -0.3993, 0.2361, 0.009582, 0.3589, 0.1397, -0.0116,
];

// Written by `scripts/gaze/two_views.py --prefix ATTENTION_` (the single face mesh with
// attention; its docstring says how the frames were made).
const COEF_ATTENTION_HORIZONTAL: [f32; POSE_TERMS] = [
    -0.4713, 0.0268, -0.2243, -0.19, -0.4682, 0.4298, 0.2739, 0.285, -0.3067, -0.9047, -0.1771,
];
const COEF_ATTENTION_VERTICAL: [f32; POSE_TERMS] = [
    0.05423, 0.009139, 0.009488, 0.2905, -0.6277, 0.4668, 0.7298, 0.4278, -0.03468, -0.0725, 0.3305,
];
const COEF_ATTENTION_OPENNESS: [f32; POSE_TERMS] = [
    -0.1006, 0.02937, 0.3738, -0.09262, 0.05256, -1.529, 0.4786, 0.05095, -0.1025, -0.03878,
    -0.9852,
];
const COEF_ATTENTION_BROW: [f32; POSE_TERMS] = [
    0.09695, -0.1555, -0.03983, -0.05077, -0.01151, -0.4335, -0.06382, -0.2187, 0.2201, 0.07406,
    -0.3093,
];
const COEF_ATTENTION_EYE_HORIZONTAL: [f32; POSE_TERMS] = [
    -0.2414, -0.04151, -0.08578, -0.1922, -0.4365, -0.1104, 0.1526, 0.03133, -0.09375, -0.2941,
    0.009244,
];
const COEF_ATTENTION_EYE_VERTICAL: [f32; POSE_TERMS] = [
    -0.000283, 0.06828, -0.1785, 0.1615, 0.1607, -0.6727, 0.1524, 0.1825, -0.02495, -0.2355, 0.2693,
];
const COEF_ATTENTION_EYE_OPENNESS: [f32; POSE_TERMS] = [
    -0.1059, 0.0151, 0.3971, 0.08049, 0.4385, -1.94, 0.4308, 0.1496, -0.09055, -0.01279, -0.8862,
];
const COEF_ATTENTION_EYE_BROW: [f32; POSE_TERMS] = [
    0.09669, -0.1593, -0.03076, 0.02785, -0.09685, -0.7522, -0.04128, -0.1803, 0.2418, 0.08365,
    -0.2916,
];
const ATTENTION_NUISANCE_SD: [f32; 4] = [0.03, 0.02, 0.02, 0.006];

impl Default for ClassifierTuning {
    fn default() -> Self {
        Self {
            reject_distance_sd: 8.0,
            ambiguity_margin_sd: 0.05,
            raise_margin_sd: 0.5,
            max_head_turn_deg: 20.0,
            face_mesh_and_iris: LandmarkFit::face_mesh_and_iris(),
            face_mesh_with_attention: LandmarkFit::attention(),
        }
    }
}

/// Timing of the temporal filter over frame readings. Times are on the frame source's clock.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FilterTuning {
    /// The output is the action that wins the vote over the frames of the last `window_s`
    /// seconds (`center` when none does): a new action takes over after about `vote_share` of
    /// the window (the latency it adds), and a few misread frames change nothing.
    pub window_s: f64,
    /// The vote: the action read on the most of the window's clear readings wins when that is
    /// more than this share of them (0.5 = a majority). Frames read as ambiguous between two
    /// actions do not vote; when they are half the window or more, nobody wins. Below 0.5 two
    /// actions can both pass it: the one flown already, then `center`, then the first in
    /// `GazeAction::ALL` wins the tie. 0.4 was chosen on the fitting persons 101-116 (filtered
    /// posed accuracy 93.9 -> 94.7 %, no false raise; `scripts/gaze/filter_trials.py`).
    pub vote_share: f64,
    /// `raise` must be read this long before it is output, s: the drone never lands by
    /// accident.
    pub raise_hold_s: f64,
    /// Eyes closed for less than this are a blink and change nothing, s; longer, the output
    /// goes to `center`.
    pub blink_max_s: f64,
}

impl Default for FilterTuning {
    fn default() -> Self {
        Self {
            window_s: 0.3,
            vote_share: 0.4,
            raise_hold_s: 0.7,
            blink_max_s: 0.4,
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
        let t: Tuning = ron::from_str("(filter: (window_s: 0.4), failsafe: (land_after_s: 5.0))")
            .expect("parses");
        assert_eq!(t.filter.window_s, 0.4);
        assert_eq!(t.filter.raise_hold_s, FilterTuning::default().raise_hold_s);
        assert_eq!(t.failsafe.land_after_s, 5.0);
        assert_eq!(t.classifier, ClassifierTuning::default());
        assert_eq!(t.calibration, CalibrationTuning::default());
        assert!(ron::from_str::<Tuning>("(filter: (dwell_s: 0.2))").is_err());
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
            (8.0, 0.05, 20.0)
        );
        assert_eq!(
            (
                t.filter.window_s,
                t.filter.vote_share,
                t.filter.raise_hold_s,
                t.filter.blink_max_s
            ),
            (0.3, 0.4, 0.7, 0.4)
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

    #[test]
    fn each_landmark_model_has_its_own_fit_and_a_fit_is_given_whole() {
        use crate::gaze::LandmarkModel;
        let c = ClassifierTuning::default();
        assert_eq!(
            *c.fit(LandmarkModel::FaceMeshAndIris),
            LandmarkFit::face_mesh_and_iris()
        );
        assert_eq!(
            *c.fit(LandmarkModel::FaceMeshWithAttention),
            LandmarkFit::attention()
        );
        assert_ne!(LandmarkFit::face_mesh_and_iris(), LandmarkFit::attention());
        // A fit with fields missing would mix two models' numbers: it is an error that names
        // the missing field, not one filled in from the other model.
        let err = ron::from_str::<ClassifierTuning>(
            "(face_mesh_with_attention: (nuisance_sd: (0.1, 0.1, 0.1, 0.1)))",
        )
        .unwrap_err();
        assert!(err.to_string().contains("pose"), "{err}");
        // The rest of the classifier's tuning still overrides piecewise.
        let t: ClassifierTuning = ron::from_str("(raise_margin_sd: 1.0)").unwrap();
        assert_eq!(t.raise_margin_sd, 1.0);
        assert_eq!(t.face_mesh_with_attention, LandmarkFit::attention());
    }
}
