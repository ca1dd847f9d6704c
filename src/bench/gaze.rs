//! `gazerace bench --gaze`: the gaze pipeline's speed per stage, on every engine available. The
//! frames go through [`GazePipeline`], the path the game and the other commands use; the stage
//! times are the ones it reports. Given the output of `scripts/gaze/mediapipe_timing.py`
//! (MediaPipe's own time on the same frames, same machine, same run), it also prints the ratio.

use crate::gaze::engine::{OrtEngine, TractEngine};
use crate::gaze::litert::LiteRtEngine;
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
    /// The row runs MediaPipe's single face mesh with attention instead of the face mesh and
    /// iris models (LiteRT only; not the pipeline's default yet).
    pub one_model: bool,
    /// Frames measured (tracked frames, after one detection).
    pub frames: usize,
    /// Face detection, ms (it runs only when the face is not tracked).
    pub detect_ms: Percentiles,
    /// The face mesh (and the eyes, on the one-model row), ms.
    pub landmarks_ms: Percentiles,
    /// The right eye's iris model, ms (NaN on the one-model row, which runs none).
    pub iris_ms: Percentiles,
    /// A tracked frame (crops, face mesh, right iris, features), ms.
    pub frame_ms: Percentiles,
    /// Tracked frames per second (1000 / median).
    pub frames_per_s: f64,
}

/// Median, 95th and 99th percentile of a set of times, ms.
#[derive(Debug, Clone, Copy, Serialize, serde::Deserialize)]
pub struct Percentiles {
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// 99th percentile.
    pub p99: f64,
}

fn stats(v: Vec<f64>) -> Percentiles {
    let q = |p| crate::summary::percentile(&v, p).unwrap_or(f64::NAN);
    Percentiles {
        p50: q(0.5),
        p95: q(0.95),
        p99: q(0.99),
    }
}

/// What `scripts/gaze/mediapipe_timing.py` measured of MediaPipe on the same frames (the
/// fields read here; the file has more).
#[derive(Debug, Clone, serde::Deserialize)]
pub struct MediaPipeTiming {
    /// The mediapipe version that ran.
    pub mediapipe: String,
    /// Frames measured.
    pub frames: usize,
    /// face_landmark + iris_landmark (one eye) per frame, TFLite + XNNPACK, one thread, ms.
    pub models_ms: Percentiles,
    /// MediaPipe's whole Face Mesh solution with `refine_landmarks` (mesh and irises), per
    /// tracked frame, ms.
    pub face_mesh_iris_ms: Percentiles,
}

impl MediaPipeTiming {
    /// The mean of several timings of the same frames (e.g. one taken before and one after
    /// `bench --gaze`, so that a machine that slowed down in between is averaged out); `None`
    /// for none.
    pub fn mean(all: &[MediaPipeTiming]) -> Option<MediaPipeTiming> {
        let first = all.first()?;
        let n = all.len() as f64;
        let avg = |f: &dyn Fn(&MediaPipeTiming) -> Percentiles| Percentiles {
            p50: all.iter().map(|t| f(t).p50).sum::<f64>() / n,
            p95: all.iter().map(|t| f(t).p95).sum::<f64>() / n,
            p99: all.iter().map(|t| f(t).p99).sum::<f64>() / n,
        };
        Some(MediaPipeTiming {
            mediapipe: first.mediapipe.clone(),
            frames: first.frames,
            models_ms: avg(&|t| t.models_ms),
            face_mesh_iris_ms: avg(&|t| t.face_mesh_iris_ms),
        })
    }

    /// Reads the script's JSON output.
    pub fn load(path: &Path) -> Result<Self, GazeError> {
        let text = std::fs::read_to_string(path).map_err(|source| GazeError::Io {
            path: path.to_owned(),
            source,
        })?;
        serde_json::from_str(&text).map_err(|e| {
            GazeError::Engine(format!(
                "{}:{}:{}: not a mediapipe_timing.py output: {e}",
                path.display(),
                e.line(),
                e.column()
            ))
        })
    }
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
    let mut engines: Vec<(Box<dyn Engine>, bool)> =
        engines.into_iter().map(|e| (e, false)).collect();
    // LiteRT twice: the face mesh then the iris model, and MediaPipe's single face mesh with
    // attention (mesh and eyes in one pass).
    for one_model in [false, true] {
        let engine = LiteRtEngine::new(&models)
            .and_then(|e| if one_model { e.with_one_model() } else { Ok(e) });
        match engine {
            Ok(e) => engines.push((Box::new(e), one_model)),
            Err(e) => {
                eprintln!("LiteRT not measured: {e}");
                break;
            }
        }
    }
    let mut rows = Vec::new();
    for (engine, one_model) in engines {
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
        let mut pipe = GazePipeline::new(tracker, None, &Tuning::default())?;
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
            one_model,
            frames: total.len(),
            detect_ms: stats(det),
            landmarks_ms: stats(lm),
            iris_ms: stats(iris),
            frame_ms: frame,
            frames_per_s: 1e3 / frame.p50,
        });
    }
    Ok(rows)
}

/// The table `bench --gaze` prints; with MediaPipe's timing, each engine's tracked frame as a
/// ratio of MediaPipe's (models alone, and its whole mesh-and-iris solution).
pub fn gaze_table(rows: &[GazeBenchRow], mediapipe: Option<&MediaPipeTiming>) -> String {
    let mut s = String::from(
        "gaze pipeline, one thread: median / p95 / p99, ms\n| engine | frames | detect | face mesh | right iris | tracked frame | frames/s |\n|---|---|---|---|---|---|---|\n",
    );
    let f = |p: Percentiles| {
        if p.p50.is_nan() {
            "—".to_string()
        } else {
            format!("{:.2} / {:.2} / {:.2}", p.p50, p.p95, p.p99)
        }
    };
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
    if let Some(mp) = mediapipe {
        s += &format!(
            "\nMediaPipe {} on the same frames ({} frames): face mesh + iris models {}, Face Mesh with irises {}\n| engine | tracked frame ÷ MediaPipe's models (p50 / p95) | ÷ MediaPipe's Face Mesh with irises (p50 / p95) |\n|---|---|---|\n",
            mp.mediapipe,
            mp.frames,
            f(mp.models_ms),
            f(mp.face_mesh_iris_ms)
        );
        for r in rows {
            s += &format!(
                "| {} | {:.2}× / {:.2}× | {:.2}× / {:.2}× |\n",
                r.engine,
                r.frame_ms.p50 / mp.models_ms.p50,
                r.frame_ms.p95 / mp.models_ms.p95,
                r.frame_ms.p50 / mp.face_mesh_iris_ms.p50,
                r.frame_ms.p95 / mp.face_mesh_iris_ms.p95,
            );
        }
    }
    s
}
