//! Per-user calibration (the paper's Algorithm 1): for each of the ten actions, a settle time,
//! then N frames of features; the profile keeps each action's mean and spread, reports which
//! actions are hard to tell apart, can redo one action, and is saved as one file per user.
//! Also what the game and `gazerace calibrate` both tell the user: the instruction for each
//! action, and (from [`super::setup`]) the set-up hints.

use super::GazeError;
use super::classify::{PoseReference, compensate_in, pose_in};
use super::face::LandmarkModel;
use super::features::{Features, View};
use crate::control::GazeAction;
use crate::tuning::{CalibrationTuning, ClassifierTuning};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

pub use super::setup::{SetupHint, mean_brightness, setup_hints};

/// Version of the profile file format. 2: openness is measured on the iris model's eyelid
/// contour (version 1 profiles hold the face mesh's, on another scale: calibrate again).
/// Each action's eye view ([`ActionStats::eye`], December 23) is optional within version 2:
/// a profile without it still flies, read in the face-mesh view alone.
pub const PROFILE_VERSION: u32 = 2;

/// Statistics of one action's features.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActionStats {
    /// The action.
    pub action: GazeAction,
    /// Mean of each classifier feature ([`Features::CLASSIFIER_NAMES`]).
    pub mean: [f32; 4],
    /// Standard deviation of each.
    pub sd: [f32; 4],
    /// Frames it was computed from.
    pub frames: usize,
    /// The same frames in the eye view ([`Features::eye_vector`]); absent in profiles written
    /// before December 23 (the classifier then reads every action in the face-mesh view).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eye: Option<ViewStats>,
}

/// Mean and standard deviation of an action's features in one view.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ViewStats {
    /// Mean of each feature ([`Features::CLASSIFIER_NAMES`], measured in the view).
    pub mean: [f32; 4],
    /// Standard deviation of each.
    pub sd: [f32; 4],
}

impl ViewStats {
    /// Statistics of a set of feature vectors (at least one).
    pub fn of(frames: &[[f32; 4]]) -> Self {
        let n = frames.len().max(1) as f32;
        let mut mean = [0.0f32; 4];
        for f in frames {
            for (m, v) in mean.iter_mut().zip(f) {
                *m += v / n;
            }
        }
        let mut sd = [0.0f32; 4];
        for f in frames {
            for ((s, v), m) in sd.iter_mut().zip(f).zip(mean) {
                *s += (v - m) * (v - m) / n;
            }
        }
        Self {
            mean,
            sd: sd.map(f32::sqrt),
        }
    }
}

impl ActionStats {
    /// Statistics of a set of face-mesh view feature vectors (at least one), with no eye view.
    pub fn of(action: GazeAction, frames: &[[f32; 4]]) -> Self {
        let ViewStats { mean, sd } = ViewStats::of(frames);
        Self {
            action,
            mean,
            sd,
            frames: frames.len(),
            eye: None,
        }
    }

    /// The statistics in `view` (`None`: the eye view was not calibrated).
    pub fn in_view(&self, view: View) -> Option<ViewStats> {
        match view {
            View::Mesh => Some(ViewStats {
                mean: self.mean,
                sd: self.sd,
            }),
            View::Eye => self.eye,
        }
    }
}

/// A user's calibration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    /// Format version.
    pub version: u32,
    /// Who it belongs to.
    pub user: String,
    /// Names of the feature components, for readers of the file.
    pub features: Vec<String>,
    /// One entry per calibrated action.
    pub actions: Vec<ActionStats>,
    /// Head yaw, pitch, roll while looking at the centre, rad: the pose gaze is read in.
    #[serde(rename = "neutral_head")]
    pub neutral_head_rad: [f32; 3],
    /// Face size while calibrating (outer eye corners), px.
    pub face_scale_px: f32,
    /// The landmark models the features were measured on: the profile is read with the same
    /// ones ([`super::GazePipeline::set_profile`]). Profiles written before December 24 have
    /// none and were measured on the face mesh and iris models.
    #[serde(default)]
    pub landmarks: LandmarkModel,
}

/// A pair of actions that the profile cannot tell apart well.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Confusable {
    /// The two actions.
    pub pair: (GazeAction, GazeAction),
    /// Their separation: the distance between means in pooled standard deviations.
    pub separation: f32,
}

