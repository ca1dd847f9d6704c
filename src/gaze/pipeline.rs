//! The one gaze path: a frame → landmarks ([`FaceTracker`]) → [`Features`] → the classifier's
//! [`Reading`] → the temporal filter's action, with per-stage timings. The game's gaze thread,
//! `gazerace gaze`, `calibrate` and `bench --gaze` all run frames through [`GazePipeline`];
//! recorded sample streams (features without pictures) enter at the features step through
//! [`GazePipeline::process_features`], so they meet the same classifier and filter.
//!
//! The filter is timed by each frame's capture stamp ([`TimedFrame::t_s`], the source's own
//! clock) and by nothing else, so the same frames always give the same actions, however fast
//! the machine runs them.

use super::GazeError;
use super::calibrate::Profile;
use super::classify::{ActionFilter, Classifier, Reading};
use super::face::{Face, FaceTracker, LandmarkModel, StageTimes};
use super::features::Features;
use super::source::TimedFrame;
use crate::control::GazeAction;
use crate::tuning::{ClassifierTuning, FilterTuning, Tuning};
use std::time::Instant;

/// One processed frame (or recorded sample).
#[derive(Debug, Clone)]
pub struct GazeSample {
    /// Capture time on the source's clock, s (the stamp the filter used).
    pub t_s: f64,
    /// The face, or `None` ("no face"; always `None` for a recorded sample).
    pub face: Option<Face>,
    /// The frame's features, `None` when there is no face.
    pub features: Option<Features>,
    /// The filtered action to fly: `None` when there is no face, or no profile is loaded.
    pub action: Option<GazeAction>,
    /// The frame's own reading before filtering (nearest action, distance, confidence, why it
    /// was rejected): `None` without a profile, without a face, or with the eyes closed.
    pub raw: Option<Reading>,
    /// True while the eyes are closed (a blink or longer; needs a profile).
    pub eyes_closed: bool,
    /// Per-stage wall times of the landmarks, ms (all `None` and 0 for a recorded sample).
    pub times: StageTimes,
    /// Features, reading and filter, ms.
    pub classify_ms: f64,
}

/// Landmarks, features and (with a profile) actions, frame after frame, for one source.
pub struct GazePipeline {
    tracker: Option<FaceTracker>,
    classifier: Option<Classifier>,
    classifier_tuning: ClassifierTuning,
    filter_tuning: FilterTuning,
    filter: ActionFilter,
}

impl GazePipeline {
    /// A pipeline running `tracker` on frames, reading actions with `profile` (without one it
    /// measures features but reads no actions), with the classifier and filter of `tuning`.
    /// The tracker runs the landmark models the profile was calibrated with (an error when
    /// its engine cannot: [`GazeError::LandmarkModel`]), else the engine's best.
    pub fn new(
        tracker: FaceTracker,
        profile: Option<Profile>,
        tuning: &Tuning,
    ) -> Result<Self, GazeError> {
        let mut pipe = Self::build(Some(tracker), tuning);
        pipe.set_profile(profile)?;
        Ok(pipe)
    }

    /// A pipeline for recorded sample streams: no landmark model, so only
    /// [`GazePipeline::process_features`] works ([`GazePipeline::process`] is an error).
    /// Samples measured on other landmark models than the profile's read no action
    /// ([`super::Rejection::OtherLandmarks`]).
    pub fn recorded(profile: Option<Profile>, tuning: &Tuning) -> Self {
        let mut pipe = Self::build(None, tuning);
        pipe.classifier = profile.map(|p| Classifier::new(p, tuning.classifier));
        pipe
    }

    fn build(tracker: Option<FaceTracker>, tuning: &Tuning) -> Self {
        Self {
            tracker,
            classifier: None,
            classifier_tuning: tuning.classifier,
            filter_tuning: tuning.filter,
            filter: ActionFilter::new(tuning.filter),
        }
    }

    /// The classifier's tuning (the one a profile loaded later is read with).
    pub fn classifier_tuning(&self) -> &ClassifierTuning {
        &self.classifier_tuning
    }

    /// The classifier, if a profile is loaded.
    pub fn classifier(&self) -> Option<&Classifier> {
        self.classifier.as_ref()
    }

    /// The landmark engine in use, one line; `None` for a recorded-stream pipeline.
    pub fn engine(&self) -> Option<String> {
        self.tracker.as_ref().map(FaceTracker::engine)
    }

    /// Reads actions with `profile` from now on (`None`: features only, the landmark models
    /// left as they are), starting the filter afresh at `center`. The tracker switches to the
    /// landmark models the profile was calibrated with; when its engine cannot run them, the
    /// error says so and the pipeline reads no actions (features only).
    pub fn set_profile(&mut self, profile: Option<Profile>) -> Result<(), GazeError> {
        self.classifier = None;
        self.filter = ActionFilter::new(self.filter_tuning);
        let Some(p) = profile else {
            return Ok(());
        };
        if let Some(t) = self.tracker.as_mut() {
            t.use_model(p.landmarks)?;
        }
        self.classifier = Some(Classifier::new(p, self.classifier_tuning));
        Ok(())
    }

