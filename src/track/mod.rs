//! Race tracks: the RON schema, loading with `path:line:col` errors, semantic checks and the
//! best gate crossings (the planner in `crate::plan` routes between them).
//!
//! Coordinates are world metres, Z up (x east, y north). A heading is a yaw angle in degrees,
//! counter-clockwise from +x seen from above; a gate's heading is the direction a drone must
//! travel to pass it "forward".
//!
//! ```ron
//! Track(
//!     name: "Example",
//!     description: "Two gates in a line",
//!     bounds: (min: (-5.0, -5.0, 0.0), max: (20.0, 5.0, 6.0)),
//!     start: (position: (0.0, 0.0, 0.0), heading_deg: 0.0),
//!     gates: [
//!         (id: "a", center: (5.0, 0.0, 1.5), heading_deg: 0.0),
//!         (id: "b", center: (12.0, 0.0, 2.0), heading_deg: 0.0, opening_m: 1.4, frame_m: 0.1),
//!     ],
//!     order: [Forward("a"), Forward("b")],
//!     obstacles: [],
//! )
//! ```

mod check;
pub mod edit;
mod path;
pub mod write;

pub use check::{TrackProblem, check_track};
pub use path::best_crossings;

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Default inner opening of a gate, m (the paper's 1.4 m square gates).
pub const DEFAULT_GATE_OPENING_M: f32 = 1.4;
/// Default width of a gate's frame bar seen face-on, m.
pub const DEFAULT_GATE_FRAME_M: f32 = 0.1;
/// Default depth of a gate's frame along its travel direction, m.
pub const DEFAULT_GATE_DEPTH_M: f32 = 0.1;

/// A whole race track as stored in a `.ron` file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Track {
    /// Human-readable name shown in menus and reports.
    pub name: String,
    /// Free text: what the track exercises.
    #[serde(default)]
    pub description: String,
    /// The arena: leaving this box ends the run as out of bounds. `min.z` is the ground height.
    pub bounds: Bounds,
    /// Where and how the drone stands before take-off.
    pub start: StartPose,
    /// Every gate of the track, by id.
    pub gates: Vec<Gate>,
    /// The sequence to fly; a gate may appear more than once, in either direction.
    pub order: Vec<GatePass>,
    /// Static obstacles (collide like gate frames).
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// Optional steady wind with gusts; calm when absent.
    #[serde(default)]
    pub wind: Option<WindSpec>,
}

/// Axis-aligned arena box, m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    /// Lowest corner, m; `min[2]` is the ground plane.
    pub min: [f32; 3],
    /// Highest corner, m.
    pub max: [f32; 3],
}

impl Bounds {
    /// True when `p` lies inside the box (boundary included).
    pub fn contains(&self, p: Vec3) -> bool {
        let (lo, hi) = (Vec3::from(self.min), Vec3::from(self.max));
        p.cmpge(lo).all() && p.cmple(hi).all()
    }
    /// Ground height, m.
    pub fn ground_z(&self) -> f32 {
        self.min[2]
    }
}

/// The drone's pose on the start pad.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartPose {
    /// Position of the drone's centre when it sits on the pad, m (z is usually the ground).
    pub position: [f32; 3],
    /// Initial heading, degrees CCW from +x.
    #[serde(default)]
    pub heading_deg: f32,
}

/// One square gate: a frame standing on two posts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gate {
    /// Unique id used by `order`.
    pub id: String,
    /// Centre of the opening, m.
    pub center: [f32; 3],
    /// Forward travel direction through the gate, degrees CCW from +x.
    #[serde(default)]
    pub heading_deg: f32,
    /// Inner opening (width = height), m.
    #[serde(default = "default_opening")]
    pub opening_m: f32,
    /// Frame bar width seen face-on, m.
    #[serde(default = "default_frame")]
    pub frame_m: f32,
    /// Frame depth along the travel direction, m.
    #[serde(default = "default_depth")]
    pub depth_m: f32,
}

fn default_opening() -> f32 {
    DEFAULT_GATE_OPENING_M
}
fn default_frame() -> f32 {
    DEFAULT_GATE_FRAME_M
}
fn default_depth() -> f32 {
    DEFAULT_GATE_DEPTH_M
}

impl Gate {
    /// Centre of the opening as a vector, m.
    pub fn center(&self) -> Vec3 {
        Vec3::from(self.center)
    }
    /// Rotation from gate-local axes (x = travel direction, y = left, z = up) to world.
    pub fn rotation(&self) -> Quat {
        Quat::from_rotation_z(self.heading_deg.to_radians())
    }
    /// Unit travel direction (the gate plane's normal), world.
    pub fn normal(&self) -> Vec3 {
        self.rotation() * Vec3::X
    }
    /// Unit vector along the opening's width (to the left of travel), world.
    pub fn lateral(&self) -> Vec3 {
        self.rotation() * Vec3::Y
    }
    /// Half of the outer frame size (opening plus two bars), m.
    pub fn outer_half_m(&self) -> f32 {
        self.opening_m / 2.0 + self.frame_m
    }
    /// The four frame bars as (centre, half-extents in gate-local axes), world centres.
    pub fn frame_boxes(&self) -> [(Vec3, Vec3); 4] {
        let (c, r) = (self.center(), self.rotation());
        let h = self.opening_m / 2.0 + self.frame_m / 2.0;
        let long = self.outer_half_m();
        let (d, t) = (self.depth_m / 2.0, self.frame_m / 2.0);
        [
            (c + r * Vec3::new(0.0, 0.0, h), Vec3::new(d, long, t)),
            (c + r * Vec3::new(0.0, 0.0, -h), Vec3::new(d, long, t)),
            (c + r * Vec3::new(0.0, h, 0.0), Vec3::new(d, t, long)),
            (c + r * Vec3::new(0.0, -h, 0.0), Vec3::new(d, t, long)),
        ]
    }
    /// The two posts from the ground to the frame's lower corners, as (centre, half-extents),
    /// gate-local extents. Empty when the frame touches the ground.
    pub fn post_boxes(&self, ground_z: f32) -> Vec<(Vec3, Vec3)> {
        let (c, r) = (self.center(), self.rotation());
        let bottom = c.z - self.outer_half_m();
        let len = bottom - ground_z;
        if len <= 1e-3 {
            return Vec::new();
        }
        let y = self.opening_m / 2.0 + self.frame_m / 2.0;
        let half = Vec3::new(self.depth_m / 2.0, self.frame_m / 2.0, len / 2.0);
        [y, -y]
            .into_iter()
            .map(|y| {
                let p = c + r * Vec3::new(0.0, y, 0.0);
                (Vec3::new(p.x, p.y, ground_z + len / 2.0), half)
            })
            .collect()
    }
}

