//! From one frame's features to an action, then from a stream of those to the action the
//! drone gets. The frame classifier picks the nearest calibrated action and falls back to
//! `center` when nothing is close or two actions are about as close (a `raise`, which lands
//! the drone, must be clearly the closest: `ClassifierTuning::raise_margin_sd`). It reads
//! `raise` in the face-mesh view and, when the profile has the eye view, the other nine
//! actions there ([`View`]). The filter adds the temporal rules: the action flown is the one
//! read on most of the last few tenths of a second (a vote among the frames that are clearly
//! one action, so a new action takes over after about 0.4 of that window and a few misread
//! frames change nothing), `raise` must be held deliberately, a blink is not a squint, and a
//! turned head or a lost face reads as no action.

use super::calibrate::{ActionStats, Profile};
use super::face::LandmarkModel;
use super::features::{Features, View};
use crate::control::{GazeAction, action_index};
use crate::tuning::{ClassifierTuning, FilterTuning, PoseCompensation};
use serde::Serialize;
use std::collections::VecDeque;

/// One frame's reading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Reading {
    /// The nearest action (or `center` when rejected).
    pub action: GazeAction,
    /// Distance to it, in standard deviations.
    pub distance: f32,
    /// 0..1: how clearly this frame is that action (1 = at its calibrated mean, far from others).
    pub confidence: f32,
    /// Why the frame was read as `center` although another action was nearest, if so.
    pub rejected: Option<Rejection>,
}

/// Why a frame was not read as its nearest action.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Rejection {
    /// Nothing calibrated is close.
    TooFar,
    /// The two nearest actions are about as close.
    Ambiguous,
    /// The head is turned or tilted away from the calibrated pose.
    HeadMoved,
    /// The features were measured on other landmark models than the profile's (a recorded
    /// stream of another engine): their numbers do not compare.
    OtherLandmarks,
}

impl Rejection {
    /// Lower-case name used in files (`too-far`, `ambiguous`, `head-moved`,
    /// `other-landmarks`).
    pub fn name(self) -> &'static str {
        match self {
            Rejection::TooFar => "too-far",
            Rejection::Ambiguous => "ambiguous",
            Rejection::HeadMoved => "head-moved",
            Rejection::OtherLandmarks => "other-landmarks",
        }
    }
}

/// The pose gaze is read in: the head's yaw and pitch while calibrating `center` (rad), and
/// `center`'s features then, in one [`View`]. [`compensate_in`] takes features back to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseReference {
    /// Head yaw, pitch, rad.
    pub head_rad: [f32; 2],
    /// `center`'s classifier features.
    pub center: [f32; 4],
}

impl PoseReference {
    /// The profile's reference in `view`: its neutral head pose and its calibrated `center`
    /// (all zero features if it has none); `None` when the profile lacks that view.
    pub fn of(profile: &Profile, view: View) -> Option<Self> {
        let [yaw, pitch, _] = profile.neutral_head_rad;
        let center = match profile.stats(GazeAction::Center) {
            Some(s) => s.in_view(view)?.mean,
            None => [0.0; 4],
        };
        Some(Self {
            head_rad: [yaw, pitch],
            center,
        })
    }
}

/// The pose compensation of `view` for features of `model`'s landmarks: `tuning`'s
/// [`crate::tuning::LandmarkFit::pose`] or [`crate::tuning::LandmarkFit::eye_pose`] of that model.
pub fn pose_in(tuning: &ClassifierTuning, model: LandmarkModel, view: View) -> &PoseCompensation {
    let fit = tuning.fit(model);
    match view {
        View::Mesh => &fit.pose,
        View::Eye => &fit.eye_pose,
    }
}

/// The face-mesh view's features of `f` with the head's turn away from `reference` taken out:
/// what they would be with the head as calibrated and the eyes on the same point.
pub fn compensate(f: &Features, reference: &PoseReference, c: &PoseCompensation) -> [f32; 4] {
    compensate_in(View::Mesh, f, reference, c).expect("the face-mesh view is always there")
}