/// The smallest spread assumed per feature: about half a pixel of landmark noise on a
/// 30 px wide eye (horizontal, vertical, openness), and on the eye-to-eye distance (brow): so
/// that a very steady calibration does not make every later frame look far away. (A floor of
/// 1/8 of the range of the action means, used before, was 3–5× the measured spread on
/// `horizontal` and put `left`, `right` and the far actions within 2 floored standard
/// deviations of each other.)
pub const NOISE_FLOOR: [f32; 4] = [0.015, 0.01, 0.02, 0.01];

/// Largest magnitude of a feature's mean or sd in a profile (the features are ratios of a
/// few eye widths; anything beyond is not a face).
pub const MAX_FEATURE: f32 = 10.0;
/// Least spread of the action means a usable profile has, in [`NOISE_FLOOR`]s on the feature
/// that spreads most (a person's left and right alone are tens of floors apart).
pub const MIN_ACTION_SPREAD: f32 = 2.0;
/// Largest face size in a profile, px (a face filling an 8K frame).
pub const MAX_FACE_SCALE_PX: f32 = 8000.0;

/// Pairs separated by less than this many pooled standard deviations are reported.
pub const MIN_SEPARATION: f32 = 3.0;

impl Profile {
    /// The statistics of `action`, if calibrated.
    pub fn stats(&self, action: GazeAction) -> Option<&ActionStats> {
        self.actions.iter().find(|s| s.action == action)
    }

    /// The spread every action is measured in, per feature: the root-mean-square of the
    /// actions' own standard deviations (the within-action spread, pooled), floored by
    /// [`NOISE_FLOOR`]. One scale for all actions, so distances to different actions
    /// compare fairly.
    pub fn pooled_sd(&self) -> [f32; 4] {
        self.pooled_sd_in(View::Mesh)
            .expect("the face-mesh view is always there")
    }

    /// [`Profile::pooled_sd`] in `view`; `None` when some action lacks that view.
    pub fn pooled_sd_in(&self, view: View) -> Option<[f32; 4]> {
        let floor = NOISE_FLOOR;
        let n = self.actions.len().max(1) as f32;
        let sds = self
            .actions
            .iter()
            .map(|s| s.in_view(view).map(|v| v.sd))
            .collect::<Option<Vec<_>>>()?;
        Some(std::array::from_fn(|k| {
            let ms = sds.iter().map(|sd| sd[k] * sd[k]).sum::<f32>() / n;
            ms.sqrt().max(floor[k])
        }))
    }

    /// Whether every action was calibrated in the eye view too (profiles written before
    /// December 23, and calibrations whose iris model gave no eye contour, were not).
    pub fn has_eye_view(&self) -> bool {
        self.actions.iter().all(|s| s.eye.is_some())
    }

    /// The pairs of actions closer than [`MIN_SEPARATION`], worst first.
    pub fn confusable(&self) -> Vec<Confusable> {
        let floor = NOISE_FLOOR;
        let mut out = Vec::new();
        for (i, a) in self.actions.iter().enumerate() {
            for b in &self.actions[i + 1..] {
                let sep = (0..4)
                    .map(|k| {
                        let pooled = ((a.sd[k].powi(2) + b.sd[k].powi(2)) / 2.0)
                            .sqrt()
                            .max(floor[k]);
                        ((a.mean[k] - b.mean[k]) / pooled).powi(2)
                    })
                    .sum::<f32>()
                    .sqrt();
                if sep < MIN_SEPARATION {
                    out.push(Confusable {
                        pair: (a.action, b.action),
                        separation: sep,
                    });
                }
            }
        }
        out.sort_by(|x, y| x.separation.total_cmp(&y.separation));
        out
    }

    /// Replaces (or adds) one action's statistics: redoing one action.
    pub fn redo(&mut self, stats: ActionStats) {
        self.actions.retain(|s| s.action != stats.action);
        self.actions.push(stats);
    }