    /// Runs `model`'s landmarks from the next frame on, or (`None`) the engine's best: for a
    /// calibration, which takes the models of a profile it redoes actions of. An error, and
    /// no change, when the engine cannot run them; nothing to do for a recorded stream.
    pub fn use_landmarks(&mut self, model: Option<LandmarkModel>) -> Result<(), GazeError> {
        match self.tracker.as_mut() {
            Some(t) => t.use_model(model.unwrap_or_else(|| t.preferred_model())),
            None => Ok(()),
        }
    }

    /// Whether `model`'s landmarks can be run here (always, for a recorded stream: its
    /// features carry their own).
    pub fn can_run(&self, model: LandmarkModel) -> bool {
        self.tracker.as_ref().is_none_or(|t| t.can_run(model))
    }

    /// The landmark models the next frame runs; `None` for a recorded-stream pipeline.
    pub fn landmarks(&self) -> Option<LandmarkModel> {
        self.tracker.as_ref().map(FaceTracker::model)
    }

    /// Forgets the tracked face and the filter's state, keeping the profile: for a source
    /// (re)opened, whose clock starts again.
    pub fn restart(&mut self) {
        if let Some(t) = self.tracker.as_mut() {
            t.reset();
        }
        self.filter = ActionFilter::new(self.filter_tuning);
    }

    /// Processes one frame; the filter is timed by its capture stamp `frame.t_s`.
    pub fn process(&mut self, frame: &TimedFrame) -> Result<GazeSample, GazeError> {
        let tracker = self.tracker.as_mut().ok_or(GazeError::NoTracker)?;
        let (face, times) = tracker.process(&frame.frame)?;
        let t = Instant::now();
        let features = face.as_ref().map(Features::of);
        let mut sample = self.classify(frame.t_s, features);
        sample.face = face;
        sample.times = times;
        sample.classify_ms = t.elapsed().as_secs_f64() * 1e3;
        Ok(sample)
    }

    /// Processes one recorded sample: the features of a frame captured at `t_s` (`None` = no
    /// face), through the same classifier and filter as [`GazePipeline::process`].
    pub fn process_features(&mut self, t_s: f64, features: Option<Features>) -> GazeSample {
        let t = Instant::now();
        let mut sample = self.classify(t_s, features);
        sample.classify_ms = t.elapsed().as_secs_f64() * 1e3;
        sample
    }

    fn classify(&mut self, t_s: f64, features: Option<Features>) -> GazeSample {
        let out = self
            .classifier
            .as_ref()
            .map(|c| self.filter.update(t_s, features.as_ref(), c));
        GazeSample {
            t_s,
            face: None,
            features,
            action: out.and_then(|o| o.action),
            raw: out.and_then(|o| o.raw),
            eyes_closed: out.is_some_and(|o| o.eyes_closed),
            times: StageTimes::default(),
            classify_ms: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gaze::calibrate::{ActionStats, PROFILE_VERSION};

    fn feature(h: f32, open: f32) -> Features {
        Features {
            r_horizontal: h,
            r_vertical: 0.5,
            horizontal: h,
            vertical: 0.0,
            eye_gaze: None,
            openness: open,
            brow: 0.5,
            head_yaw: 0.0,
            head_pitch: 0.0,
            head_roll: 0.0,
            face_scale_px: 100.0,
            landmarks: Default::default(),
        }
    }

    fn profile() -> Profile {
        let s = |action, h| ActionStats {
            action,
            mean: [h, 0.0, 0.3, 0.5],
            sd: [0.02, 0.01, 0.02, 0.01],
            frames: 30,
            eye: None,
        };
        Profile {
            version: PROFILE_VERSION,
            user: "t".into(),
            features: Vec::new(),
            actions: vec![s(GazeAction::Center, 0.5), s(GazeAction::Left, 0.62)],
            neutral_head_rad: [0.0; 3],
            face_scale_px: 100.0,
            landmarks: Default::default(),
        }
    }

    #[test]
    fn recorded_samples_meet_the_classifier_and_the_filter_timed_by_their_stamps() {
        let mut p = GazePipeline::recorded(Some(profile()), &Tuning::default());
        let first = p.process_features(0.0, Some(feature(0.62, 0.3)));
        assert_eq!(
            first.action,
            Some(GazeAction::Center),
            "half a window first"
        );
        assert_eq!(first.raw.map(|r| r.action), Some(GazeAction::Left));
        assert_eq!(
            p.process_features(0.2, Some(feature(0.62, 0.3))).action,
            Some(GazeAction::Left)
        );
        let shut = p.process_features(0.25, Some(feature(0.5, 0.01)));
        assert!(shut.eyes_closed && shut.raw.is_none());
        let none = p.process_features(0.3, None);
        assert_eq!((none.action, none.raw), (None, None));
        // A new profile starts the filter again; none reads nothing.
        p.set_profile(None).unwrap();
        let f = p.process_features(0.4, Some(feature(0.62, 0.3)));
        assert_eq!((f.action, f.raw, f.eyes_closed), (None, None, false));
        assert!(f.features.is_some());
    }
}