/// [`compensate`] in `view` (`None` when `f` lacks it).
pub fn compensate_in(
    view: View,
    f: &Features,
    reference: &PoseReference,
    c: &PoseCompensation,
) -> Option<[f32; 4]> {
    let v = f.in_view(view)?;
    let x = std::array::from_fn(|k| v[k] - reference.center[k]);
    let terms = PoseCompensation::terms(
        f.head_yaw - reference.head_rad[0],
        f.head_pitch - reference.head_rad[1],
        x,
    );
    let shift = c.shift(&terms);
    Some(std::array::from_fn(|k| v[k] - shift[k]))
}

/// How one view measures: its reference pose and, per action (in [`GazeAction::ALL`]'s
/// order) and feature, the standard deviation distances are taken in (the profile's pooled
/// spread in that view and the tuning's nuisance spread, in quadrature).
#[derive(Debug, Clone, Copy)]
struct ViewScale {
    view: View,
    reference: PoseReference,
    scale: [[f32; 4]; 10],
}

/// The per-frame classifier: a profile and the thresholds it is read with, with the fit of
/// the profile's landmark models ([`Profile::landmarks`]).
#[derive(Debug, Clone)]
pub struct Classifier {
    profile: Profile,
    tuning: ClassifierTuning,
    mesh: ViewScale,
    /// The eye view, when every action of the profile was calibrated in it.
    eye: Option<ViewScale>,
}

impl Classifier {
    /// A classifier for a calibrated profile, with the given thresholds.
    pub fn new(profile: Profile, tuning: ClassifierTuning) -> Self {
        let fit = tuning.fit(profile.landmarks);
        let view = |view: View| {
            let pooled = profile.pooled_sd_in(view)?;
            let nuisance = |a: usize| match (view, &fit.eye_nuisance_sd_by_action) {
                (View::Eye, Some(by_action)) => by_action[a],
                _ => fit.nuisance_sd,
            };
            Some(ViewScale {
                view,
                reference: PoseReference::of(&profile, view)?,
                scale: std::array::from_fn(|a| {
                    let n = nuisance(a);
                    std::array::from_fn(|k| pooled[k].hypot(n[k]).max(1e-6))
                }),
            })
        };
        Self {
            mesh: view(View::Mesh).expect("the face-mesh view is always there"),
            eye: view(View::Eye),
            profile,
            tuning,
        }
    }

    /// How far (compensated) face-mesh view features `v` are from `s`'s calibration, in the
    /// classifier's standard deviations.
    pub fn distance(&self, s: &ActionStats, v: [f32; 4]) -> f32 {
        Self::distance_in(&self.mesh, s.action, s.mean, v)
    }

    /// How far `v` is from `action`'s calibrated `mean` in `view`, in that action's spread.
    fn distance_in(view: &ViewScale, action: GazeAction, mean: [f32; 4], v: [f32; 4]) -> f32 {
        let scale = &view.scale[action_index(action)];
        (0..4)
            .map(|k| ((v[k] - mean[k]) / scale[k]).powi(2))
            .sum::<f32>()
            .sqrt()
    }

    /// Whether `raise` is read in the face-mesh view and the other nine actions in the eye
    /// view (the profile has it), rather than all ten in the face-mesh view.
    pub fn has_eye_view(&self) -> bool {
        self.eye.is_some()
    }

    /// The thresholds.
    pub fn tuning(&self) -> &ClassifierTuning {
        &self.tuning
    }

    /// The profile.
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// Reads one frame: `raise` in the face-mesh view, where the brow's lift also moves the
    /// corners (a `wide` with the head turned reads `raise` far less often there); when the
    /// frame is not clearly a `raise` there and the profile and the frame have the eye view,
    /// the nearest of the other nine actions in the eye view, where the iris is placed
    /// against corners seen in its own crop.
    pub fn read(&self, f: &Features) -> Reading {
        if f.landmarks != self.profile.landmarks {
            return Reading {
                action: GazeAction::Center,
                distance: f32::INFINITY,
                confidence: 0.0,
                rejected: Some(Rejection::OtherLandmarks),
            };
        }
        let [yaw0, pitch0] = self.mesh.reference.head_rad;
        let max_turn_rad = self.tuning.max_head_turn_deg.to_radians();
        if (f.head_yaw - yaw0).abs() > max_turn_rad || (f.head_pitch - pitch0).abs() > max_turn_rad
        {
            return Reading {
                action: GazeAction::Center,
                distance: f32::INFINITY,
                confidence: 0.0,
                rejected: Some(Rejection::HeadMoved),
            };
        }
        let mesh = self.nearest(&self.mesh, f, true);
        match &self.eye {
            Some(eye) if mesh.action != GazeAction::Raise && f.eye_gaze.is_some() => {
                self.nearest(eye, f, false)
            }
            _ => mesh,
        }
    }