/// One entry of the flying order: a gate id and the direction it must be passed in.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum GatePass {
    /// Pass along the gate's heading.
    Forward(String),
    /// Pass against the gate's heading.
    Reverse(String),
}

impl GatePass {
    /// The gate id this entry names.
    pub fn gate_id(&self) -> &str {
        match self {
            GatePass::Forward(id) | GatePass::Reverse(id) => id,
        }
    }
    /// +1 for forward, −1 for reverse: the sign of the required velocity along the gate normal.
    pub fn direction_sign(&self) -> f32 {
        match self {
            GatePass::Forward(_) => 1.0,
            GatePass::Reverse(_) => -1.0,
        }
    }
}

/// A static obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Label for messages.
    #[serde(default)]
    pub name: String,
    /// Centre, m.
    pub center: [f32; 3],
    /// Yaw, degrees CCW from +x.
    #[serde(default)]
    pub heading_deg: f32,
    /// The obstacle's shape.
    pub shape: ObstacleShape,
}

/// Shapes an obstacle can take.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum ObstacleShape {
    /// A box of the given full size (x, y, z), m.
    Box {
        /// Full size, m.
        size_m: [f32; 3],
    },
    /// A vertical cylinder, m.
    Pillar {
        /// Radius, m.
        radius_m: f32,
        /// Full height, m.
        height_m: f32,
    },
}

impl Obstacle {
    /// Half-extents of the obstacle's local bounding box, m.
    pub fn half_extents(&self) -> Vec3 {
        match self.shape {
            ObstacleShape::Box { size_m } => Vec3::from(size_m) / 2.0,
            ObstacleShape::Pillar { radius_m, height_m } => {
                Vec3::new(radius_m, radius_m, height_m / 2.0)
            }
        }
    }
}

/// Wind: a steady component plus Ornstein–Uhlenbeck gusts drawn from the run's seed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindSpec {
    /// Mean wind velocity, m/s (world).
    #[serde(default)]
    pub mean_mps: [f32; 3],
    /// Standard deviation of the gusts per axis, m/s.
    #[serde(default)]
    pub gust_sd_mps: f32,
    /// Correlation time of the gusts, s.
    #[serde(default = "default_gust_tau")]
    pub gust_time_s: f32,
}

fn default_gust_tau() -> f32 {
    2.0
}

/// Everything that can go wrong reading a track.
#[derive(Debug, thiserror::Error)]
pub enum TrackError {
    /// The file could not be read.
    #[error("{path}: cannot read track: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file is not valid RON for the schema (`path:line:col: message`).
    #[error(transparent)]
    Syntax(#[from] crate::files::SyntaxError),
    /// The file parses but describes an unflyable track.
    #[error("{}", format_problems(path, problems))]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Every problem found (never empty).
        problems: Vec<TrackProblem>,
    },
}

fn format_problems(path: &Path, problems: &[TrackProblem]) -> String {
    problems
        .iter()
        .map(|p| format!("{}: {p}", path.display()))
        .collect::<Vec<_>>()
        .join("\n")
}

impl Track {
    /// Parses RON text. `path` is used only in messages.
    ///
    /// Guarantee: an `Ok` track has passed [`check_track`] for the given airframe size.
    pub fn from_ron_str(text: &str, path: &Path, airframe_span_m: f32) -> Result<Self, TrackError> {
        let track: Track = crate::files::parse_ron(text, path)?;
        let problems = check_track(&track, airframe_span_m);
        if problems.is_empty() {
            Ok(track)
        } else {
            Err(TrackError::Invalid {
                path: path.to_owned(),
                problems,
            })
        }
    }

    /// Reads and checks a track file (see [`Track::from_ron_str`]).
    pub fn load(path: &Path, airframe_span_m: f32) -> Result<Self, TrackError> {
        let text = std::fs::read_to_string(path).map_err(|source| TrackError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_ron_str(&text, path, airframe_span_m)
    }

    /// Index of the gate with this id.
    pub fn gate_index(&self, id: &str) -> Option<usize> {
        self.gates.iter().position(|g| g.id == id)
    }

    /// The order resolved to (gate index, direction sign). Only valid on a checked track.
    pub fn resolved_order(&self) -> Vec<(usize, f32)> {
        self.order
            .iter()
            .filter_map(|p| {
                self.gate_index(p.gate_id())
                    .map(|i| (i, p.direction_sign()))
            })
            .collect()
    }

    /// Start position, m.
    pub fn start_position(&self) -> Vec3 {
        Vec3::from(self.start.position)
    }

    /// A stable hash of the track's content (for replay files).
    pub fn content_hash(&self) -> crate::hash::TrackHash {
        crate::hash::TrackHash(crate::hash::of_ron(self))
    }
}
