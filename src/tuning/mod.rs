//! Every number that tunes eye control, in one place: how a frame is classified, how the
//! stream of readings is filtered, the failsafes, how strongly each action moves the drone, and
//! how a calibration runs. The defaults are the values the paper's pipeline was tuned with;
//! `settings.ron` may override any subset (a missing field keeps its default, and an unknown
//! one is an error that says which) — but a landmark model's fit ([`LandmarkFit`]) and a pose
//! compensation are fitted wholes, given with all their fields or not at all. The fits are
//! written to a settings file only where they differ from the defaults, so that a later refit
//! reaches a pilot whose file was saved before.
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
use fits::*;
use serde::{Deserialize, Serialize};

mod fits;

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
#[serde(from = "ClassifierTuningFile")]
pub struct ClassifierTuning {
    /// The nearest action farther than this → `center` ("too far"), in the classifier's
    /// standard deviations (the calibrated spread, floored, with [`LandmarkFit::nuisance_sd`]).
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
    #[serde(skip_serializing_if = "LandmarkFit::is_face_mesh_and_iris")]
    pub face_mesh_and_iris: LandmarkFit,
    /// How the features of the single face mesh with attention move with the head: its
    /// landmarks are its own, so it has its own fit.
    #[serde(skip_serializing_if = "LandmarkFit::is_attention")]
    pub face_mesh_with_attention: LandmarkFit,
}

/// [`ClassifierTuning`] as `settings.ron` holds it. Files saved before December 24 also have
/// the face mesh and iris models' fit at the top level (`pose`, `eye_pose`, `nuisance_sd`):
/// they are accepted and not used. `Settings::save` wrote the defaults of its day there, not a
/// pilot's choice, and a fit belongs to the features it was made on: the crops changed that
/// day (`crate::gaze::crop`) and both fits were refitted, so an old one would be wrong now.
#[derive(Deserialize)]
#[serde(default, deny_unknown_fields)]
struct ClassifierTuningFile {
    reject_distance_sd: f32,
    ambiguity_margin_sd: f32,
    raise_margin_sd: f32,
    max_head_turn_deg: f32,
    face_mesh_and_iris: LandmarkFit,
    face_mesh_with_attention: LandmarkFit,
    pose: serde::de::IgnoredAny,
    eye_pose: serde::de::IgnoredAny,
    nuisance_sd: serde::de::IgnoredAny,
}

impl Default for ClassifierTuningFile {
    fn default() -> Self {
        let d = ClassifierTuning::default();
        Self {
            reject_distance_sd: d.reject_distance_sd,
            ambiguity_margin_sd: d.ambiguity_margin_sd,
            raise_margin_sd: d.raise_margin_sd,
            max_head_turn_deg: d.max_head_turn_deg,
            face_mesh_and_iris: d.face_mesh_and_iris,
            face_mesh_with_attention: d.face_mesh_with_attention,
            pose: serde::de::IgnoredAny,
            eye_pose: serde::de::IgnoredAny,
            nuisance_sd: serde::de::IgnoredAny,
        }
    }
}

