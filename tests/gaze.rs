//! The gaze pipeline on a real face (NASA's astronaut photo, from scikit-image): landmarks
//! against MediaPipe's own output, both engines, faces that are not there, broken files,
//! iris moved within the eye, the classifier's filters on synthetic streams, and the one
//! pipeline that frames and recorded samples both go through.

mod common;

use common::{feature, synthetic_profile};
use gazerace::control::GazeAction;
use gazerace::gaze::calibrate::ActionStats;
use gazerace::gaze::classify::Rejection;
use gazerace::gaze::engine::{OrtEngine, TractEngine, find_onnxruntime};
use gazerace::gaze::litert::LiteRtEngine;
use gazerace::gaze::source::load_image;
use gazerace::gaze::source::{FileSource, FrameSource, TimedFrame};
use gazerace::gaze::{
    ActionFilter, Calibration, CalibrationStep, Classifier, Engine, FaceTracker, Features,
    GazeError, GazePipeline, LandmarkModel, Model, ModelSet, Profile, RgbFrame,
};
use gazerace::tuning::{ClassifierTuning, FilterTuning, Tuning};
use glam::Vec2;
use std::path::Path;

const IMAGE: &str = "tests/data/astronaut.png";

struct Reference {
    /// MediaPipe's 468-point face mesh (static mode: from its detector's crop).
    landmarks: Vec<Vec2>,
    /// The irises of its Face Mesh with irises (the single model's).
    right_iris: Vec2,
    left_iris: Vec2,
    /// The iris model's right iris on MediaPipe's crop of `landmarks`' eye (MediaPipe Iris).
    iris_model_right: Vec2,
    score: f32,
    /// MediaPipe's Face Mesh with irises: 468 refined mesh points, then the two irises…
    with_attention: Vec<Vec2>,
    /// …and the same in video mode, the image's fifth showing (tracked, as a webcam's frames).
    with_attention_tracked: Vec<Vec2>,
}

fn reference() -> Reference {
    let v: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string("tests/data/astronaut_reference.json").unwrap(),
    )
    .unwrap();
    let pt = |p: &serde_json::Value| {
        Vec2::new(p[0].as_f64().unwrap() as f32, p[1].as_f64().unwrap() as f32)
    };
    Reference {
        landmarks: v["landmarks_px"]
            .as_array()
            .unwrap()
            .iter()
            .map(pt)
            .collect(),
        right_iris: pt(&v["right_iris_center_px"]),
        left_iris: pt(&v["left_iris_center_px"]),
        iris_model_right: pt(&v["iris_model_right_px"]),
        score: v["detector_score"].as_f64().unwrap() as f32,
        with_attention: v["with_attention_px"]
            .as_array()
            .unwrap()
            .iter()
            .map(pt)
            .collect(),
        with_attention_tracked: v["with_attention_tracked_px"]
            .as_array()
            .unwrap()
            .iter()
            .map(pt)
            .collect(),
    }
}

/// The engines to test: tract always; ONNX Runtime and LiteRT when installed (required under
/// CI).
fn engines() -> Vec<Box<dyn Engine>> {
    let models = ModelSet::builtin();
    let mut v: Vec<Box<dyn Engine>> = vec![Box::new(TractEngine::new(&models).unwrap())];
    match OrtEngine::new(&models) {
        Ok(e) => v.push(Box::new(e)),
        Err(e) if std::env::var_os("CI").is_some() => {
            panic!("CI is set but ONNX Runtime is unavailable: {e}")
        }
        Err(e) => eprintln!("ONNX Runtime not tested: {e}"),
    }
    match LiteRtEngine::new(&models) {
        Ok(e) => v.push(Box::new(e)),
        Err(e) if std::env::var_os("CI").is_some() => {
            panic!("CI is set but LiteRT is unavailable: {e}")
        }
        Err(e) => eprintln!("LiteRT not tested: {e}"),
    }
    v
}

#[test]
fn astronaut_landmarks_and_irises_match_mediapipe_on_every_engine() {
    let frame = load_image(Path::new(IMAGE)).unwrap();
    let r = reference();
    for engine in engines() {
        let name = engine.describe();
        let mut tracker = FaceTracker::new(engine).with_both_eyes(true);
        let dets = tracker.detect(&frame).unwrap();
        assert_eq!(dets.len(), 1, "{name}: one face");
        assert!(
            (dets[0].score - r.score).abs() < 0.02,
            "{name}: detector score {} vs {}",
            dets[0].score,
            r.score
        );
        let (face, times) = tracker.process(&frame).unwrap();
        let face = face.unwrap_or_else(|| panic!("{name}: no face"));
        assert!(times.detect_ms.is_some(), "the first frame detects");
        let errors: Vec<f32> = face
            .landmarks
            .iter()
            .zip(&r.landmarks)
            .map(|(a, b)| (a.truncate() - *b).length())
            .collect();
        let mean = errors.iter().sum::<f32>() / errors.len() as f32;
        let right = (face.right_eye.iris_center - r.iris_model_right).length();
        let left_eye = face.left_eye.as_ref().expect("both eyes were asked for");
        let left = (left_eye.iris_center - r.left_iris).length();
        eprintln!(
            "{name}: mean landmark error {mean:.3} px (max {:.3}), iris errors {right:.3} / {left:.3} px",
            errors.iter().cloned().fold(0.0, f32::max)
        );
        // The bounds the inference-speed work keeps. Measured, the crops mapped as MediaPipe
        // maps them: mesh 0.008 px, right iris (against the iris model's own) 0.01 px, left
        // iris (against the single model's, the only one MediaPipe's solution gives) 0.15 px.
        assert!(mean <= 0.6, "{name}: mean landmark error {mean} px");
        assert!(
            right <= 0.2,
            "{name}: right iris {} vs {}",
            face.right_eye.iris_center,
            r.iris_model_right
        );
        assert!(
            left <= 0.2,
            "{name}: left iris {} vs {}",
            left_eye.iris_center,
            r.left_iris
        );
        // The next frame is tracked from these landmarks, not detected, and lands in the same place.
        assert!(tracker.is_tracking());
        let (again, times) = tracker.process(&frame).unwrap();
        assert!(
            times.detect_ms.is_none(),
            "{name}: tracked frame ran the detector"
        );
        let again = again.unwrap();
        assert!((again.right_eye.iris_center - r.iris_model_right).length() <= 1.0);
    }
}

