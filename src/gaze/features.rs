//! From landmarks to the numbers the actions are told apart by: the paper's eq. (1) ratio R for
//! the subject's right eye, horizontally (iris against the eye corners) and vertically (against
//! the lids), the eye's openness, the brow's height, and the head pose (so that turning the
//! head is flagged rather than read as gaze). All are ratios of distances in the face's own
//! frame: independent of face size and of head roll.

use super::face::{Face, LandmarkModel};
use glam::Vec2;
use serde::{Deserialize, Serialize};

/// Face-mesh indices used (subject's right eye unless noted).
pub mod idx {
    /// Outer eye corner.
    pub const OUTER: usize = 33;
    /// Inner eye corner.
    pub const INNER: usize = 133;
    /// Upper lid, middle.
    pub const UPPER_LID: usize = 159;
    /// Lower lid, middle.
    pub const LOWER_LID: usize = 145;
    /// Brow, above the middle of the eye.
    pub const BROW: usize = 105;
    /// The other eye's outer corner.
    pub const OTHER_OUTER: usize = 263;
    /// Forehead top.
    pub const FOREHEAD: usize = 10;
    /// Chin.
    pub const CHIN: usize = 152;
    /// The eye region's point over [`BROW`] (its 71 points list mesh points 33, 7, … in
    /// MediaPipe's order; this is the 67th).
    pub const REGION_BROW: usize = 66;
}

/// How far `model`'s landmark depth is stretched before the head's yaw and pitch are read
/// from it, so that both landmark models read a head turn alike (and `max_head_turn_deg`
/// means the same degrees with either). The single face mesh with attention's depth runs at
/// 0.90 of the face mesh model's: on the virtual pilot's posed frames (persons 101–116, the
/// head within ±14°), its yaw reads the rendered turn at a slope of 0.90 per person (0.83–0.97)
/// and its pitch at 0.90 of the face mesh's, where the face mesh and iris models read yaw at
/// 0.99 (0.91–1.06). Unstretched, a head turned 25° from where the pilot calibrated read as
/// 18.5–20.2° and was not always refused (`max_head_turn_deg` 20).
pub fn depth_gain(model: LandmarkModel) -> f32 {
    match model {
        LandmarkModel::FaceMeshAndIris => 1.0,
        LandmarkModel::FaceMeshWithAttention => 1.10,
    }
}

/// The two measurements of the eye the classifier reads: both have the openness and brow
/// height; they differ in the eye corners the iris is placed against.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// Against the face mesh's eye corners ([`Features::vector`]). Its corners move when the
    /// brows lift, which helps tell `raise` from `wide`: the classifier reads `raise` here.
    Mesh,
    /// Against the iris model's own eye corners ([`Features::eye_vector`]): steadier under head
    /// pose. The classifier reads the other nine actions here, when the profile has it.
    Eye,
}