impl From<ClassifierTuningFile> for ClassifierTuning {
    fn from(f: ClassifierTuningFile) -> Self {
        Self {
            reject_distance_sd: f.reject_distance_sd,
            ambiguity_margin_sd: f.ambiguity_margin_sd,
            raise_margin_sd: f.raise_margin_sd,
            max_head_turn_deg: f.max_head_turn_deg,
            face_mesh_and_iris: f.face_mesh_and_iris,
            face_mesh_with_attention: f.face_mesh_with_attention,
        }
    }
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
/// frontal calibration sees: fitted on virtual persons 101–116 (`scripts/gaze/fit_pose.py`
/// for the two models' weights and nuisance spread, `scripts/gaze/two_views.py` for their
/// spread per action and for the whole of the single model's fit).
/// A fit is one whole: `settings.ron` gives all its fields or none (no field of one model's
/// fit is filled in from another's), but for `eye_nuisance_sd_by_action`, which a fit written
/// before it existed lacks.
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
    /// The eye view's nuisance spread per action, in [`crate::control::GazeAction::ALL`]'s
    /// order (units as [`LandmarkFit::nuisance_sd`]): an eye turned far to one side or looking
    /// down moves more with the head than one at the centre, so its distances are taken in
    /// its own spread. `nuisance_sd` scaled per feature by how much more or less that action's
    /// compensated features spread than all actions' on the fitting persons' posed frames
    /// (the median absolute deviation of its residuals from its calibrated mean, about their
    /// median, over all ten actions' root mean square; `scripts/gaze/two_views.py`). `None`
    /// (a fit written before December 24): `nuisance_sd` for every action. The face-mesh
    /// view, where `raise` is read, keeps `nuisance_sd` for all.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eye_nuisance_sd_by_action: Option<[[f32; 4]; 10]>,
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
            nuisance_sd: NUISANCE_SD,
            eye_nuisance_sd_by_action: Some(EYE_NUISANCE_SD_BY_ACTION),
            closed_of_squint: 0.7,
        }
    }

    /// Whether this is [`LandmarkFit::face_mesh_and_iris`] (then a settings file leaves it
    /// out).
    pub fn is_face_mesh_and_iris(&self) -> bool {
        *self == Self::face_mesh_and_iris()
    }

    /// Whether this is [`LandmarkFit::attention`].
    pub fn is_attention(&self) -> bool {
        *self == Self::attention()
    }

    /// The single face mesh with attention's fit (`scripts/gaze/two_views.py --prefix
    /// ATTENTION_ --from-means` on persons 101–116 read with `--engine litert-one`).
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
            eye_nuisance_sd_by_action: Some(ATTENTION_EYE_NUISANCE_SD_BY_ACTION),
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
    /// noise varied; calibrated frontally), refitted on December 24 for the crops mapped as
    /// MediaPipe maps them (`scripts/gaze/fit_pose.py`), and measured on persons 1–25, who
    /// were not in the fit (README, "Virtual pilot").
    pub fn mesh() -> Self {
        Self {
            horizontal: COEF_HORIZONTAL,
            vertical: COEF_VERTICAL,
            openness: COEF_OPENNESS,
            brow: COEF_BROW,
        }
    }

    /// Their eye view's ([`LandmarkFit::eye_pose`]): fitted as [`PoseCompensation::mesh`]
    /// was, on the same persons (`scripts/gaze/fit_pose.py --eye`).
    pub fn eye() -> Self {
        Self {
            horizontal: COEF_EYE_HORIZONTAL,
            vertical: COEF_EYE_VERTICAL,
            openness: COEF_EYE_OPENNESS,
            brow: COEF_EYE_BROW,
        }
    }
}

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
        // The fits are written only where they differ from the defaults…
        let text = ron::to_string(&c).unwrap();
        assert!(!text.contains("pose"), "{text}");
        let mut changed = c;
        changed.face_mesh_with_attention.closed_of_squint = 0.5;
        let text = ron::to_string(&changed).unwrap();
        assert!(text.contains("face_mesh_with_attention") && !text.contains("face_mesh_and_iris"));
        assert_eq!(ron::from_str::<ClassifierTuning>(&text).unwrap(), changed);
        // …and a file saved before they were per model (the two models' fit of its day at the
        // top level, as `Settings::save` wrote it) loads, its other fields kept and that fit
        // left for today's.
        let mut old_pose = PoseCompensation::mesh();
        old_pose.brow[0] = 0.5;
        let old = format!(
            "(reject_distance_sd: 7.0, pose: {}, eye_pose: {}, nuisance_sd: (0.1, 0.2, 0.3, 0.4))",
            ron::to_string(&old_pose).unwrap(),
            ron::to_string(&PoseCompensation::eye()).unwrap()
        );
        let t: ClassifierTuning = ron::from_str(&old).unwrap();
        assert_eq!(t.reject_distance_sd, 7.0);
        assert_eq!(t.face_mesh_and_iris, LandmarkFit::face_mesh_and_iris());
        assert_eq!(t.face_mesh_with_attention, LandmarkFit::attention());
    }

    #[test]
    fn a_fit_written_before_the_spread_per_action_reads_every_action_in_its_nuisance_spread() {
        for fit in [LandmarkFit::face_mesh_and_iris(), LandmarkFit::attention()] {
            let table = fit.eye_nuisance_sd_by_action.expect("both fits have one");
            assert!(table.iter().flatten().all(|&v| v > 0.0 && v < 0.1));
            let mut old = fit;
            old.eye_nuisance_sd_by_action = None;
            let text = ron::to_string(&old).unwrap();
            assert!(!text.contains("eye_nuisance_sd_by_action"), "{text}");
            assert_eq!(ron::from_str::<LandmarkFit>(&text).unwrap(), old);
            let text = ron::to_string(&fit).unwrap();
            assert_eq!(ron::from_str::<LandmarkFit>(&text).unwrap(), fit);
        }
    }
}