/// The mesh points the face mesh with attention refines, as its `Landmarks2TransformMatrix`
/// nodes list them (MediaPipe's refinement writes each eye's 71 and the lips' 80 points there):
/// the subject's right eye (its contour point k is mesh point `RIGHT_EYE[k]`)…
const RIGHT_EYE: [usize; 71] = [
    33, 7, 163, 144, 145, 153, 154, 155, 133, 246, 161, 160, 159, 158, 157, 173, 130, 25, 110, 24,
    23, 22, 26, 112, 243, 247, 30, 29, 27, 28, 56, 190, 226, 31, 228, 229, 230, 231, 232, 233, 244,
    113, 225, 224, 223, 222, 221, 189, 35, 124, 46, 53, 52, 65, 143, 111, 117, 118, 119, 120, 121,
    128, 245, 156, 70, 63, 105, 66, 107, 55, 193,
];
/// …the left eye…
const LEFT_EYE: [usize; 71] = [
    263, 249, 390, 373, 374, 380, 381, 382, 362, 466, 388, 387, 386, 385, 384, 398, 359, 255, 339,
    254, 253, 252, 256, 341, 463, 467, 260, 259, 257, 258, 286, 414, 446, 261, 448, 449, 450, 451,
    452, 453, 464, 342, 445, 444, 443, 442, 441, 413, 265, 353, 276, 283, 282, 295, 372, 340, 346,
    347, 348, 349, 350, 357, 465, 383, 300, 293, 334, 296, 336, 285, 417,
];
/// …and the lips.
const LIPS: [usize; 80] = [
    61, 146, 91, 181, 84, 17, 314, 405, 321, 375, 291, 185, 40, 39, 37, 0, 267, 269, 270, 409, 78,
    95, 88, 178, 87, 14, 317, 402, 318, 324, 308, 191, 80, 81, 82, 13, 312, 311, 310, 415, 76, 77,
    90, 180, 85, 16, 315, 404, 320, 307, 306, 184, 74, 73, 72, 11, 302, 303, 304, 408, 62, 96, 89,
    179, 86, 15, 316, 403, 319, 325, 292, 183, 42, 41, 38, 12, 268, 271, 272, 407,
];

/// A single-model face against MediaPipe's refined landmarks (`reference`: 468 mesh points,
/// then the irises), px: the right iris, the right eye's 71 points (mean) and the mesh points
/// neither eye nor the lips refine (mean).
fn single_model_errors(face: &gazerace::gaze::Face, reference: &[Vec2]) -> (f32, f32, f32) {
    let mean = |d: Vec<f32>| d.iter().sum::<f32>() / d.len() as f32;
    let iris = (face.right_eye.iris_center - reference[468]).length();
    let eye = mean(
        face.right_eye
            .region
            .iter()
            .zip(RIGHT_EYE)
            .map(|(p, i)| (*p - reference[i]).length())
            .collect(),
    );
    let refined = |i: &usize| RIGHT_EYE.contains(i) || LEFT_EYE.contains(i) || LIPS.contains(i);
    let mesh = mean(
        (0..468)
            .filter(|i| !refined(i))
            .map(|i| (face.point(i) - reference[i]).length())
            .collect(),
    );
    (iris, eye, mesh)
}

#[test]
fn the_single_face_mesh_with_attention_matches_mediapipe_s_face_mesh_with_irises() {
    let frame = load_image(Path::new(IMAGE)).unwrap();
    let r = reference();
    let engine = match LiteRtEngine::new(&ModelSet::builtin()) {
        Ok(e) => e,
        Err(e) if std::env::var_os("CI").is_some() => {
            panic!("CI is set but LiteRT is unavailable: {e}")
        }
        Err(e) => return eprintln!("LiteRT not tested: {e}"),
    };
    let mut tracker = FaceTracker::new(Box::new(engine.with_one_model().unwrap()));
    // The detected frame (from the detector's crop, as MediaPipe's reference was made).
    let (face, times) = tracker.process(&frame).unwrap();
    let face = face.unwrap();
    assert_eq!(tracker.model(), LandmarkModel::FaceMeshWithAttention);
    assert_eq!(face.model, LandmarkModel::FaceMeshWithAttention);
    assert!(
        times.detect_ms.is_some() && times.iris_ms.is_none(),
        "one model, no iris model"
    );
    let (iris, eye, mesh) = single_model_errors(&face, &r.with_attention);
    eprintln!("one model: iris {iris:.3} px, right eye {eye:.3} px, mesh {mesh:.3} px");
    // Measured 0.005 px (iris), 0.007 px (eye) and 0.010 px (mesh), the crops mapped as
    // MediaPipe maps them (0.32, 0.32 and 0.69 px when the detector's input was sampled at its
    // pixels' centres, 1.5 px off MediaPipe's): the bounds the two models keep.
    assert!(
        iris <= 0.2,
        "right iris {} vs {}",
        face.right_eye.iris_center,
        r.right_iris
    );
    assert!(eye <= 0.6, "right eye's contour {eye} px from MediaPipe's");
    assert!(mesh <= 0.6, "mesh {mesh} px from MediaPipe's");
    assert_eq!(face.right_eye.region.len(), 71);
    // Tracked frames (each run goes through every custom node again): the fifth showing
    // against MediaPipe's own in video mode.
    let mut face = face;
    for _ in 0..4 {
        let (again, times) = tracker.process(&frame).unwrap();
        assert!(times.detect_ms.is_none());
        assert_eq!(tracker.model(), LandmarkModel::FaceMeshWithAttention);
        face = again.unwrap();
    }
    // Its brow is the refined eye region's (the 67th point, over mesh point 105).
    let f = Features::of(&face);
    assert_eq!(f.landmarks, LandmarkModel::FaceMeshWithAttention);
    let corners = (face.right_eye.region[0] + face.right_eye.region[8]) / 2.0;
    assert!((face.right_eye.region[66] - face.point(105)).length() < 3.0);
    assert!(f.brow > 0.1 && (face.right_eye.region[66] - corners).length() > 0.0);
    let (iris, eye, mesh) = single_model_errors(&face, &r.with_attention_tracked);
    eprintln!("one model, tracked: iris {iris:.3} px, right eye {eye:.3} px, mesh {mesh:.3} px");
    assert!(
        iris <= 0.2 && eye <= 0.6 && mesh <= 0.6,
        "tracked: {iris} / {eye} / {mesh} px"
    );
}

