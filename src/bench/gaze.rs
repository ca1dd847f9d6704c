//! `gazerace bench --gaze`: the gaze pipeline's speed per stage, on every engine available. The
//! frames go through [`GazePipeline`], the path the game and the other commands use; the stage
//! times are the ones it reports.

use crate::gaze::engine::{OrtEngine, TractEngine};
use crate::gaze::source::{FileSource, FrameSource};
use crate::gaze::{Engine, FaceTracker, GazeError, GazePipeline, ModelSet};
use crate::tuning::Tuning;
use serde::Serialize;
use std::path::Path;

/// One engine's figures.
#[derive(Debug, Clone, Serialize)]
pub struct GazeBenchRow {
    /// The engine.
    pub engine: String,
    /// Frames measured (tracked frames, after one detection).
    pub frames: usize,
    /// Median / p95 of face detection, ms (it runs only when the face is not tracked).
    pub detect_ms: (f64, f64),
    /// Median / p95 of the face mesh, ms.
    pub landmarks_ms: (f64, f64),
    /// Median / p95 of the right eye's iris, ms.
    pub iris_ms: (f64, f64),
    /// Median / p95 of a tracked frame (face mesh + right iris + features), ms.
    pub frame_ms: (f64, f64),
    /// Tracked frames per second (1000 / median).
    pub frames_per_s: f64,
}

fn stats(v: Vec<f64>) -> (f64, f64) {
    let q = |p| crate::summary::percentile(&v, p).unwrap_or(f64::NAN);
    (q(0.5), q(0.95))
}

/// Runs the tracker over `input` (an image or a folder; a single image is repeated `frames`
/// times) on each engine, single-threaded.
pub fn gaze_bench(input: &Path, frames: usize) -> Result<Vec<GazeBenchRow>, GazeError> {
    let models = ModelSet::builtin();
    let mut engines: Vec<Box<dyn Engine>> = vec![Box::new(TractEngine::new(&models)?)];
    match OrtEngine::new(&models) {
        Ok(e) => engines.push(Box::new(e)),
        Err(e) => eprintln!("ONNX Runtime not measured: {e}"),
    }
    let mut rows = Vec::new();
    for engine in engines {
        let name = engine.describe();
        let mut tracker = FaceTracker::new(engine);
        let repeat = if input.is_dir() { 1 } else { frames };
        let mut source = FileSource::open(input, 30.0, repeat)?;
        let (mut det, mut lm, mut iris, mut total) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        // Detection on its own, a few times.
        let first = source
            .next_frame()
            .ok_or_else(|| GazeError::Engine("no frames".into()))??;
        for _ in 0..20 {
            let t = std::time::Instant::now();
            tracker.detect(&first.frame)?;
            det.push(t.elapsed().as_secs_f64() * 1e3);
        }
        // No profile: landmarks and features, as for a calibration.
        let mut pipe = GazePipeline::new(tracker, None, &Tuning::default());
        pipe.process(&first)?;
        let mut n = 0;
        while let Some(item) = source.next_frame() {
            let s = pipe.process(&item?)?;
            if s.times.detect_ms.is_none() {
                lm.extend(s.times.landmarks_ms);
                iris.extend(s.times.iris_ms);
                total.push(s.times.total_ms + s.classify_ms);
            }
            n += 1;
            if n >= frames {
                break;
            }
        }
        let frame = stats(total.clone());
        rows.push(GazeBenchRow {
            engine: name,
            frames: total.len(),
            detect_ms: stats(det),
            landmarks_ms: stats(lm),
            iris_ms: stats(iris),
            frame_ms: frame,
            frames_per_s: 1e3 / frame.0,
        });
    }
    Ok(rows)
}

/// The table `bench --gaze` prints.
pub fn gaze_table(rows: &[GazeBenchRow]) -> String {
    let mut s = String::from(
        "gaze pipeline, one core: median / p95, ms\n| engine | frames | detect | face mesh | right iris | tracked frame | frames/s |\n|---|---|---|---|---|---|---|\n",
    );
    let f = |(a, b): (f64, f64)| format!("{a:.2} / {b:.2}");
    for r in rows {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {:.0} |\n",
            r.engine,
            r.frames,
            f(r.detect_ms),
            f(r.landmarks_ms),
            f(r.iris_ms),
            f(r.frame_ms),
            r.frames_per_s
        );
    }
    s
}
