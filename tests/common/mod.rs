//! Fixtures shared by the integration tests.
#![allow(dead_code)]

use gazerace::control::GazeAction;
use gazerace::gaze::calibrate::{ActionStats, PROFILE_VERSION};
use gazerace::gaze::{Features, Profile};

/// Features with the classifier's four values set, the head straight.
pub fn feature(h: f32, v: f32, open: f32, brow: f32) -> Features {
    Features {
        r_horizontal: h,
        r_vertical: 0.5,
        horizontal: h,
        vertical: v,
        eye_gaze: None,
        openness: open,
        brow,
        head_yaw: 0.0,
        head_pitch: 0.0,
        head_roll: 0.0,
        face_scale_px: 100.0,
        landmarks: Default::default(),
    }
}

pub fn synthetic_profile() -> Profile {
    let s = |a, h, v, o, b| ActionStats {
        action: a,
        mean: [h, v, o, b],
        sd: [0.02, 0.01, 0.02, 0.01],
        frames: 30,
        eye: None,
    };
    Profile {
        version: PROFILE_VERSION,
        user: "synthetic".into(),
        features: Features::CLASSIFIER_NAMES
            .iter()
            .map(|s| s.to_string())
            .collect(),
        actions: vec![
            s(GazeAction::Center, 0.5, 0.0, 0.30, 0.50),
            s(GazeAction::Left, 0.62, 0.0, 0.30, 0.50),
            s(GazeAction::Right, 0.38, 0.0, 0.30, 0.50),
            s(GazeAction::FarLeft, 0.75, 0.0, 0.30, 0.50),
            s(GazeAction::FarRight, 0.25, 0.0, 0.30, 0.50),
            s(GazeAction::Up, 0.5, 0.06, 0.34, 0.52),
            s(GazeAction::Down, 0.5, -0.06, 0.24, 0.49),
            s(GazeAction::Wide, 0.5, 0.01, 0.45, 0.53),
            s(GazeAction::Squint, 0.5, -0.01, 0.16, 0.48),
            s(GazeAction::Raise, 0.5, 0.0, 0.36, 0.62),
        ],
        neutral_head_rad: [0.0, 0.0, 0.0],
        face_scale_px: 100.0,
        landmarks: Default::default(),
    }
}
