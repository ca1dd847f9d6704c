//! The virtual pilot's face as geometry: MediaPipe's canonical face mesh (468 vertices, cm),
//! textured from a real photo through that photo's own landmarks, with two eyeballs behind the
//! eye openings, lids and brows that move, and a head that turns. [`FaceRig::pose`] turns one
//! [`Expression`] into the posed mesh and eyeballs in camera space, for the rasteriser.
//!
//! Frames: the mesh's x points to the image's right (the pilot's left), y up, z out of the
//! face towards the camera. The camera looks along +z of its own frame (x right, y down), so
//! a mesh point p at distance d is at (p.x, −p.y, d − p.z).

use crate::gaze::RgbFrame;
use glam::{Mat3, Vec2, Vec3};

/// The canonical face mesh shipped in `assets/face/` (Apache-2.0, from MediaPipe).
const CANONICAL_OBJ: &str = include_str!("../../assets/face/canonical_face_model.obj");
/// The default identity: the astronaut test photo's face and its MediaPipe landmarks.
const ASTRONAUT_PNG: &[u8] = include_bytes!("../../assets/face/astronaut.png");
const ASTRONAUT_JSON: &str = include_str!("../../assets/face/astronaut.json");

/// Vertices around the subject's right eye opening (image left): upper lid, outer → inner.
pub const RIGHT_UPPER_LID: [usize; 7] = [246, 161, 160, 159, 158, 157, 173];
/// The lower lid under [`RIGHT_UPPER_LID`], vertex for vertex.
pub const RIGHT_LOWER_LID: [usize; 7] = [7, 163, 144, 145, 153, 154, 155];
/// The subject's left eye's upper lid (image right), outer → inner.
pub const LEFT_UPPER_LID: [usize; 7] = [466, 388, 387, 386, 385, 384, 398];
/// The lower lid under [`LEFT_UPPER_LID`].
pub const LEFT_LOWER_LID: [usize; 7] = [249, 390, 373, 374, 380, 381, 382];
/// Eye corners (outer, inner): right eye, left eye.
pub const EYE_CORNERS: [[usize; 2]; 2] = [[33, 133], [263, 362]];
/// The crease above each upper lid (right, left): follows half of the lid's movement.
const CREASES: [[usize; 7]; 2] = [
    [247, 30, 29, 27, 28, 56, 190],
    [467, 260, 259, 257, 258, 286, 414],
];
/// The skin between crease and brow (right, left): follows half of the brow.
const UPPER_SKIN: [[usize; 7]; 2] = [
    [113, 225, 224, 223, 222, 221, 189],
    [342, 445, 444, 443, 442, 441, 413],
];
/// Brow vertices (right, left): lifted by the whole brow raise.
const BROWS: [[usize; 14]; 2] = [
    [156, 70, 63, 105, 66, 107, 55, 193, 35, 124, 46, 53, 52, 65],
    [
        383, 300, 293, 334, 296, 336, 285, 417, 265, 353, 276, 283, 282, 295,
    ],
];

/// Eyeball radius, cm (README of the face-geometry assets).
pub const EYEBALL_RADIUS_CM: f32 = 1.25;
/// How far the eyeball's centre sits behind the eye opening's centre, cm.
const EYEBALL_DEPTH_CM: f32 = 1.15;
/// Iris radius on the eyeball, cm.
pub const IRIS_RADIUS_CM: f32 = 0.585;
/// Pupil radius, cm.
pub const PUPIL_RADIUS_CM: f32 = 0.2;
/// The head turns about this point of the mesh, cm (inside the head, behind the eyes).
const HEAD_PIVOT_CM: Vec3 = Vec3::new(0.0, 0.0, -4.0);
/// Share of a vertical gaze shift the upper lid follows relative to the lower lid (real lids
/// follow about half).
const UPPER_LID_FOLLOWS: f32 = 0.5;
/// Share of a downward gaze shift the lower lid follows (the upper lid, riding on it, then
/// moves by both shares when looking down).
const LOWER_LID_FOLLOWS: f32 = 0.25;

/// Why a face could not be built.
#[derive(Debug, thiserror::Error)]
pub enum FaceError {
    /// The mesh file is not a triangle OBJ with 468 vertices.
    #[error("face mesh: {0}")]
    Mesh(String),
    /// The identity's photo or landmarks are broken.
    #[error("face identity: {0}")]
    Identity(String),
}

