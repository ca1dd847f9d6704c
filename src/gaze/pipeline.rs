//! The whole gaze path for one frame: landmarks → features → reading → filtered action, with
//! timings. Used by `gazerace gaze`, `calibrate`, `bench --gaze` and the game.

use super::GazeError;
use super::classify::{ActionFilter, Classifier, FilterConfig, FilteredAction};
use super::crop::RgbFrame;
use super::face::{Face, FaceTracker, StageTimes};
use super::features::Features;
use std::time::Instant;

/// One processed frame.
#[derive(Debug, Clone)]
pub struct GazeSample {
    /// Capture time, s.
    pub t_s: f64,
    /// The face, or `None` ("no face").
    pub face: Option<Face>,
    /// Its features.
    pub features: Option<Features>,
    /// The filtered action (when a profile is loaded).
    pub action: Option<FilteredAction>,
    /// Per-stage wall times, ms; `classify_ms` is features + reading + filter.
    pub times: StageTimes,
    /// Features, reading and filter, ms.
    pub classify_ms: f64,
}

/// Landmarks, features and (with a profile) actions, frame after frame.
pub struct GazePipeline {
    /// The landmark tracker.
    pub tracker: FaceTracker,
    classifier: Option<Classifier>,
    filter: ActionFilter,
}

impl GazePipeline {
    /// A pipeline; without a classifier it measures features but reads no actions.
    pub fn new(tracker: FaceTracker, classifier: Option<Classifier>, filter: FilterConfig) -> Self {
        Self {
            tracker,
            classifier,
            filter: ActionFilter::new(filter),
        }
    }

    /// The classifier, if a profile is loaded.
    pub fn classifier(&self) -> Option<&Classifier> {
        self.classifier.as_ref()
    }

    /// Processes the frame captured at `t_s`.
    pub fn process(&mut self, frame: &RgbFrame, t_s: f64) -> Result<GazeSample, GazeError> {
        let (face, times) = self.tracker.process(frame)?;
        let t = Instant::now();
        let features = face.as_ref().map(Features::of);
        let action = self
            .classifier
            .as_ref()
            .map(|c| self.filter.update(t_s, features.as_ref(), c));
        Ok(GazeSample {
            t_s,
            face,
            features,
            action,
            times,
            classify_ms: t.elapsed().as_secs_f64() * 1e3,
        })
    }
}