    /// The nearest calibrated action to `f` in `view` (`raise` among them only if
    /// `with_raise`), or `center` when it is too far or not clearly nearer than the next.
    fn nearest(&self, view: &ViewScale, f: &Features, with_raise: bool) -> Reading {
        let center = |rejected, distance| Reading {
            action: GazeAction::Center,
            distance,
            confidence: 0.0,
            rejected: Some(rejected),
        };
        let Some(v) = compensate_in(
            view.view,
            f,
            &view.reference,
            pose_in(&self.tuning, self.profile.landmarks, view.view),
        ) else {
            return center(Rejection::TooFar, f32::INFINITY);
        };
        let mut d: Vec<(GazeAction, f32)> = self
            .profile
            .actions
            .iter()
            .filter(|s| with_raise || s.action != GazeAction::Raise)
            .filter_map(|s| {
                Some((
                    s.action,
                    Self::distance_in(view, s.action, s.in_view(view.view)?.mean, v),
                ))
            })
            .collect();
        d.sort_by(|a, b| a.1.total_cmp(&b.1));
        let Some(&(best, dist)) = d.first() else {
            return center(Rejection::TooFar, f32::INFINITY);
        };
        let second = d.get(1).map(|x| x.1).unwrap_or(f32::INFINITY);
        if dist > self.tuning.reject_distance_sd {
            return center(Rejection::TooFar, dist);
        }
        let margin_sd = match best {
            GazeAction::Center => 0.0,
            GazeAction::Raise => self
                .tuning
                .raise_margin_sd
                .max(self.tuning.ambiguity_margin_sd),
            _ => self.tuning.ambiguity_margin_sd,
        };
        if second - dist < margin_sd {
            return center(Rejection::Ambiguous, dist);
        }
        let closeness = (1.0 - dist / self.tuning.reject_distance_sd).clamp(0.0, 1.0);
        let margin = ((second - dist) / second.max(1e-6)).clamp(0.0, 1.0);
        Reading {
            action: best,
            distance: dist,
            confidence: closeness * margin.sqrt(),
            rejected: None,
        }
    }

    /// Openness below which the eye counts as closed: the profile's landmark models'
    /// [`crate::tuning::LandmarkFit::closed_of_squint`] of the calibrated squint's, or half
    /// of `center`'s when no squint is calibrated.
    pub fn closed_openness(&self) -> f32 {
        let open = |a| self.profile.stats(a).map(|s| s.mean[2]);
        match (open(GazeAction::Squint), open(GazeAction::Center)) {
            (Some(s), _) => s * self.tuning.fit(self.profile.landmarks).closed_of_squint,
            (None, Some(c)) => c * 0.5,
            _ => 0.05,
        }
    }
}

/// The filtered output at one moment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FilteredAction {
    /// The action to fly, or `None` when there is no face, or the features are of other
    /// landmark models than the profile's (the caller holds, then lands).
    pub action: Option<GazeAction>,
    /// The frame's own reading (for display).
    pub raw: Option<Reading>,
    /// True while the eye is closed (blink or longer).
    pub eyes_closed: bool,
}

/// Temporal filter over frame readings: a vote over a sliding window of capture time
/// ([`FilterTuning::vote_share`]). Its times are the frames' capture stamps, on one source's
/// clock: they must not go back.
#[derive(Debug, Clone)]
pub struct ActionFilter {
    cfg: FilterTuning,
    output: GazeAction,
    /// The readings of the last `window_s`, oldest first: (capture time, s; action, `None`
    /// for a frame ambiguous between two actions, which does not vote).
    window: VecDeque<(f64, Option<GazeAction>)>,
    /// When the readings in `window` began (the last reset), s.
    since_s: Option<f64>,
    /// Since when `raise` has won the vote, s.
    raise_since_s: Option<f64>,
    closed_since: Option<f64>,
}