    /// Takes in a fresh calibration: one of every action replaces this profile entirely; a
    /// partial one (actions redone) replaces just those actions' statistics and keeps the
    /// rest, the user and the reference pose. A partial one measured on other landmark models
    /// cannot go in (their numbers do not compare; [`Calibration::against`] measures a redo
    /// on the profile's): the profile becomes that partial one, which [`Profile::check`]
    /// then refuses, rather than a mix.
    pub fn merge(&mut self, fresh: Profile) {
        if fresh.actions.len() >= GazeAction::ALL.len() || fresh.landmarks != self.landmarks {
            *self = fresh;
        } else {
            for s in fresh.actions {
                self.redo(s);
            }
        }
    }

    /// The default file of `user` in `dir`: `dir/<user>.profile.json`.
    pub fn path_for(dir: &Path, user: &str) -> PathBuf {
        crate::files::profile_file_in(dir, user)
    }

    /// Writes the profile as JSON.
    pub fn save(&self, path: &Path) -> Result<(), GazeError> {
        let io = |source| GazeError::Io {
            path: path.to_owned(),
            source,
        };
        if let Some(d) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(d).map_err(io)?;
        }
        std::fs::write(
            path,
            serde_json::to_string_pretty(self).expect("profiles serialise"),
        )
        .map_err(io)
    }

    /// Reads a profile; a file that is not a valid, complete profile is an error that says why.
    pub fn load(path: &Path) -> Result<Self, GazeError> {
        let text = std::fs::read_to_string(path).map_err(|source| GazeError::Io {
            path: path.to_owned(),
            source,
        })?;
        let bad = |message: String| GazeError::Profile {
            path: path.to_owned(),
            message,
        };
        let p: Profile = serde_json::from_str(&text)
            .map_err(|e| bad(format!("line {}, column {}: {e}", e.line(), e.column())))?;
        if p.version != PROFILE_VERSION {
            return Err(bad(format!(
                "version {} (this program reads {PROFILE_VERSION}): calibrate again",
                p.version
            )));
        }
        p.check().map_err(bad)?;
        Ok(p)
    }

    /// Why this profile cannot fly a drone, or `Ok`: `center` and `raise` calibrated (no
    /// take-off without `raise`), each action once, every mean finite and within
    /// ±[`MAX_FEATURE`], every sd finite, above 0 and at most [`MAX_FEATURE`], the action
    /// means spread by at least [`MIN_ACTION_SPREAD`] noise floors (a calibration whose
    /// frames were all the same — a still picture, a frozen camera — has neither), at least
    /// one frame each, a face size of 1..=[`MAX_FACE_SCALE_PX`] px and a head pose
    /// within ±π rad. The message names the action and the field.
    pub fn check(&self) -> Result<(), String> {
        for required in [GazeAction::Center, GazeAction::Raise] {
            if self.stats(required).is_none() {
                return Err(format!(
                    "no `{}` action: calibrate every action",
                    required.name()
                ));
            }
        }
        for (i, s) in self.actions.iter().enumerate() {
            let name = s.action.name();
            if self.actions[..i].iter().any(|o| o.action == s.action) {
                return Err(format!("`{name}` appears twice"));
            }
            if let Some(v) = s
                .mean
                .iter()
                .chain(s.eye.iter().flat_map(|e| &e.mean))
                .find(|v| !(v.is_finite() && v.abs() <= MAX_FEATURE))
            {
                return Err(format!(
                    "`{name}`: mean {v} (finite, within ±{MAX_FEATURE})"
                ));
            }
            if s.sd.iter().all(|&v| v == 0.0) {
                return Err(format!(
                    "`{name}`: every frame was the same (sd 0): a still picture or a frozen \
                     camera cannot be calibrated; calibrate with a live camera"
                ));
            }
            if let Some(v) =
                s.sd.iter()
                    .chain(s.eye.iter().flat_map(|e| &e.sd))
                    .find(|v| !(v.is_finite() && **v > 0.0 && **v <= MAX_FEATURE))
            {
                return Err(format!("`{name}`: sd {v} (above 0, at most {MAX_FEATURE})"));
            }
            if s.frames == 0 {
                return Err(format!("`{name}`: frames 0 (at least 1)"));
            }
        }
        // Actions that all look the same: the frames did not change (a still picture, a
        // frozen camera), whatever tiny spread the tracker's refinement leaves.
        let spread = (0..4)
            .map(|k| {
                let (lo, hi) = self
                    .actions
                    .iter()
                    .fold((f32::MAX, f32::MIN), |(lo, hi), s| {
                        (lo.min(s.mean[k]), hi.max(s.mean[k]))
                    });
                (hi - lo) / NOISE_FLOOR[k]
            })
            .fold(0.0, f32::max);
        if spread < MIN_ACTION_SPREAD {
            return Err(format!(
                "the actions all look the same (their means lie within {spread:.1} noise \
                 floors of each other): a still picture or a frozen camera cannot be \
                 calibrated; calibrate with a live camera"
            ));
        }
        if !(self.face_scale_px.is_finite()
            && (1.0..=MAX_FACE_SCALE_PX).contains(&self.face_scale_px))
        {
            return Err(format!(
                "face_scale_px {} (1..={MAX_FACE_SCALE_PX} px)",
                self.face_scale_px
            ));
        }
        if let Some(v) = self
            .neutral_head_rad
            .iter()
            .find(|v| !(v.is_finite() && v.abs() <= std::f32::consts::PI))
        {
            return Err(format!("neutral_head {v} rad (within ±π)"));
        }
        Ok(())
    }
}