#[test]
fn an_engine_without_the_single_model_runs_the_two_models() {
    let frame = load_image(Path::new(IMAGE)).unwrap();
    let r = reference();
    let engine = TractEngine::new(&ModelSet::builtin()).unwrap();
    let mut tracker = FaceTracker::new(Box::new(engine));
    assert_eq!(
        tracker.model(),
        LandmarkModel::FaceMeshAndIris,
        "tract has no custom kernels"
    );
    assert!(!tracker.can_run(LandmarkModel::FaceMeshWithAttention));
    assert_eq!(tracker.preferred_model(), LandmarkModel::FaceMeshAndIris);
    let (face, times) = tracker.process(&frame).unwrap();
    assert!(times.iris_ms.is_some(), "the iris model ran");
    let face = face.unwrap();
    assert_eq!(face.model, LandmarkModel::FaceMeshAndIris);
    assert!((face.right_eye.iris_center - r.iris_model_right).length() <= 0.2);
    // A profile of the single model's landmarks cannot be read here: a clear error, and the
    // tracker and the pipeline stay as they were.
    let err = tracker
        .use_model(LandmarkModel::FaceMeshWithAttention)
        .unwrap_err();
    assert!(matches!(err, GazeError::LandmarkModel { .. }));
    assert!(err.to_string().contains("--engine litert-one"), "{err}");
    assert_eq!(tracker.model(), LandmarkModel::FaceMeshAndIris);
    let profile = Profile {
        landmarks: LandmarkModel::FaceMeshWithAttention,
        ..synthetic_profile()
    };
    let mut pipe = GazePipeline::new(tracker, None, &Tuning::default()).unwrap();
    assert!(pipe.set_profile(Some(profile.clone())).is_err());
    assert!(pipe.classifier().is_none(), "features only, no actions");
    assert!(pipe.process(&timed(0.0, &frame)).unwrap().action.is_none());
}

/// `frame` captured at `t_s`.
fn timed(t_s: f64, frame: &RgbFrame) -> TimedFrame {
    TimedFrame {
        frame: frame.clone(),
        t_s,
        captured: std::time::Instant::now(),
    }
}

#[test]
fn a_profile_is_read_with_the_landmark_models_it_was_calibrated_with() {
    let frame = load_image(Path::new(IMAGE)).unwrap();
    let engine = match LiteRtEngine::new(&ModelSet::builtin()) {
        Ok(e) => e.with_one_model().unwrap(),
        Err(e) if std::env::var_os("CI").is_some() => {
            panic!("CI is set but LiteRT is unavailable: {e}")
        }
        Err(e) => return eprintln!("LiteRT not tested: {e}"),
    };
    let tracker = FaceTracker::new(Box::new(engine));
    assert_eq!(
        tracker.preferred_model(),
        LandmarkModel::FaceMeshWithAttention
    );
    let mut pipe = GazePipeline::new(tracker, None, &Tuning::default()).unwrap();
    let model_of = |pipe: &mut GazePipeline, t_s| {
        let s = pipe.process(&timed(t_s, &frame)).unwrap();
        let f = s.features.expect("a face");
        assert_eq!(s.face.unwrap().model, f.landmarks);
        f.landmarks
    };
    assert_eq!(
        model_of(&mut pipe, 0.0),
        LandmarkModel::FaceMeshWithAttention
    );
    // A profile from before (the face mesh and iris models) switches the tracker to them…
    pipe.set_profile(Some(synthetic_profile())).unwrap();
    assert_eq!(pipe.landmarks(), Some(LandmarkModel::FaceMeshAndIris));
    assert_eq!(model_of(&mut pipe, 0.1), LandmarkModel::FaceMeshAndIris);
    // …dropping it keeps them, and a new calibration takes the engine's best again.
    pipe.set_profile(None).unwrap();
    assert_eq!(model_of(&mut pipe, 0.2), LandmarkModel::FaceMeshAndIris);
    pipe.use_landmarks(None).unwrap();
    assert_eq!(
        model_of(&mut pipe, 0.3),
        LandmarkModel::FaceMeshWithAttention
    );
}

#[test]
fn features_of_other_landmark_models_are_not_read_nor_calibrated() {
    // A classifier of the face mesh and iris models reads no action from the single
    // model's features, however close they are.
    let profile = synthetic_profile();
    let c = Classifier::new(profile.clone(), ClassifierTuning::default());
    let left = profile.stats(GazeAction::Left).unwrap().mean;
    let mine = feature(left[0], left[1], left[2], left[3]);
    assert_eq!(c.read(&mine).action, GazeAction::Left);
    let other = Features {
        landmarks: LandmarkModel::FaceMeshWithAttention,
        ..mine
    };
    let r = c.read(&other);
    assert_eq!(
        (r.action, r.rejected),
        (GazeAction::Center, Some(Rejection::OtherLandmarks))
    );
    // A calibration keeps to the first frame's models (a frame of others waits, as one
    // with no face does) and its profile says which they were.
    let mut cal = Calibration::new(&[GazeAction::Center, GazeAction::Left], 0.0, 2);
    let at = |f: Features, h: f32, k: usize| Features {
        horizontal: h,
        openness: f.openness + 0.01 * k as f32,
        ..f
    };
    // `center` from the first and third frames, the second skipped; then `left` waits.
    for (k, f) in [other, mine, other, mine, mine].into_iter().enumerate() {
        cal.feed(k as f64 * 0.1, Some(&at(f, 0.5, k)));
    }
    assert_eq!(
        cal.step(0.5),
        CalibrationStep::Capture {
            action: GazeAction::Left,
            got: 0,
            of: 2
        }
    );
    for k in 5..7 {
        cal.feed(k as f64 * 0.1, Some(&at(other, 0.7, k)));
    }
    let p = cal.profile("u").expect("done");
    assert_eq!(p.landmarks, LandmarkModel::FaceMeshWithAttention);
    assert_eq!(p.actions[0].frames, 2);
    assert_eq!(cal.skipped(), 3);
    // Frames settling before the first capture do not choose the models (the tracker may
    // switch meanwhile): the first captured frame does.
    let mut cal = Calibration::new(&[GazeAction::Center, GazeAction::Left], 0.5, 2);
    cal.feed(0.0, Some(&at(mine, 0.5, 0)));
    for (k, f) in [other; 5].into_iter().enumerate() {
        let h = if k < 2 { 0.5 } else { 0.7 };
        cal.feed(0.5 + k as f64 * 0.6, Some(&at(f, h, k)));
    }
    assert_eq!(cal.profile("u").expect("done").landmarks, other.landmarks);
    assert_eq!(cal.skipped(), 0);
    // A redo takes only its profile's models.
    let mut redo = Calibration::new(&[GazeAction::Left], 0.0, 2).against(
        &ClassifierTuning::default(),
        Some(&cal.profile("u").unwrap()),
    );
    redo.feed(0.0, Some(&at(mine, 0.7, 0)));
    assert_eq!(redo.skipped(), 1);
    // Through the filter, features of other models than the profile's are no face: the
    // drone holds, then lands, and the reading says why.
    let mut pipe = GazePipeline::recorded(Some(profile), &Tuning::default());
    let read = pipe.process_features(0.0, Some(other));
    assert_eq!(read.action, None);
    assert_eq!(
        read.raw.map(|r| r.rejected),
        Some(Some(Rejection::OtherLandmarks))
    );
}

