//! What the bench reports of an eye-bot run: frames filmed, how the pipeline read them against
//! what the virtual person meant, false raises, and how long an intent took to be flown.

use crate::control::{Confusion, GazeAction};
use crate::virtual_pilot::eye_bot::EyeBotLog;
use serde::Serialize;

/// An eye-bot run's recognition figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EyeSummary {
    /// Frames filmed and read.
    pub frames: u64,
    /// Raw per-frame readings that matched the intent.
    pub raw_accuracy: f64,
    /// Filtered actions that matched the intent, over every frame (transitions included, no
    /// reading counting as a miss; `gaze eval` scores held frames only, so its figure is higher).
    pub filtered_accuracy: f64,
    /// Filtered `raise` onsets that were not meant.
    pub false_raises: u64,
    /// Intent → filtered action, median and 95th percentile, s (`None` with no change seen).
    pub decision_latency_s: (Option<f64>, Option<f64>),
    /// Capture → sim latency carried for every frame, s (the pipeline's time, fixed).
    pub pipeline_latency_s: f64,
    /// Intended against raw reading.
    pub raw: Confusion,
    /// Intended against filtered action.
    pub filtered: Confusion,
    /// Per frame: sim time (s), intended, raw and filtered action.
    pub per_frame: Vec<(f64, GazeAction, Option<GazeAction>, Option<GazeAction>)>,
}

impl EyeSummary {
    /// The summary of an eye bot's log; `latency_s` is the latency it carried.
    pub fn of(log: &EyeBotLog, latency_s: f64) -> Self {
        let q = |p| crate::summary::percentile(&log.decision_latency_s, p);
        Self {
            frames: log.frames,
            raw_accuracy: log.raw.accuracy(),
            filtered_accuracy: log.filtered.hit_rate(),
            false_raises: log.false_raises,
            decision_latency_s: (q(0.5), q(0.95)),
            pipeline_latency_s: latency_s,
            raw: log.raw.clone(),
            filtered: log.filtered.clone(),
            per_frame: log.per_frame.clone(),
        }
    }
}

/// One line per eye-bot run: frames, accuracies, false raises, decision latency.
pub fn eye_table(runs: &[super::BenchRun]) -> String {
    let mut s = String::from(
        "| seed | frames | raw | filtered | false raises | decision latency p50 / p95, s |\n|---|---|---|---|---|---|\n",
    );
    for r in runs {
        let Some(e) = &r.eye else { continue };
        let f = |v: Option<f64>| v.map(|x| format!("{x:.2}")).unwrap_or_else(|| "-".into());
        s += &format!(
            "| {} | {} | {:.1} % | {:.1} % | {} | {} / {} |\n",
            r.seed,
            e.frames,
            100.0 * e.raw_accuracy,
            100.0 * e.filtered_accuracy,
            e.false_raises,
            f(e.decision_latency_s.0),
            f(e.decision_latency_s.1)
        );
    }
    s
}

/// Median and 95th percentile of rendering one virtual-pilot frame (640×480, the default
/// person, over `frames` frames of the tour), ms: to set beside the pipeline's tracked frame.
pub fn virtual_render_ms(frames: usize) -> Result<(f64, f64), crate::virtual_pilot::FaceError> {
    let mut camera = crate::virtual_pilot::VirtualCamera::new(1)?;
    let mut times = Vec::with_capacity(frames);
    for k in 0..frames.max(1) {
        let intent = GazeAction::ALL[k / 15 % GazeAction::ALL.len()];
        let t0 = std::time::Instant::now();
        let frame = camera.capture(k as f64 / 30.0, intent);
        times.push(t0.elapsed().as_secs_f64() * 1e3);
        // Handed back once read, as the eye bot and `gaze eval` do.
        camera.recycle(frame.frame);
    }
    let q = |p| crate::summary::percentile(&times, p).unwrap_or(f64::NAN);
    Ok((q(0.5), q(0.95)))
}