/// Where a calibration is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CalibrationStep {
    /// Get ready for `action`: `left_s` seconds before capture starts.
    Settle {
        /// The action to hold.
        action: GazeAction,
        /// Seconds left.
        left_s: f64,
    },
    /// Capturing `action`: `got` of `of` frames.
    Capture {
        /// The action held.
        action: GazeAction,
        /// Frames captured.
        got: usize,
        /// Frames wanted.
        of: usize,
    },
    /// Every action is captured.
    Done,
}

impl CalibrationStep {
    /// The action to hold now (`None` once done).
    pub fn action(&self) -> Option<GazeAction> {
        match *self {
            CalibrationStep::Settle { action, .. } | CalibrationStep::Capture { action, .. } => {
                Some(action)
            }
            CalibrationStep::Done => None,
        }
    }
}

/// The calibration procedure, fed one frame's features (or none, when no face) at a time.
/// The profile's statistics are of features taken back to one head pose ([`compensate_in`]):
/// the pose while `center` was captured, or, when redoing actions, the profile's own
/// ([`Calibration::against`]), so a head that drifts while calibrating does not shift them.
#[derive(Debug, Clone)]
pub struct Calibration {
    order: Vec<GazeAction>,
    current: usize,
    settle_s: f64,
    frames: usize,
    phase_start_s: Option<f64>,
    captured: Vec<Features>,
    /// Each finished action's frames, as measured.
    done: Vec<(GazeAction, Vec<Features>)>,
    tuning: ClassifierTuning,
    /// The profile being redone's reference poses: face-mesh view, eye view (if it has one).
    reference: Option<(PoseReference, Option<PoseReference>)>,
    /// The landmark models of the frames taken: the profile's being redone (the one
    /// `reference` is of), else the first captured frame's. A frame of other models is
    /// skipped, as one with no face is.
    landmarks: Option<LandmarkModel>,
    /// Frames skipped for being of other landmark models.
    skipped: usize,
}

impl Calibration {
    /// Calibrates `actions` in order: `settle_s` seconds to get into each, then `frames` frames.
    pub fn new(actions: &[GazeAction], settle_s: f64, frames: usize) -> Self {
        Self {
            order: actions.to_vec(),
            current: 0,
            settle_s,
            frames: frames.max(2),
            phase_start_s: None,
            captured: Vec::new(),
            done: Vec::new(),
            tuning: ClassifierTuning::default(),
            reference: None,
            landmarks: None,
            skipped: 0,
        }
    }

    /// Compensates head pose with the classifier's compensation of each view (`tuning`'s
    /// [`ClassifierTuning::fit`] of the frames' landmark models, the defaults unless set)
    /// and, when `profile` is given, against that profile's reference pose (for redoing
    /// actions of an existing profile; one with no eye view gets none), taking only frames
    /// of its landmark models; otherwise against the `center` captured here.
    pub fn against(mut self, tuning: &ClassifierTuning, profile: Option<&Profile>) -> Self {
        self.tuning = *tuning;
        self.landmarks = profile.map(|p| p.landmarks);
        self.reference = profile.map(|p| {
            (
                PoseReference::of(p, View::Mesh).expect("the face-mesh view is always there"),
                PoseReference::of(p, View::Eye),
            )
        });
        self
    }