/// The canonical mesh: vertices (cm) and the triangles that cover the skin (the eye openings
/// removed so the eyeballs show).
#[derive(Debug, Clone)]
pub struct FaceMesh {
    /// Vertex positions, cm, in the mesh frame.
    pub vertices_cm: Vec<Vec3>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u16; 3]>,
}

impl FaceMesh {
    /// The shipped canonical mesh.
    pub fn canonical() -> Result<Self, FaceError> {
        Self::from_obj(CANONICAL_OBJ)
    }

    /// Parses a triangle OBJ (`v x y z`, `f a/t b/t c/t`), dropping the triangles made only
    /// of eye-opening vertices.
    pub fn from_obj(text: &str) -> Result<Self, FaceError> {
        let bad = |m: String| FaceError::Mesh(m);
        let mut vertices_cm = Vec::new();
        let mut triangles = Vec::new();
        for (n, line) in text.lines().enumerate() {
            let mut it = line.split_whitespace();
            match it.next() {
                Some("v") => {
                    let v: Vec<f32> = it.filter_map(|x| x.parse().ok()).collect();
                    if v.len() < 3 {
                        return Err(bad(format!("line {}: a vertex needs x y z", n + 1)));
                    }
                    vertices_cm.push(Vec3::new(v[0], v[1], v[2]));
                }
                Some("f") => {
                    let idx: Vec<u16> = it
                        .filter_map(|t| t.split('/').next()?.parse::<u16>().ok())
                        .collect();
                    if idx.len() != 3 || idx.contains(&0) {
                        return Err(bad(format!("line {}: not a triangle", n + 1)));
                    }
                    triangles.push([idx[0] - 1, idx[1] - 1, idx[2] - 1]);
                }
                _ => {}
            }
        }
        if vertices_cm.len() != 468 {
            return Err(bad(format!("{} vertices, 468 expected", vertices_cm.len())));
        }
        if triangles
            .iter()
            .flatten()
            .any(|&i| i as usize >= vertices_cm.len())
        {
            return Err(bad("a triangle names a missing vertex".into()));
        }
        let ring: Vec<usize> = eye_ring(0).chain(eye_ring(1)).collect();
        triangles.retain(|t| !t.iter().all(|&i| ring.contains(&(i as usize))));
        Ok(Self {
            vertices_cm,
            triangles,
        })
    }
}

/// Eye `k`'s upper and lower lid vertices (0 = right, 1 = left).
fn lids(k: usize) -> ([usize; 7], [usize; 7]) {
    if k == 0 {
        (RIGHT_UPPER_LID, RIGHT_LOWER_LID)
    } else {
        (LEFT_UPPER_LID, LEFT_LOWER_LID)
    }
}

/// The vertices around eye `k`'s opening (0 = right, 1 = left).
fn eye_ring(k: usize) -> impl Iterator<Item = usize> {
    let (up, low) = lids(k);
    up.into_iter().chain(low).chain(EYE_CORNERS[k])
}

/// Whose face it is: a photo and the pixel of every mesh vertex in it (the photo's own face
/// landmarks), so each triangle is textured with the photo's skin, and its irises.
#[derive(Debug, Clone)]
pub struct Identity {
    /// The photo (a crop around the face).
    pub photo: RgbFrame,
    /// Pixel of each of the 468 vertices in the photo.
    pub vertex_px: Vec<Vec2>,
    /// Iris centres in the photo, px: right eye, left eye.
    pub iris_px: [Vec2; 2],
}

impl Identity {
    /// The astronaut (NASA, public domain; the test photo), cut by
    /// `scripts/face/make_identity.py`.
    pub fn astronaut() -> Result<Self, FaceError> {
        Self::from_parts(ASTRONAUT_PNG, ASTRONAUT_JSON)
    }