/// The features of one frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Features {
    /// Eq. (1) with the corners as edge points: |outer → iris| / |outer → inner|.
    pub r_horizontal: f32,
    /// Eq. (1) with the lids as edge points: |upper lid → iris| / |upper lid → lower lid|.
    pub r_vertical: f32,
    /// Iris position along the corner line, 0 at the outer corner, 1 at the inner (signed
    /// projection: eq. (1) without its ambiguity off the line).
    pub horizontal: f32,
    /// Iris height above the corner line, in eye widths (+ = up).
    pub vertical: f32,
    /// `horizontal` and `vertical` again, against the iris model's own eye corners (its eye
    /// contour's first and ninth points, the face mesh's 33 and 133) instead of the face
    /// mesh's: seen in the same 64 px crop as the iris, at 4× the face mesh's resolution, they
    /// move less with the head (vertical's spread under head pose 0.022 → 0.014 eye widths on
    /// the virtual pilot). The classifier's eye view ([`Features::eye_vector`]). `None` when
    /// the iris model gave no contour, and in streams recorded before December 23.
    #[serde(default)]
    pub eye_gaze: Option<[f32; 2]>,
    /// Lid gap over eye width, from the iris model's own eyelid contour (the middle three of its
    /// upper and lower lid points; the face mesh's lids, 159/145, when the iris model's points
    /// are missing). The iris model sees the eye at 4× the face mesh's resolution: its lid gap
    /// spans about three times the range (closed ≈ 0.11, squint ≈ 0.22, open ≈ 0.29, wide
    /// ≈ 0.36 on the virtual pilot, against 0.25 / 0.30 / 0.33 / 0.35 from the mesh).
    pub openness: f32,
    /// Brow height above the corner line, in eye-corner distances (33 → 263). From the face
    /// mesh's brow and corners; with the single face mesh with attention, from its refined
    /// eye region's brow and corners, where a raise lifts it 1.8–3.4× as far above a `wide`
    /// as that model's mesh brow does (README, "The single model").
    pub brow: f32,
    /// Head yaw, rad (+ = turned to the subject's left), from the landmarks' depth (stretched
    /// by [`depth_gain`] of their model).
    pub head_yaw: f32,
    /// Head pitch, rad (+ = chin down, as measured on rendered faces; 0 is not exactly level:
    /// compare with the calibrated pose).
    pub head_pitch: f32,
    /// Head roll, rad (eye line against the image's horizontal).
    pub head_roll: f32,
    /// Distance between the outer eye corners, px: the face's size in the image.
    pub face_scale_px: f32,
    /// The landmark models these features were measured on (streams recorded before
    /// December 24: the face mesh and iris models).
    #[serde(default)]
    pub landmarks: LandmarkModel,
}

impl Features {
    /// Why these features cannot have come from a face, or `None` when they can: every value
    /// finite; the ratios within ±10 (an eye measures 0..1; ±10 is far outside any real
    /// reading, not a claim of its range); head angles within ±π rad; the face scale within
    /// 1..100,000 px. For data handed in from files (recorded streams, profiles).
    pub fn implausible(&self) -> Option<String> {
        let ratios = [
            ("r_horizontal", self.r_horizontal),
            ("r_vertical", self.r_vertical),
            ("horizontal", self.horizontal),
            ("vertical", self.vertical),
            ("openness", self.openness),
            ("brow", self.brow),
        ];
        let eye = self.eye_gaze.unwrap_or_default();
        let ratios = ratios
            .into_iter()
            .chain([("eye_gaze[0]", eye[0]), ("eye_gaze[1]", eye[1])]);
        for (name, v) in ratios {
            if !v.is_finite() || v.abs() > 10.0 {
                return Some(format!("{name} = {v} (a ratio within ±10)"));
            }
        }
        for (name, v) in [
            ("head_yaw", self.head_yaw),
            ("head_pitch", self.head_pitch),
            ("head_roll", self.head_roll),
        ] {
            if !v.is_finite() || v.abs() > std::f32::consts::PI {
                return Some(format!("{name} = {v} rad (within ±π)"));
            }
        }
        if !(1.0..=100_000.0).contains(&self.face_scale_px) {
            return Some(format!(
                "face_scale_px = {} (within 1..100000 px)",
                self.face_scale_px
            ));
        }
        None
    }

    /// The features the classifier's face-mesh view uses, in [`Features::CLASSIFIER_NAMES`]
    /// order: the iris against the face mesh's eye corners.
    pub fn vector(&self) -> [f32; 4] {
        [self.horizontal, self.vertical, self.openness, self.brow]
    }

    /// The classifier's eye view: [`Features::vector`] with `horizontal` and `vertical`
    /// measured against the iris model's eye corners ([`Features::eye_gaze`]); `None` without
    /// them.
    pub fn eye_vector(&self) -> Option<[f32; 4]> {
        self.eye_gaze.map(|[h, v]| [h, v, self.openness, self.brow])
    }

    /// The features of `view` (`None`: the eye view without its corners).
    pub fn in_view(&self, view: View) -> Option<[f32; 4]> {
        match view {
            View::Mesh => Some(self.vector()),
            View::Eye => self.eye_vector(),
        }
    }