    /// All ten actions, centre first (it is the reference pose), with the default settle time
    /// and frames ([`CalibrationTuning::default`]).
    pub fn standard() -> Self {
        Self::of(None, CalibrationTuning::default())
    }

    /// All ten actions centre first, or only `redo`, with `tuning`'s settle time and frames.
    pub fn of(redo: Option<GazeAction>, tuning: CalibrationTuning) -> Self {
        let (settle_s, frames) = (tuning.settle_s, tuning.frames_per_action);
        match redo {
            Some(a) => Self::new(&[a], settle_s, frames),
            None => {
                let mut order = vec![GazeAction::Center];
                order.extend(
                    GazeAction::ALL
                        .into_iter()
                        .filter(|a| *a != GazeAction::Center),
                );
                Self::new(&order, settle_s, frames)
            }
        }
    }

    /// Where the procedure is now.
    pub fn step(&self, t_s: f64) -> CalibrationStep {
        let Some(&action) = self.order.get(self.current) else {
            return CalibrationStep::Done;
        };
        let start = self.phase_start_s.unwrap_or(t_s);
        let left_s = self.settle_s - (t_s - start);
        if left_s > 0.0 {
            CalibrationStep::Settle { action, left_s }
        } else {
            CalibrationStep::Capture {
                action,
                got: self.captured.len(),
                of: self.frames,
            }
        }
    }

    /// Feeds one frame at time `t_s`. Frames with no face, or measured on other landmark
    /// models than the first frame captured (or the profile being redone), are skipped
    /// (capture waits; [`Calibration::skipped`] counts the latter).
    pub fn feed(&mut self, t_s: f64, features: Option<&Features>) -> CalibrationStep {
        if self.current >= self.order.len() {
            return CalibrationStep::Done;
        }
        let start = *self.phase_start_s.get_or_insert(t_s);
        if t_s - start >= self.settle_s
            && let Some(f) = features
            && self.takes(f.landmarks)
        {
            self.captured.push(*f);
            if self.captured.len() >= self.frames {
                let action = self.order[self.current];
                self.done.push((action, std::mem::take(&mut self.captured)));
                self.current += 1;
                self.phase_start_s = None;
            }
        }
        self.step(t_s)
    }

    /// Whether a frame of `model`'s landmarks is taken: the redone profile's models only;
    /// otherwise, until a frame is captured, any (the first captured frame's models then
    /// stay), so that frames measured before the tracker switched models do not hold the
    /// whole calibration to the old ones.
    fn takes(&mut self, model: LandmarkModel) -> bool {
        let redo = self.reference.is_some();
        let first = !redo && self.captured.is_empty() && self.done.is_empty();
        if first {
            self.landmarks = Some(model);
        }
        let taken = self.landmarks == Some(model);
        self.skipped += usize::from(!taken);
        taken
    }

    /// How many frames were skipped for being of other landmark models than the calibration's
    /// (a source or engine that changed models midway; a redo on an engine that cannot run the
    /// profile's models skips them all).
    pub fn skipped(&self) -> usize {
        self.skipped
    }