    /// An identity from a PNG/JPEG and its landmarks JSON (`landmarks_px`,
    /// `right_iris_center_px`, `left_iris_center_px`).
    pub fn from_parts(image_bytes: &[u8], landmarks_json: &str) -> Result<Self, FaceError> {
        let bad = |m: String| FaceError::Identity(m);
        let img = image::load_from_memory(image_bytes).map_err(|e| bad(e.to_string()))?;
        let photo = RgbFrame::from_image(&img.to_rgb8());
        let v: serde_json::Value =
            serde_json::from_str(landmarks_json).map_err(|e| bad(e.to_string()))?;
        let point = |x: &serde_json::Value| -> Option<Vec2> {
            Some(Vec2::new(
                x.get(0)?.as_f64()? as f32,
                x.get(1)?.as_f64()? as f32,
            ))
        };
        let vertex_px: Vec<Vec2> = v["landmarks_px"]
            .as_array()
            .map(|a| a.iter().filter_map(point).collect())
            .unwrap_or_default();
        if vertex_px.len() != 468 {
            return Err(bad(format!("{} landmarks, 468 expected", vertex_px.len())));
        }
        let iris = |k: &str| point(&v[k]).ok_or_else(|| bad(format!("no `{k}`")));
        let iris_px = [iris("right_iris_center_px")?, iris("left_iris_center_px")?];
        Ok(Self {
            photo,
            vertex_px,
            iris_px,
        })
    }
}

/// What the face does at one moment. Directions are the pilot's own: `gaze_right_deg` > 0
/// looks to the pilot's right (the image's left).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Expression {
    /// Eye rotation to the pilot's right, deg (both eyes).
    pub gaze_right_deg: f32,
    /// Eye rotation upwards, deg.
    pub gaze_up_deg: f32,
    /// Upper lid aperture: 1 neutral, 0 closed, 1.6 wide.
    pub upper_lid: f32,
    /// Lower lid aperture: 1 neutral, lower values raise it (a squint).
    pub lower_lid: f32,
    /// Brow lift, eye widths (0 neutral; a raise is 0.1–0.3).
    pub brow_lift: f32,
    /// Head turned to the pilot's right, deg.
    pub head_yaw_deg: f32,
    /// Head tilted chin up, deg.
    pub head_pitch_deg: f32,
    /// Head tilted towards the pilot's right shoulder, deg.
    pub head_roll_deg: f32,
    /// Distance from the camera to the face, m.
    pub distance_m: f32,
    /// Head position off the camera's axis, m (x right, y down in the image).
    pub offset_m: Vec2,
}

impl Default for Expression {
    fn default() -> Self {
        Self {
            gaze_right_deg: 0.0,
            gaze_up_deg: 0.0,
            upper_lid: 1.0,
            lower_lid: 1.0,
            brow_lift: 0.0,
            head_yaw_deg: 0.0,
            head_pitch_deg: 0.0,
            head_roll_deg: 0.0,
            distance_m: 0.5,
            offset_m: Vec2::ZERO,
        }
    }
}

/// One eyeball, posed in camera space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eyeball {
    /// Centre, m.
    pub center_m: Vec3,
    /// Radius, m.
    pub radius_m: f32,
    /// Unit gaze direction (through the pupil).
    pub gaze: Vec3,
    /// A unit vector perpendicular to the gaze, "up" on the iris (for its texture).
    pub up: Vec3,
}

impl Eyeball {
    /// Centre of the iris's visible disc on the eyeball's surface, m.
    pub fn iris_center_m(&self) -> Vec3 {
        self.center_m + self.gaze * self.radius_m
    }
}

/// A posed face in camera space: what the rasteriser draws.
#[derive(Debug, Clone)]
pub struct PosedFace {
    /// Each mesh vertex, m, camera frame (x right, y down, z forward).
    pub vertices_m: Vec<Vec3>,
    /// The eyeballs: right eye, left eye.
    pub eyes: [Eyeball; 2],
}

/// The face model: mesh, identity and eyeball placement, ready to be posed.
#[derive(Debug, Clone)]
pub struct FaceRig {
    /// The mesh.
    pub mesh: FaceMesh,
    /// Whose face.
    pub identity: Identity,
    eye_centers_cm: [Vec3; 2],
    eye_width_cm: f32,
    /// The identity's photo as linear floats, for the rasteriser's bilinear fetches.
    pub(crate) texture: super::texture::Texture,
}

impl FaceRig {
    /// The canonical mesh with the astronaut's face.
    pub fn astronaut() -> Result<Self, FaceError> {
        Ok(Self::new(FaceMesh::canonical()?, Identity::astronaut()?))
    }