    /// Names of [`Features::vector`]'s components.
    pub const CLASSIFIER_NAMES: [&'static str; 4] = ["horizontal", "vertical", "openness", "brow"];

    /// Computes the features of a face.
    pub fn of(face: &Face) -> Self {
        let p = |i: usize| face.point(i);
        let (outer, inner) = (p(idx::OUTER), p(idx::INNER));
        let iris = face.right_eye.iris_center;
        let corners = CornerLine::new(outer, inner);
        let CornerLine { width, up, mid, .. } = corners;
        let (upper, lower) = (p(idx::UPPER_LID), p(idx::LOWER_LID));
        let lids = (lower - upper).length().max(1e-6);
        let other = p(idx::OTHER_OUTER);
        let iod = (other - outer).length().max(1e-6);
        let eye_line = other - outer;
        let gain = depth_gain(face.model);
        let z = |i: usize| face.landmarks[i].z * gain;
        let vertical_span = (p(idx::CHIN) - p(idx::FOREHEAD)).length().max(1e-6);
        // The iris model's eye contour: lower lid 0..=8 (33 … 133), upper lid 9..=15 (246 … 173).
        let region = &face.right_eye.region;
        let openness = if region.len() >= 16 {
            [(11, 3), (12, 4), (13, 5)]
                .iter()
                .map(|&(u, l)| (region[l] - region[u]).dot(-up).max(0.0))
                .sum::<f32>()
                / (3.0 * width)
        } else {
            (lower - upper).dot(-up).max(0.0) / width
        };
        // The iris against the iris model's own corners, measured as against the mesh's.
        let eye_gaze =
            (region.len() >= 9).then(|| CornerLine::new(region[0], region[8]).place(iris));
        let [horizontal, vertical] = corners.place(iris);
        let brow = match face.model {
            LandmarkModel::FaceMeshWithAttention if region.len() > idx::REGION_BROW => {
                let eye = CornerLine::new(region[0], region[8]);
                (region[idx::REGION_BROW] - eye.mid).dot(eye.up) / iod
            }
            _ => (p(idx::BROW) - mid).dot(up) / iod,
        };
        Self {
            r_horizontal: (iris - outer).length() / width,
            r_vertical: (iris - upper).length() / lids,
            horizontal,
            vertical,
            eye_gaze,
            openness,
            brow,
            head_yaw: (z(idx::OTHER_OUTER) - z(idx::OUTER)).atan2(iod),
            head_pitch: (z(idx::CHIN) - z(idx::FOREHEAD)).atan2(vertical_span),
            head_roll: eye_line.y.atan2(eye_line.x),
            face_scale_px: iod,
            landmarks: face.model,
        }
    }
}

/// An eye's corner line, px: what `horizontal` and `vertical` are measured against.
#[derive(Debug, Clone, Copy)]
struct CornerLine {
    outer: Vec2,
    /// Midpoint of the two corners.
    mid: Vec2,
    /// Unit vector outer → inner.
    axis: Vec2,
    /// "Up" in the face: the corner line turned a quarter (image y points down).
    up: Vec2,
    /// Corner-to-corner distance, px (at least 1e-6).
    width: f32,
}

impl CornerLine {
    fn new(outer: Vec2, inner: Vec2) -> Self {
        let along = inner - outer;
        let width = along.length().max(1e-6);
        let axis = along / width;
        Self {
            outer,
            mid: (outer + inner) / 2.0,
            axis,
            up: Vec2::new(axis.y, -axis.x),
            width,
        }
    }

    /// `p` along the line from the outer corner (0) to the inner (1), and its height above
    /// the midpoint, in eye widths.
    fn place(&self, p: Vec2) -> [f32; 2] {
        [
            (p - self.outer).dot(self.axis) / self.width,
            (p - self.mid).dot(self.up) / self.width,
        ]
    }
}
