//! Eye control flown closed loop: a virtual person calibrates in front of the virtual camera,
//! then flies one whole lap of `tracks/gazerace.ron` with their eyes — the gaze bot's
//! decisions performed by the rendered face, filmed at 30 frames/s in sim time, read by the
//! real pipeline (the fastest engine present: LiteRT, ONNX Runtime, then tract), and only the
//! pipeline's filtered action flies the drone. 13–20 s with LiteRT in the full test run on two
//! cores (December 15; it was 1–2 min with ONNX Runtime, before LiteRT; the crate is built
//! with `opt-level = 1` in debug for this).

use gazerace::airframe::Airframe;
use gazerace::bench::{BenchPilot, run_batch};
use gazerace::control::{GazeAction, action_index};
use gazerace::run::RunConfig;
use gazerace::track::Track;
use gazerace::virtual_pilot::eye_bot::EyeBotParams;
use std::path::Path;

#[test]
fn the_eye_bot_flies_a_whole_lap_through_the_real_pipeline() {
    let airframe = Airframe::default_iris();
    let track = Track::load(Path::new("tracks/gazerace.ron"), airframe.span_m()).unwrap();
    let params = EyeBotParams::default();
    let seed = 1;
    let runs = run_batch(
        &track,
        &airframe,
        &BenchPilot::EyeBot(Box::new(params)),
        RunConfig::default(),
        &[seed],
        gazerace::bench::Batch {
            threads: 1,
            progress: false,
            keep_recordings: false,
            keep_events: true,
            ..Default::default()
        },
    )
    .unwrap();
    let run = &runs[0];
    assert!(run.crash.is_none(), "crashed: {:?}", run.crash);
    let lap = run.laps.first().expect("a lap");
    assert!(lap.completed && !lap.crashed, "{lap:?}");
    assert_eq!((lap.gates_passed, lap.gates_missed), (7, 0), "{lap:?}");
    let eye = run.eye.as_ref().expect("the eye bot's log");
    assert_eq!(
        eye.false_raises, 0,
        "a raise nobody meant would land the drone"
    );
    assert!(
        eye.raw_accuracy > 0.8,
        "raw per-frame accuracy {:.3}",
        eye.raw_accuracy
    );
    assert!(eye.frames > 1000, "{} frames", eye.frames);
    // It flew with its eyes: steering was meant, and the pipeline's filtered output flew it.
    let steered: u64 = [
        GazeAction::Left,
        GazeAction::Right,
        GazeAction::FarLeft,
        GazeAction::FarRight,
    ]
    .into_iter()
    .map(|a| {
        let i = action_index(a);
        eye.filtered.counts[i][i]
    })
    .sum();
    assert!(steered > 30, "{steered} frames steered as meant");
}