    /// A rig of `mesh` textured as `identity`.
    pub fn new(mesh: FaceMesh, identity: Identity) -> Self {
        let v = &mesh.vertices_cm;
        let eye_centers_cm = [0, 1].map(|k| {
            let ring: Vec<usize> = eye_ring(k).collect();
            let c = ring.iter().map(|&i| v[i]).sum::<Vec3>() / ring.len() as f32;
            c - Vec3::Z * EYEBALL_DEPTH_CM
        });
        let eye_width_cm = v[EYE_CORNERS[0][0]].distance(v[EYE_CORNERS[0][1]]);
        let texture = super::texture::Texture::new(&identity.photo);
        Self {
            mesh,
            identity,
            eye_centers_cm,
            eye_width_cm,
            texture,
        }
    }

    /// The iris's radius in the identity's photo, px: the photo's eye width in pixels against
    /// the mesh's in centimetres.
    pub fn iris_radius_px(&self) -> f32 {
        let [o, i] = EYE_CORNERS[0];
        self.identity.vertex_px[o].distance(self.identity.vertex_px[i]) * IRIS_RADIUS_CM
            / self.eye_width_cm
    }

    /// The mesh and eyeballs for `e`, in camera space.
    pub fn pose(&self, e: &Expression) -> PosedFace {
        let base = &self.mesh.vertices_cm;
        let mut v = base.clone();
        let up = e.gaze_up_deg.to_radians().sin() * EYEBALL_RADIUS_CM;
        for k in 0..2 {
            let (upper, lower) = lids(k);
            let line_y = |i: usize| {
                let [a, b] = EYE_CORNERS[k].map(|c| base[c]);
                let t = ((base[i].x - a.x) / (b.x - a.x)).clamp(0.0, 1.0);
                a.y + (b.y - a.y) * t
            };
            for j in 0..7 {
                let (u, l) = (upper[j], lower[j]);
                let gap = base[u].y - base[l].y;
                let lower_y = line_y(l)
                    + (base[l].y - line_y(l)) * e.lower_lid
                    + LOWER_LID_FOLLOWS * up.min(0.0);
                let upper_y = lower_y + gap * e.upper_lid.max(0.0) + UPPER_LID_FOLLOWS * up;
                let upper_y = upper_y.max(lower_y);
                let du = upper_y - base[u].y;
                v[u].y = upper_y;
                v[l].y = lower_y;
                v[CREASES[k][j]].y += 0.5 * du;
            }
            let lift = e.brow_lift * self.eye_width_cm;
            for &i in &BROWS[k] {
                v[i].y += lift;
            }
            for (j, &i) in UPPER_SKIN[k].iter().enumerate() {
                v[i].y += 0.5 * lift;
                v[CREASES[k][j]].y += 0.15 * lift;
            }
        }
        let head = Mat3::from_rotation_z(e.head_roll_deg.to_radians())
            * Mat3::from_rotation_x(-e.head_pitch_deg.to_radians())
            * Mat3::from_rotation_y(-e.head_yaw_deg.to_radians());
        let to_camera = |p_cm: Vec3| {
            let p = head * (p_cm - HEAD_PIVOT_CM) + HEAD_PIVOT_CM;
            Vec3::new(
                p.x / 100.0 + e.offset_m.x,
                -p.y / 100.0 + e.offset_m.y,
                e.distance_m - p.z / 100.0,
            )
        };
        let dir_to_camera = |d: Vec3| {
            let d = head * d;
            Vec3::new(d.x, -d.y, -d.z)
        };
        let (yaw, pitch) = (e.gaze_right_deg.to_radians(), e.gaze_up_deg.to_radians());
        let gaze_mesh = Vec3::new(
            -yaw.sin() * pitch.cos(),
            pitch.sin(),
            yaw.cos() * pitch.cos(),
        );
        let up_mesh = Vec3::new(
            yaw.sin() * pitch.sin(),
            pitch.cos(),
            -yaw.cos() * pitch.sin(),
        );
        let eyes = self.eye_centers_cm.map(|c| Eyeball {
            center_m: to_camera(c),
            radius_m: EYEBALL_RADIUS_CM / 100.0,
            gaze: dir_to_camera(gaze_mesh).normalize(),
            up: dir_to_camera(up_mesh).normalize(),
        });
        PosedFace {
            vertices_m: v.into_iter().map(to_camera).collect(),
            eyes,
        }
    }
}