#[test]
fn a_profile_written_before_the_landmark_models_were_recorded_is_the_two_models() {
    let dir = std::env::temp_dir().join(format!("gazerace-gaze-{}-old", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("old.profile.json");
    let mut json = serde_json::to_value(synthetic_profile()).unwrap();
    json.as_object_mut().unwrap().remove("landmarks");
    std::fs::write(&path, json.to_string()).unwrap();
    let p = Profile::load(&path).unwrap();
    assert_eq!(p.landmarks, LandmarkModel::FaceMeshAndIris);
    // And one that names them keeps them.
    let single = Profile {
        landmarks: LandmarkModel::FaceMeshWithAttention,
        ..synthetic_profile()
    };
    single.save(&path).unwrap();
    assert!(
        std::fs::read_to_string(&path)
            .unwrap()
            .contains("face-mesh-with-attention")
    );
    assert_eq!(Profile::load(&path).unwrap(), single);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_engines_agree_within_1e_4() {
    let mut all = engines();
    if all.len() < 2 {
        eprintln!("skipping: only tract is installed");
        return;
    }
    let mut tract = all.remove(0);
    let frame = load_image(Path::new(IMAGE)).unwrap();
    for other in &mut all {
        let name = other.describe();
        for model in Model::ALL {
            let n = model.input_size();
            let roi = gazerace::gaze::Roi {
                center: Vec2::new(225.0, 130.0),
                side: if model == Model::Iris { 50.0 } else { 260.0 },
                rotation: 0.05,
            };
            let mut input = Vec::new();
            roi.sample(&frame, n, 0.0, 1.0, false, &mut input);
            let (mut a, mut b) = (Vec::new(), Vec::new());
            other.run(model, &input, &mut a).unwrap();
            tract.run(model, &input, &mut b).unwrap();
            assert_eq!(a.len(), b.len(), "{name}: {model:?} outputs");
            for (x, y) in a.iter().zip(&b) {
                assert_eq!(x.len(), y.len());
                // Landmark outputs are in crop pixels (0..192); compare relative to their scale.
                let scale = x.iter().fold(1.0f32, |m, v| m.max(v.abs()));
                let worst = x
                    .iter()
                    .zip(y)
                    .map(|(p, q)| (p - q).abs())
                    .fold(0.0, f32::max);
                assert!(
                    worst / scale <= 1e-4,
                    "{name} vs tract, {model:?}: max difference {worst} (scale {scale})"
                );
            }
        }
    }
}

#[test]
fn frames_without_a_face_give_no_face_never_an_action() {
    let models = ModelSet::builtin();
    let mut tracker = FaceTracker::new(Box::new(TractEngine::new(&models).unwrap()));
    let grey = RgbFrame {
        width: 640,
        height: 480,
        data: vec![128; 640 * 480 * 3],
    };
    let mut state = 12345u32;
    let noise = RgbFrame {
        width: 320,
        height: 240,
        data: (0..320 * 240 * 3)
            .map(|_| {
                state = state.wrapping_mul(1_103_515_245).wrapping_add(12345);
                (state >> 16) as u8
            })
            .collect(),
    };
    for f in [&grey, &noise] {
        let (face, _) = tracker.process(f).unwrap();
        assert!(face.is_none());
    }
    // A face that leaves the frame: tracked, then gone, then detected again.
    let astro = load_image(Path::new(IMAGE)).unwrap();
    assert!(tracker.process(&astro).unwrap().0.is_some());
    assert!(
        tracker.process(&grey).unwrap().0.is_none(),
        "lost face is not read from the stale crop"
    );
    assert!(!tracker.is_tracking());
    assert!(tracker.process(&astro).unwrap().0.is_some());
    // With a profile, no face is no action.
    let mut filter = ActionFilter::new(FilterTuning::default());
    let c = Classifier::new(synthetic_profile(), ClassifierTuning::default());
    assert_eq!(filter.update(0.0, None, &c).action, None);
}

#[test]
fn a_corrupt_model_file_is_a_clear_error() {
    let dir = std::env::temp_dir().join(format!("gazerace-models-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for m in Model::ALL {
        std::fs::write(dir.join(m.file_name()), b"this is not an onnx file").unwrap();
        std::fs::write(dir.join(m.tflite_name()), b"this is not a tflite file").unwrap();
    }
    let models = ModelSet::from_dir(&dir).unwrap();
    let err = TractEngine::new(&models)
        .err()
        .expect("garbage does not load");
    assert!(
        matches!(
            err,
            GazeError::Model {
                model: "face_detection_short_range.onnx",
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("face_detection_short_range.onnx"));
    match LiteRtEngine::new(&models) {
        Err(GazeError::Model { model, message }) => {
            assert_eq!(model, "face_detection_short_range.tflite", "{message}");
        }
        Err(GazeError::Engine(no_library)) => {
            assert!(
                std::env::var_os("CI").is_none(),
                "CI needs LiteRT: {no_library}"
            )
        }
        Err(other) => panic!("{other}"),
        Ok(_) => panic!("LiteRT loaded a text file as a model"),
    }
    // Half a real model is refused too, not run.
    let real = ModelSet::builtin();
    let half = &real.tflite(Model::FaceDetector)[..real.tflite(Model::FaceDetector).len() / 2];
    std::fs::write(dir.join(Model::FaceDetector.tflite_name()), half).unwrap();
    if let Err(GazeError::Model { model, .. }) =
        LiteRtEngine::new(&ModelSet::from_dir(&dir).unwrap())
    {
        assert_eq!(model, "face_detection_short_range.tflite");
    } else {
        assert!(
            std::env::var_os("CI").is_none() && gazerace::gaze::litert::find_litert().is_none(),
            "a truncated model was accepted"
        );
    }
    let missing = ModelSet::from_dir(&dir.join("nowhere")).err().unwrap();
    assert!(missing.to_string().contains("nowhere"), "{missing}");
    let _ = find_onnxruntime(); // never panics, whatever the machine has
}

/// The astronaut with the subject's right iris moved by `d` px (a local warp inside the eye).
fn move_iris(src: &RgbFrame, center: Vec2, radius: f32, d: Vec2) -> RgbFrame {
    let mut out = src.clone();
    let (w, h) = (src.width as i32, src.height as i32);
    let r0 = radius * 0.9;
    let r1 = radius * 2.2;
    for y in (center.y - r1) as i32..=(center.y + r1) as i32 {
        for x in (center.x - r1) as i32..=(center.x + r1) as i32 {
            if x < 0 || y < 0 || x >= w || y >= h {
                continue;
            }
            let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let r = (p - center - d).length();
            let t = ((r1 - r) / (r1 - r0)).clamp(0.0, 1.0);
            let weight = t * t * (3.0 - 2.0 * t);
            let s = p - d * weight;
            let (sx, sy) = ((s.x - 0.5).round() as i32, (s.y - 0.5).round() as i32);
            if sx >= 0 && sy >= 0 && sx < w && sy < h {
                let (i, j) = (((y * w + x) * 3) as usize, ((sy * w + sx) * 3) as usize);
                out.data[i..i + 3].copy_from_slice(&src.data[j..j + 3]);
            }
        }
    }
    out
}

#[test]
fn irises_moved_within_the_eye_are_classified_after_a_calibration() {
    let models = ModelSet::builtin();
    let mut tracker = FaceTracker::new(Box::new(TractEngine::new(&models).unwrap()));
    let astro = load_image(Path::new(IMAGE)).unwrap();
    let (face, _) = tracker.process(&astro).unwrap();
    let face = face.unwrap();
    let c = face.right_eye.iris_center;
    let radius = (face.right_eye.iris_contour[0] - c).length();
    let axis = (face.point(133) - face.point(33)).normalize();
    let up = Vec2::new(axis.y, -axis.x);
    // The subject's right eye: towards the inner corner is the subject looking to their left.
    let moves = [
        (GazeAction::Center, Vec2::ZERO),
        (GazeAction::Left, axis * 2.6),
        (GazeAction::Right, -axis * 2.6),
        (GazeAction::Up, up * 1.6),
        (GazeAction::Down, -up * 1.6),
    ];
    let mut features = |d: Vec2| {
        tracker.reset();
        let (f, _) = tracker.process(&move_iris(&astro, c, radius, d)).unwrap();
        Features::of(&f.expect("face"))
    };
    let actions: Vec<GazeAction> = moves.iter().map(|m| m.0).collect();
    let mut cal = Calibration::new(&actions, 0.0, 4);
    let mut t = 0.0;
    for (_, d) in moves {
        for k in 0..4 {
            // Calibration frames: the move with a little jitter.
            let jitter = Vec2::new(0.15 * (k as f32 - 1.5), 0.1 * ((k % 2) as f32 - 0.5));
            let f = features(d + jitter);
            cal.feed(t, Some(&f));
            t += 0.1;
        }
    }
    let profile = cal.profile("astronaut").expect("calibrated");
    let classifier = Classifier::new(profile, ClassifierTuning::default());
    for (action, d) in moves {
        for scale in [0.85f32, 1.15] {
            let f = features(d * scale);
            let r = classifier.read(&f);
            assert_eq!(
                r.action, action,
                "moved {:?} × {scale}: read {:?} ({:?})",
                d, r.action, r.rejected
            );
        }
    }
}

#[test]
fn the_filter_needs_a_majority_ignores_blinks_and_head_turns_and_wants_a_held_raise() {
    let c = Classifier::new(synthetic_profile(), ClassifierTuning::default());
    let mut f = ActionFilter::new(FilterTuning::default());
    let dt = 1.0 / 30.0;
    let mut t = 0.0;
    let mut noise = 7u32;
    let mut jitter = || {
        noise = noise.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        ((noise >> 8) as f32 / (1u32 << 24) as f32 - 0.5) * 0.02
    };
    let run = |f: &mut ActionFilter, t: &mut f64, x: Features, secs: f64| {
        let mut out = Vec::new();
        let n = (secs / dt).round() as usize;
        for _ in 0..n {
            out.push(f.update(*t, Some(&x), &c).action.unwrap());
            *t += dt;
        }
        out
    };
    // Looking left with noise: switches only once half a window has been read.
    let mut left = feature(0.62 + jitter(), 0.0, 0.30, 0.50);
    let out = run(&mut f, &mut t, left, 0.5);
    let first = out
        .iter()
        .position(|a| *a == GazeAction::Left)
        .expect("left is read");
    assert!(first as f64 * dt >= 0.15 - 1e-9, "after {first} frames");
    assert!(out[first..].iter().all(|a| *a == GazeAction::Left));
    // A blink (eyes shut 0.2 s) changes nothing; it is not a squint.
    let out = run(&mut f, &mut t, feature(0.5, 0.0, 0.02, 0.5), 0.2);
    assert!(out.iter().all(|a| *a == GazeAction::Left), "{out:?}");
    left.openness = 0.30;
    assert!(
        run(&mut f, &mut t, left, 0.2)
            .iter()
            .all(|a| *a == GazeAction::Left)
    );
    // Eyes closed for long: hold.
    let out = run(&mut f, &mut t, feature(0.5, 0.0, 0.02, 0.5), 1.0);
    assert_eq!(*out.last().unwrap(), GazeAction::Center);
    // A real squint is read as squint.
    let out = run(&mut f, &mut t, feature(0.5, -0.01, 0.16, 0.48), 0.5);
    assert_eq!(*out.last().unwrap(), GazeAction::Squint);
    // Head turned: no gaze reading, the drone holds.
    let mut turned = feature(0.75, 0.0, 0.30, 0.50);
    turned.head_yaw = 0.5;
    assert_eq!(c.read(&turned).rejected, Some(Rejection::HeadMoved));
    assert_eq!(
        *run(&mut f, &mut t, turned, 0.5).last().unwrap(),
        GazeAction::Center
    );
    // A brief brow raise does nothing; a held one is raise.
    let raise = feature(0.5, 0.0, 0.36, 0.62);
    assert!(
        run(&mut f, &mut t, raise, 0.4)
            .iter()
            .all(|a| *a != GazeAction::Raise)
    );
    assert!(
        run(&mut f, &mut t, feature(0.5, 0.0, 0.30, 0.50), 0.3)
            .iter()
            .all(|a| *a != GazeAction::Raise)
    );
    let out = run(&mut f, &mut t, raise, 1.0);
    let k = out
        .iter()
        .position(|a| *a == GazeAction::Raise)
        .expect("held raise");
    assert!(k as f64 * dt >= 0.7 - 1e-9);
    // Far from everything: center.
    assert_eq!(
        c.read(&feature(0.5, 0.5, 0.9, 0.9)).rejected,
        Some(Rejection::TooFar)
    );
}

/// A frame on the line from action `a`'s calibrated mean to `b`'s, nearer `a` by `margin_sd`
/// (in `c`'s distance).
fn between(c: &Classifier, a: GazeAction, b: GazeAction, margin_sd: f32) -> Features {
    let mean = |x| c.profile().stats(x).expect("calibrated").mean;
    let (ma, mb) = (mean(a), mean(b));
    let apart_sd = c.distance(c.profile().stats(a).unwrap(), mb);
    let t = (1.0 - margin_sd / apart_sd) / 2.0;
    let x: [f32; 4] = std::array::from_fn(|k| ma[k] + t * (mb[k] - ma[k]));
    feature(x[0], x[1], x[2], x[3])
}

#[test]
fn a_raise_must_win_clearly_where_other_actions_need_only_win() {
    let tuning = ClassifierTuning::default();
    let c = Classifier::new(synthetic_profile(), tuning);
    let between = |a, b, margin_sd| between(&c, a, b, margin_sd);
    let (small, large) = (
        (tuning.ambiguity_margin_sd + tuning.raise_margin_sd) / 2.0,
        tuning.raise_margin_sd * 2.0,
    );
    for other in [GazeAction::Wide, GazeAction::Up] {
        // Nearer raise, but not by the raise's margin: `center`, ambiguous.
        let r = c.read(&between(GazeAction::Raise, other, small));
        assert_eq!(
            (r.action, r.rejected),
            (GazeAction::Center, Some(Rejection::Ambiguous)),
            "raise by {small} sd over {other:?}"
        );
        // By more: raise.
        let r = c.read(&between(GazeAction::Raise, other, large));
        assert_eq!(
            r.action,
            GazeAction::Raise,
            "raise by {large} sd over {other:?}"
        );
    }
    // Any other action wins by the plain margin.
    for (a, b) in [
        (GazeAction::Left, GazeAction::FarLeft),
        (GazeAction::Wide, GazeAction::Raise),
        (GazeAction::Squint, GazeAction::Down),
    ] {
        let r = c.read(&between(a, b, small));
        assert_eq!(
            (r.action, r.rejected),
            (a, None),
            "{a:?} by {small} sd over {b:?}"
        );
    }
}

/// The synthetic profile with an eye view in which the horizontal axis is mirrored (each
/// action's eye-view `horizontal` is 1 − its face-mesh one) and `vertical` is doubled, so
/// that a frame can say one action in one view and another in the other.
fn with_eye_view(mut p: Profile) -> Profile {
    use gazerace::gaze::calibrate::ViewStats;
    for s in &mut p.actions {
        let [h, v, o, b] = s.mean;
        s.eye = Some(ViewStats {
            mean: [1.0 - h, 2.0 * v, o, b],
            sd: s.sd,
        });
    }
    p
}

/// Features whose face-mesh view is `mesh` and whose eye view places the iris at `eye`.
fn two_views(mesh: [f32; 4], eye: Option<[f32; 2]>) -> Features {
    Features {
        eye_gaze: eye,
        ..feature(mesh[0], mesh[1], mesh[2], mesh[3])
    }
}

#[test]
fn raise_is_read_in_the_face_mesh_view_and_the_other_actions_in_the_eye_view() {
    let tuning = ClassifierTuning::default();
    let c = Classifier::new(with_eye_view(synthetic_profile()), tuning);
    assert!(c.has_eye_view());
    let mesh = |a| c.profile().stats(a).expect("calibrated").mean;
    let eye = |a: GazeAction| {
        let m = c
            .profile()
            .stats(a)
            .and_then(|s| s.eye)
            .expect("eye view")
            .mean;
        Some([m[0], m[1]])
    };
    // Both views agree: that action.
    for a in [
        GazeAction::Left,
        GazeAction::FarRight,
        GazeAction::Up,
        GazeAction::Squint,
    ] {
        assert_eq!(c.read(&two_views(mesh(a), eye(a))).action, a, "{a:?}");
    }
    // They disagree: the eye view decides, for every action but raise.
    let r = c.read(&two_views(mesh(GazeAction::Left), eye(GazeAction::Right)));
    assert_eq!((r.action, r.rejected), (GazeAction::Right, None));
    // A frame that is clearly a raise in the face-mesh view is a raise, whatever the eye view.
    let r = c.read(&two_views(mesh(GazeAction::Raise), eye(GazeAction::Wide)));
    assert_eq!((r.action, r.rejected), (GazeAction::Raise, None));
    // The eye view never reads raise: a frame at raise's mean there and at wide's in the
    // face-mesh view is not a raise.
    let r = c.read(&two_views(mesh(GazeAction::Wide), eye(GazeAction::Raise)));
    assert_ne!(r.action, GazeAction::Raise);
    // A raise that the face-mesh view finds ambiguous is not taken from the eye view either.
    let near_raise = between(&c, GazeAction::Raise, GazeAction::Wide, 0.2).vector();
    let r = c.read(&two_views(near_raise, eye(GazeAction::Raise)));
    assert_ne!(r.action, GazeAction::Raise);
    // A frame without the eye view, or a profile without it: the face-mesh view alone.
    let r = c.read(&two_views(mesh(GazeAction::Left), None));
    assert_eq!(r.action, GazeAction::Left);
    let old = Classifier::new(synthetic_profile(), tuning);
    assert!(!old.has_eye_view());
    let r = old.read(&two_views(mesh(GazeAction::Left), eye(GazeAction::Right)));
    assert_eq!(r.action, GazeAction::Left);
}

#[test]
fn the_eye_view_takes_each_action_s_distance_in_that_action_s_own_spread() {
    let profile = with_eye_view(synthetic_profile());
    let (left, far_left) = (GazeAction::Left, GazeAction::FarLeft);
    let mesh = profile.stats(left).unwrap().mean;
    let eye = |a: GazeAction| profile.stats(a).and_then(|s| s.eye).unwrap().mean;
    // In the eye view, a little nearer far-left's mean than left's (horizontal 0.25 and
    // 0.38 there); the face-mesh view says left, so it is not a raise and the eye view reads.
    let h = eye(far_left)[0] + 0.45 * (eye(left)[0] - eye(far_left)[0]);
    let frame = two_views(mesh, Some([h, eye(left)[1]]));
    let read = |by_action: Option<[[f32; 4]; 10]>| {
        let mut tuning = ClassifierTuning::default();
        tuning.face_mesh_and_iris.eye_nuisance_sd_by_action = by_action;
        Classifier::new(profile.clone(), tuning).read(&frame).action
    };
    // One spread for all: the nearer.
    assert_eq!(read(None), far_left);
    let nuisance = ClassifierTuning::default().face_mesh_and_iris.nuisance_sd;
    assert_eq!(read(Some([nuisance; 10])), far_left);
    // Left's gaze spreads three times as far under head pose: the frame is within left's.
    let mut table = [nuisance; 10];
    let k = GazeAction::ALL.iter().position(|&a| a == left).unwrap();
    table[k][0] *= 3.0;
    assert_eq!(read(Some(table)), left);
}

#[test]
fn a_calibration_keeps_the_eye_view_only_when_every_frame_has_it() {
    let run = |eye_everywhere: bool| {
        let mut cal = Calibration::new(&[GazeAction::Center, GazeAction::Left], 0.0, 3);
        for k in 0..6 {
            let h = if k < 3 { 0.5 } else { 0.62 } + 0.001 * k as f32;
            let eye = (eye_everywhere || k != 4).then_some([1.0 - h, 0.01]);
            cal.feed(k as f64 * 0.1, Some(&two_views([h, 0.0, 0.3, 0.5], eye)));
        }
        cal.profile("u").expect("done")
    };
    let p = run(true);
    assert!(p.has_eye_view());
    let left = p.stats(GazeAction::Left).unwrap();
    let eye = left.eye.expect("eye view");
    assert!(
        (eye.mean[0] - (1.0 - left.mean[0])).abs() < 1e-5,
        "{eye:?} {left:?}"
    );
    assert!((eye.mean[1] - 0.01).abs() < 1e-6);
    assert_eq!(eye.mean[2..], left.mean[2..]);
    // One frame without it: no eye view, and the profile still flies in the face-mesh view.
    let p = run(false);
    assert!(!p.has_eye_view());
    assert!(p.stats(GazeAction::Left).unwrap().eye.is_none());
}

#[test]
fn the_vote_counts_the_clear_readings_and_an_action_needs_more_than_its_share_of_them() {
    let profile = synthetic_profile();
    let c = Classifier::new(profile.clone(), ClassifierTuning::default());
    let at = |a| {
        let m = profile.stats(a).expect("calibrated").mean;
        feature(m[0], m[1], m[2], m[3])
    };
    // Between raise and wide, nearer raise but not by the raise's margin: ambiguous.
    let ambiguous = between(
        &c,
        GazeAction::Raise,
        GazeAction::Wide,
        ClassifierTuning::default().raise_margin_sd / 2.0,
    );
    assert_eq!(c.read(&ambiguous).rejected, Some(Rejection::Ambiguous));
    let (up, down, left, center) = (
        at(GazeAction::Up),
        at(GazeAction::Down),
        at(GazeAction::Left),
        at(GazeAction::Center),
    );
    // The window (0.3 s at 30 frames/s) holds nine frames: a pattern of nine, repeated, gives
    // every window the same counts. What flies once the first window has passed:
    let flown = |pattern: &[Features]| {
        assert_eq!(pattern.len(), 9);
        let mut f = ActionFilter::new(FilterTuning::default());
        let dt = 1.0 / 30.0;
        let mut out = std::collections::BTreeSet::new();
        for k in 0..60 {
            let a = f.update(k as f64 * dt, Some(&pattern[k % 9]), &c).action;
            if k >= 9 {
                out.insert(format!("{a:?}"));
            }
        }
        out.into_iter().collect::<Vec<_>>().join(",")
    };
    // Up on four frames of nine, center three, down two: up wins with 44 % (> 40 %), though it
    // is no majority.
    assert_eq!(
        flown(&[up, up, up, up, center, center, center, down, down]),
        "Some(Up)"
    );
    // Three actions of three frames each: none passes 40 %, center flies.
    assert_eq!(
        flown(&[up, up, up, down, down, down, left, left, left]),
        "Some(Center)"
    );
    // Four ambiguous frames do not vote: left is four of the five clear readings.
    let mut p = [left; 9];
    p[4..8].fill(ambiguous);
    p[8] = center;
    assert_eq!(flown(&p), "Some(Left)");
    // Five ambiguous frames are more than half the window: nothing wins, center flies.
    let mut p = [left; 9];
    p[4..].fill(ambiguous);
    assert_eq!(flown(&p), "Some(Center)");
}

#[test]
fn profiles_round_trip_and_a_corrupt_one_says_where() {
    let dir = std::env::temp_dir().join(format!("gazerace-profile-{}", std::process::id()));
    let p = synthetic_profile();
    let path = Profile::path_for(&dir, "Ana María");
    p.save(&path).unwrap();
    assert_eq!(Profile::load(&path).unwrap(), p);
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, &text[..text.len() / 2]).unwrap();
    let e = Profile::load(&path).unwrap_err().to_string();
    assert!(
        e.contains("line") && e.contains(&path.display().to_string()),
        "{e}"
    );
    let mut no_center = p.clone();
    no_center.actions.retain(|s| s.action != GazeAction::Center);
    no_center.save(&path).unwrap();
    assert!(
        Profile::load(&path)
            .unwrap_err()
            .to_string()
            .contains("center")
    );
    // Confusable pairs are reported; redoing an action replaces it.
    let mut close = p.clone();
    close.redo(ActionStats {
        action: GazeAction::Left,
        mean: [0.51, 0.0, 0.30, 0.50],
        sd: [0.02, 0.01, 0.02, 0.01],
        frames: 30,
        eye: None,
    });
    assert_eq!(close.actions.len(), 10);
    let worst = &close.confusable()[0];
    assert!(matches!(
        worst.pair,
        (GazeAction::Center, GazeAction::Left) | (GazeAction::Left, GazeAction::Center)
    ));
    assert!(
        p.confusable()
            .iter()
            .all(|c| c.pair.0 != GazeAction::Left || c.pair.1 != GazeAction::Center)
    );
}

#[test]
fn frames_and_their_recorded_features_give_the_same_actions_through_the_one_pipeline() {
    let models = ModelSet::builtin();
    let tracker = FaceTracker::new(Box::new(TractEngine::new(&models).unwrap()));
    // Calibrate on the astronaut as she is, then read the frames with that profile.
    let astro = load_image(Path::new(IMAGE)).unwrap();
    let mut features_only = GazePipeline::new(tracker, None, &Tuning::default()).unwrap();
    let frame = |t_s: f64, frame: &RgbFrame| TimedFrame {
        frame: frame.clone(),
        t_s,
        captured: std::time::Instant::now(),
    };
    let s = features_only.process(&frame(0.0, &astro)).unwrap();
    let f = s.features.expect("a face");
    assert!(
        s.action.is_none() && s.raw.is_none(),
        "no profile, no action"
    );
    assert!(s.times.landmarks_ms.is_some());
    let mut cal = Calibration::new(&[GazeAction::Center, GazeAction::Wide], 0.0, 2);
    for (k, open) in [0.0f32, 0.002, 0.1, 0.102].into_iter().enumerate() {
        let g = Features {
            openness: f.openness + open,
            ..f
        };
        cal.feed(k as f64 * 0.1, Some(&g));
    }
    let profile = cal.profile("astronaut").unwrap();
    features_only.set_profile(Some(profile.clone())).unwrap();
    let grey = RgbFrame {
        width: 320,
        height: 240,
        data: vec![90; 320 * 240 * 3],
    };
    let mut live = Vec::new();
    for k in 0..12 {
        let img = if (4..6).contains(&k) { &grey } else { &astro };
        let s = features_only.process(&frame(k as f64 / 30.0, img)).unwrap();
        live.push((s.t_s, s.features, s.action, s.raw));
    }
    assert_eq!(live[0].2, Some(GazeAction::Center));
    assert_eq!(live[4].2, None, "no face, no action");
    assert!(live[11].3.is_some(), "a reading beside the action");
    // The same features, recorded, through the same classifier and filter.
    let mut recorded = GazePipeline::recorded(Some(profile), &Tuning::default());
    for (t_s, features, action, raw) in live {
        let s = recorded.process_features(t_s, features);
        assert_eq!((s.action, s.raw), (action, raw), "at {t_s}");
    }
    assert!(recorded.process(&frame(1.0, &astro)).is_err(), "no tracker");
}

#[test]
fn a_looping_file_source_keeps_its_clock_running() {
    let mut src = FileSource::open(Path::new(IMAGE), 10.0, 2)
        .unwrap()
        .looping(true);
    let stamps: Vec<f64> = (0..5)
        .map(|_| src.next_frame().unwrap().unwrap().t_s)
        .collect();
    assert_eq!(stamps, vec![0.0, 0.1, 0.2, 0.3, 0.4]);
    let mut once = FileSource::open(Path::new(IMAGE), 10.0, 2).unwrap();
    assert!(once.next_frame().is_some() && once.next_frame().is_some());
    assert!(once.next_frame().is_none(), "not looping: it ends");
}

#[test]
fn readings_that_alternate_never_hold_an_old_action_on() {
    let c = Classifier::new(synthetic_profile(), ClassifierTuning::default());
    let mut f = ActionFilter::new(FilterTuning::default());
    let dt = 1.0 / 30.0;
    let mut t = 0.0;
    let far_left = feature(0.75, 0.0, 0.30, 0.50);
    let mut last = None;
    for _ in 0..15 {
        last = f.update(t, Some(&far_left), &c).action;
        t += dt;
    }
    assert_eq!(last, Some(GazeAction::FarLeft), "a held far-left is flown");
    // Then the readings flicker between up and down: the yaw command must not stay on. Once
    // the window has let go of far-left, what flies is one of the actions being read (the one
    // read on more of the window's frames) or center, never the old one.
    let (up, down) = (
        feature(0.5, 0.06, 0.34, 0.52),
        feature(0.5, -0.06, 0.24, 0.49),
    );
    let start = t;
    for k in 0..30 {
        let x = if k % 2 == 0 { up } else { down };
        last = f.update(t, Some(&x), &c).action;
        if t - start > FilterTuning::default().window_s / 2.0 + dt {
            assert!(
                matches!(
                    last,
                    Some(GazeAction::Up | GazeAction::Down | GazeAction::Center)
                ),
                "at {:.2} s: {last:?}",
                t - start
            );
        }
        t += dt;
    }
    // Readings that stop agreeing altogether (three actions in turn) fly center.
    let readings = [up, down, far_left];
    for k in 0..30 {
        last = f.update(t, Some(&readings[k % 3]), &c).action;
        t += dt;
    }
    assert_eq!(last, Some(GazeAction::Center));
}

#[test]
fn a_tracked_face_is_placed_afresh_by_the_detector_once_a_second() {
    use gazerace::gaze::face::REDETECT_EVERY_FRAMES;
    let (engine, _) =
        gazerace::gaze::open_engine(gazerace::gaze::EngineChoice::Auto, &ModelSet::builtin())
            .unwrap();
    let mut tracker = FaceTracker::new(engine);
    let astro = load_image(Path::new(IMAGE)).unwrap();
    let n = REDETECT_EVERY_FRAMES as usize;
    let detected: Vec<usize> = (0..2 * n + 3)
        .filter(|_| {
            let (face, times) = tracker.process(&astro).unwrap();
            assert!(face.is_some());
            times.detect_ms.is_some()
        })
        .collect();
    // The first frame, then one frame in every REDETECT_EVERY_FRAMES + 1 tracked ones.
    assert_eq!(detected, vec![0, n + 1, 2 * n + 2]);
}
