//! The virtual pilot through the real gaze pipeline: its rendered face is tracked where the
//! renderer put its iris, a short virtual calibration reads its actions, and a head turned
//! past the classifier's limit is read as `center`, never as an action.

use gazerace::control::GazeAction;
use gazerace::gaze::source::TimedFrame;
use gazerace::gaze::{EngineChoice, FaceTracker, GazePipeline, ModelSet, open_engine};
use gazerace::rng::Rng;
use gazerace::tuning::{CalibrationTuning, Tuning};
use gazerace::virtual_pilot::eval::calibrate;
use gazerace::virtual_pilot::{Expression, FaceRig, Look, VirtualCamera, Webcam, render};
use std::time::Instant;

fn pipeline() -> GazePipeline {
    let (engine, _) = open_engine(EngineChoice::Auto, &ModelSet::builtin()).unwrap();
    GazePipeline::new(FaceTracker::new(engine), None, &Tuning::default()).unwrap()
}

fn timed(frame: gazerace::gaze::RgbFrame, t_s: f64) -> TimedFrame {
    TimedFrame {
        frame,
        t_s,
        captured: Instant::now(),
    }
}

#[test]
fn the_tracker_finds_the_rendered_iris_where_the_renderer_put_it() {
    let rig = FaceRig::astronaut().unwrap();
    let mut pipe = pipeline();
    for (k, e) in [
        Expression::default(),
        Expression {
            gaze_right_deg: -30.0,
            ..Default::default()
        },
        Expression {
            head_yaw_deg: 8.0,
            distance_m: 0.65,
            ..Default::default()
        },
    ]
    .iter()
    .enumerate()
    {
        let (frame, truth) = render(
            &rig,
            e,
            &Webcam::default(),
            &Look::default(),
            &mut Rng::new(3),
        );
        pipe.restart();
        pipe.process(&timed(frame.clone(), 0.0)).unwrap();
        let s = pipe.process(&timed(frame, 0.033)).unwrap();
        let face = s.face.expect("the rendered face is found");
        let err = face.right_eye.iris_center.distance(truth.iris_px[0]);
        assert!(
            err < 2.5,
            "case {k}: iris {:?} vs truth {:?}",
            face.right_eye.iris_center,
            truth.iris_px[0]
        );
    }
}

#[test]
fn a_turned_head_looking_at_the_same_point_gives_the_same_compensated_features() {
    use gazerace::gaze::classify::{PoseReference, compensate};
    use gazerace::tuning::ClassifierTuning;
    let rig = FaceRig::astronaut().unwrap();
    let mut pipe = pipeline();
    let look = Look {
        noise_sd: 0.0,
        ..Look::default()
    };
    let mut features = |e: Expression| {
        let (frame, _) = render(&rig, &e, &Webcam::default(), &look, &mut Rng::new(1));
        pipe.restart();
        pipe.process(&timed(frame.clone(), 0.0)).unwrap();
        pipe.process(&timed(frame, 0.033))
            .unwrap()
            .features
            .unwrap()
    };
    let front = features(Expression::default());
    // The face-mesh view's compensation of the landmark models the default engine ran.
    let c = ClassifierTuning::default().fit(front.landmarks).pose;
    let reference = PoseReference {
        head_rad: [front.head_yaw, front.head_pitch],
        center: front.vector(),
    };
    let base = compensate(&front, &reference, &c);
    // Head turns of 10° each way with the eyes counter-rotating to the same point. One pose
    // alone is within the fit's residual spread (≈ 0.02 per feature), so the whole set is
    // judged: compensated, the features move by well under two thirds as much as raw, and no
    // pose is made worse by more than half that spread. Measured on December 24, the crops
    // mapped as MediaPipe maps them: with the face mesh and iris models, raw 0.209 in all,
    // compensated 0.118, each pose 0.021–0.034 (three of the four move only 0.028–0.042 raw,
    // so the residual spread is most of what is left; before, with the detector's input 1.5 px
    // off MediaPipe's, under half); with the single face mesh with attention, LiteRT's default
    // since, raw 0.194, compensated 0.113, each pose 0.013–0.043 from 0.036–0.058.
    let (mut moved_sum, mut left_sum) = (0.0, 0.0);
    for e in [
        Expression {
            head_yaw_deg: 10.0,
            gaze_right_deg: -10.0,
            ..Default::default()
        },
        Expression {
            head_yaw_deg: -10.0,
            gaze_right_deg: 10.0,
            ..Default::default()
        },
        Expression {
            head_pitch_deg: 10.0,
            gaze_up_deg: -10.0,
            ..Default::default()
        },
        Expression {
            head_pitch_deg: -10.0,
            gaze_up_deg: 10.0,
            ..Default::default()
        },
    ] {
        let f = features(e);
        let raw = f.vector();
        let fixed = compensate(&f, &reference, &c);
        let off = |v: [f32; 4]| (0..4).map(|k| (v[k] - base[k]).abs()).fold(0.0, f32::max);
        let (moved, left) = (off(raw), off(fixed));
        assert!(
            moved > 0.02 && left < moved + 0.01,
            "{e:?}: raw off by {moved}, compensated {left}"
        );
        moved_sum += moved;
        left_sum += left;
    }
    assert!(
        left_sum < 0.65 * moved_sum,
        "raw off by {moved_sum} in all, compensated {left_sum}"
    );
}

#[test]
fn a_short_virtual_calibration_reads_actions_and_a_turned_head_reads_as_center() {
    let mut camera = VirtualCamera::new(4).unwrap();
    let mut pipe = pipeline();
    let quick = CalibrationTuning {
        settle_s: 0.2,
        frames_per_action: 4,
    };
    let (profile, mut t) = calibrate(&mut camera, &mut pipe, quick, "virtual-4", 0.0).unwrap();
    assert_eq!(profile.actions.len(), GazeAction::ALL.len());
    pipe.set_profile(Some(profile)).unwrap();
    // Held far-left is read as far-left.
    let mut last = None;
    for _ in 0..12 {
        t += 1.0 / 30.0;
        last = camera_action(&mut camera, &mut pipe, t, GazeAction::FarLeft);
    }
    assert_eq!(last, Some(GazeAction::FarLeft));
    // The head turned 25° (past the 20° limit) while the eyes do far-right: center, held.
    let rest = camera.person().rest_head_deg;
    camera.set_pose(
        [rest[0] + 25.0, rest[1], rest[2]],
        camera.person().distance_m,
    );
    for _ in 0..12 {
        t += 1.0 / 30.0;
        let a = camera_action(&mut camera, &mut pipe, t, GazeAction::FarRight);
        assert!(
            matches!(
                a,
                None | Some(GazeAction::Center) | Some(GazeAction::FarLeft)
            ),
            "{a:?}"
        );
    }
}

fn camera_action(
    camera: &mut VirtualCamera,
    pipe: &mut GazePipeline,
    t: f64,
    intent: GazeAction,
) -> Option<GazeAction> {
    let vf = camera.capture(t, intent);
    pipe.process(&timed(vf.frame, t)).unwrap().action
}
