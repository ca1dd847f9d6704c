//! The set-up hints shown while calibrating, in the game and in `gazerace calibrate`: from one
//! frame's features and the picture's brightness, what about the camera, the light or the
//! user's position will make the actions hard to read.

use super::features::Features;

/// Something about the set-up that will make the actions hard to read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SetupHint {
    /// No face in the picture.
    NoFace,
    /// The face is small: the eye is only a few pixels wide.
    TooFar,
    /// The face fills the picture.
    TooClose,
    /// The head is turned or tilted away from the camera.
    HeadTurned,
    /// The picture is dark: the landmarks get noisy.
    TooDark,
}

impl SetupHint {
    /// What to tell the user.
    pub fn text(self) -> &'static str {
        match self {
            SetupHint::NoFace => "no face: sit in front of the camera, face lit from the front",
            SetupHint::TooFar => "too far: move closer (about 40–60 cm)",
            SetupHint::TooClose => "too close: move back a little",
            SetupHint::HeadTurned => "face the camera: your head is turned",
            SetupHint::TooDark => "too dark: add light in front of you",
        }
    }
}

impl std::fmt::Display for SetupHint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.text())
    }
}

/// Below this face size (outer eye corners), px, the user is too far.
pub const MIN_FACE_SCALE_PX: f32 = 50.0;
/// Above this face size, px, the user is too close.
pub const MAX_FACE_SCALE_PX: f32 = 320.0;
/// Head yaw or pitch beyond this from facing the camera, degrees, is a turned head.
pub const MAX_SETUP_HEAD_TURN_DEG: f32 = 15.0;
/// A picture darker than this mean brightness (0..255) is too dark.
pub const MIN_MEAN_BRIGHTNESS: f32 = 45.0;

/// The set-up hints for a frame's features (`None`: no face) and the picture's mean
/// brightness (0..255, from [`mean_brightness`]; `None` when no picture is at hand). Empty when
/// the set-up is fine.
pub fn setup_hints(features: Option<&Features>, mean_brightness: Option<f32>) -> Vec<SetupHint> {
    let mut v = Vec::new();
    match features {
        None => v.push(SetupHint::NoFace),
        Some(f) => {
            if f.face_scale_px < MIN_FACE_SCALE_PX {
                v.push(SetupHint::TooFar);
            }
            if f.face_scale_px > MAX_FACE_SCALE_PX {
                v.push(SetupHint::TooClose);
            }
            let turn = MAX_SETUP_HEAD_TURN_DEG.to_radians();
            if f.head_yaw.abs() > turn || f.head_pitch.abs() > turn {
                v.push(SetupHint::HeadTurned);
            }
        }
    }
    if mean_brightness.is_some_and(|b| b < MIN_MEAN_BRIGHTNESS) {
        v.push(SetupHint::TooDark);
    }
    v
}

/// Mean brightness (the mean of R, G and B, 0..255) of interleaved pixels with `channels`
/// bytes each, R, G, B first (3 for RGB, 4 for RGBA); 0 for no pixels.
pub fn mean_brightness(pixels: &[u8], channels: usize) -> f32 {
    let channels = channels.max(3);
    let n = (pixels.len() / channels).max(1) as f64;
    let sum = pixels
        .chunks_exact(channels)
        .map(|p| (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0)
        .sum::<f64>();
    (sum / n) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    fn features(scale: f32, yaw_deg: f32) -> Features {
        Features {
            r_horizontal: 0.5,
            r_vertical: 0.5,
            horizontal: 0.5,
            vertical: 0.0,
            eye_gaze: None,
            openness: 0.3,
            brow: 0.5,
            head_yaw: yaw_deg.to_radians(),
            head_pitch: 0.0,
            head_roll: 0.0,
            face_scale_px: scale,
            landmarks: Default::default(),
        }
    }

    #[test]
    fn set_up_hints_say_what_is_wrong() {
        assert_eq!(setup_hints(None, None), vec![SetupHint::NoFace]);
        assert!(setup_hints(Some(&features(100.0, 0.0)), Some(120.0)).is_empty());
        assert_eq!(
            setup_hints(Some(&features(30.0, 20.0)), Some(20.0)),
            vec![SetupHint::TooFar, SetupHint::HeadTurned, SetupHint::TooDark]
        );
        assert_eq!(
            setup_hints(Some(&features(400.0, 0.0)), None),
            vec![SetupHint::TooClose]
        );
        assert_eq!(mean_brightness(&[30, 60, 90, 255, 0, 0, 0, 255], 4), 30.0);
        assert_eq!(mean_brightness(&[], 3), 0.0);
    }
}