impl ActionFilter {
    /// A filter starting at `center`.
    pub fn new(cfg: FilterTuning) -> Self {
        Self {
            cfg,
            output: GazeAction::Center,
            window: VecDeque::new(),
            since_s: None,
            raise_since_s: None,
            closed_since: None,
        }
    }

    /// Forgets the readings: the output is `center` until a new vote is won.
    fn reset(&mut self) {
        self.output = GazeAction::Center;
        self.window.clear();
        self.since_s = None;
        self.raise_since_s = None;
    }

    /// The action that wins the window's vote, if one does: the one read on the most clear
    /// readings, when that is more than `vote_share` of them and the clear readings are at
    /// least half the window (ties: the current output, then `center`, then `ALL` order).
    fn vote(&self) -> Option<GazeAction> {
        let mut counts = [0usize; GazeAction::ALL.len()];
        for a in self.window.iter().filter_map(|(_, a)| *a) {
            counts[crate::control::action_index(a)] += 1;
        }
        let clear: usize = counts.iter().sum();
        if clear == 0 || 2 * clear < self.window.len() {
            return None;
        }
        let top = *counts.iter().max().expect("ten actions");
        let tied = |a: GazeAction| counts[crate::control::action_index(a)] == top;
        let best = [self.output, GazeAction::Center]
            .into_iter()
            .chain(GazeAction::ALL)
            .find(|&a| tied(a))
            .expect("some action has the top count");
        (top as f64 > self.cfg.vote_share * clear as f64).then_some(best)
    }

    /// Feeds the frame captured at `t_s`: its features (`None` = no face) read by `classifier`.
    /// Features of other landmark models than the profile's count as no face (the drone holds,
    /// then lands), their reading saying why ([`Rejection::OtherLandmarks`]).
    pub fn update(
        &mut self,
        t_s: f64,
        features: Option<&Features>,
        classifier: &Classifier,
    ) -> FilteredAction {
        let Some(f) = features else {
            self.reset();
            self.closed_since = None;
            return FilteredAction {
                action: None,
                raw: None,
                eyes_closed: false,
            };
        };
        if f.landmarks != classifier.profile().landmarks {
            self.reset();
            self.closed_since = None;
            return FilteredAction {
                action: None,
                raw: Some(classifier.read(f)),
                eyes_closed: false,
            };
        }
        // Closed eyes: a blink keeps the current action; a longer closure holds (center).
        if f.openness < classifier.closed_openness() {
            let since = *self.closed_since.get_or_insert(t_s);
            if t_s - since > self.cfg.blink_max_s {
                self.reset();
            }
            return FilteredAction {
                action: Some(self.output),
                raw: None,
                eyes_closed: true,
            };
        }
        self.closed_since = None;
        let reading = classifier.read(f);
        let vote = (reading.rejected != Some(Rejection::Ambiguous)).then_some(reading.action);
        self.window.push_back((t_s, vote));
        while self
            .window
            .front()
            .is_some_and(|&(t, _)| t_s - t >= self.cfg.window_s - 1e-9)
        {
            self.window.pop_front();
        }
        let since = *self.since_s.get_or_insert(t_s);
        // Half a window of readings before the first vote counts (after a start, a lost face
        // or closed eyes): one frame is no vote.
        if t_s - since >= self.cfg.window_s / 2.0 - 1e-9 {
            let vote = self.vote().unwrap_or(GazeAction::Center);
            if vote == GazeAction::Raise {
                let raise_since = *self.raise_since_s.get_or_insert(t_s);
                if t_s - raise_since >= self.cfg.raise_hold_s - 1e-9 {
                    self.output = GazeAction::Raise;
                }
            } else {
                self.raise_since_s = None;
                self.output = vote;
            }
        }
        FilteredAction {
            action: Some(self.output),
            raw: Some(reading),
            eyes_closed: false,
        }
    }

    /// The action output now.
    pub fn current(&self) -> GazeAction {
        self.output
    }
}