    /// The profile, once done.
    pub fn profile(&self, user: &str) -> Option<Profile> {
        if self.current < self.order.len() {
            return None;
        }
        let center_frames = self
            .done
            .iter()
            .find(|(a, _)| *a == GazeAction::Center)
            .map(|(_, f)| f.as_slice());
        let mean_of = |frames: &[Features], f: &dyn Fn(&Features) -> f32| {
            frames.iter().map(f).sum::<f32>() / frames.len().max(1) as f32
        };
        // The reference pose: the profile's being redone, else this calibration's `center`,
        // else (a redo with no profile) the first action's.
        let frames = center_frames.or(self.done.first().map(|(_, f)| f.as_slice()))?;
        let mean = |f: &dyn Fn(&Features) -> f32| mean_of(frames, f);
        let head_rad = [mean(&|f| f.head_yaw), mean(&|f| f.head_pitch)];
        // The eye view only when every frame has it.
        let eye_everywhere = self
            .done
            .iter()
            .all(|(_, frames)| frames.iter().all(|f| f.eye_gaze.is_some()));
        let (reference, eye_reference) = self.reference.unwrap_or_else(|| {
            // Only called for a view every frame has.
            let center_in = |view: View| PoseReference {
                head_rad,
                center: std::array::from_fn(|k| {
                    mean(&|f| f.in_view(view).map_or(f32::NAN, |v| v[k]))
                }),
            };
            (
                center_in(View::Mesh),
                eye_everywhere.then(|| center_in(View::Eye)),
            )
        });
        let eye_reference = eye_reference.filter(|_| eye_everywhere);
        let landmarks = self.landmarks.unwrap_or_default();
        let stats_in = |view: View, reference: &PoseReference, frames: &[Features]| {
            let pose = pose_in(&self.tuning, landmarks, view);
            let v: Vec<[f32; 4]> = frames
                .iter()
                .filter_map(|f| compensate_in(view, f, reference, pose))
                .collect();
            ViewStats::of(&v)
        };
        let actions = self
            .done
            .iter()
            .map(|(action, frames)| {
                let ViewStats { mean, sd } = stats_in(View::Mesh, &reference, frames);
                ActionStats {
                    action: *action,
                    mean,
                    sd,
                    frames: frames.len(),
                    eye: eye_reference.map(|r| stats_in(View::Eye, &r, frames)),
                }
            })
            .collect();
        let [yaw, pitch] = reference.head_rad;
        Some(Profile {
            version: PROFILE_VERSION,
            user: user.to_owned(),
            features: Features::CLASSIFIER_NAMES
                .iter()
                .map(|s| s.to_string())
                .collect(),
            actions,
            neutral_head_rad: [yaw, pitch, mean(&|f| f.head_roll)],
            face_scale_px: mean(&|f| f.face_scale_px),
            landmarks,
        })
    }
}

/// What to tell the user to do for `action` while it is calibrated (the game shows a dot for
/// the gaze actions; the words fit a terminal too).
pub fn instruction(action: GazeAction) -> &'static str {
    match action {
        GazeAction::Center => "look at the dot in the middle, relaxed",
        GazeAction::Up => "look up at the top dot — eyes only, head still",
        GazeAction::Down => "look down at the bottom dot",
        GazeAction::Left => "look at the left dot",
        GazeAction::Right => "look at the right dot",
        GazeAction::FarLeft => "look at the far-left dot",
        GazeAction::FarRight => "look at the far-right dot",
        GazeAction::Wide => "open your eyes wide",
        GazeAction::Squint => "squint",
        GazeAction::Raise => "raise your eyebrows",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_redo_merges_and_a_full_calibration_replaces() {
        let stats = |action, h| ActionStats {
            action,
            mean: [h, 0.0, 0.3, 0.5],
            sd: [0.02; 4],
            frames: 30,
            eye: None,
        };
        let profile = |actions: Vec<ActionStats>, yaw| Profile {
            version: PROFILE_VERSION,
            user: "u".into(),
            features: Vec::new(),
            actions,
            neutral_head_rad: [yaw, 0.0, 0.0],
            face_scale_px: 100.0,
            landmarks: LandmarkModel::FaceMeshAndIris,
        };
        let all = |h| {
            GazeAction::ALL
                .iter()
                .map(|a| stats(*a, h))
                .collect::<Vec<_>>()
        };
        let mut p = profile(all(0.5), 0.0);
        p.merge(profile(vec![stats(GazeAction::Left, 0.7)], 0.3));
        assert_eq!(p.actions.len(), 10);
        assert_eq!(p.stats(GazeAction::Left).unwrap().mean[0], 0.7);
        assert_eq!(p.stats(GazeAction::Right).unwrap().mean[0], 0.5);
        assert_eq!(
            p.neutral_head_rad[0], 0.0,
            "a redo keeps the reference pose"
        );
        let fresh = profile(all(0.4), 0.2);
        p.merge(fresh.clone());
        assert_eq!(p, fresh);
    }

    #[test]
    fn the_standard_calibration_uses_the_default_tuning() {
        let c = Calibration::standard();
        assert_eq!(
            c.step(0.0),
            CalibrationStep::Settle {
                action: GazeAction::Center,
                left_s: CalibrationTuning::default().settle_s
            }
        );
    }
}
