//! Semantic checks of a parsed track: everything that parses but cannot be flown.

use super::{Gate, Track};
use glam::{Quat, Vec3};
use rapier3d::math::Pose;
use rapier3d::parry::query::details::intersection_test_cuboid_cuboid;
use rapier3d::parry::shape::Cuboid;
use std::fmt;

/// Clearance a gate opening must leave around the airframe, as a factor of its span.
pub const OPENING_MARGIN_FACTOR: f32 = 1.25;

/// One reason a track cannot be flown, or (see [`TrackProblem::is_warning`]) flies badly.
#[derive(Debug, Clone, PartialEq)]
pub enum TrackProblem {
    /// `order` is empty.
    EmptyOrder,
    /// The track has no gates.
    NoGates,
    /// Two gates share an id.
    DuplicateGateId(String),
    /// `order[index]` names a gate that does not exist.
    UnknownGate {
        /// Position in `order`.
        index: usize,
        /// The unknown id.
        id: String,
    },
    /// A gate's opening leaves too little room for the airframe.
    OpeningTooSmall {
        /// Gate id.
        gate: String,
        /// The opening, m.
        opening_m: f32,
        /// The smallest acceptable opening, m.
        needed_m: f32,
    },
    /// Two gates' frames intersect.
    GatesOverlap(String, String),
    /// A gate's frame or an obstacle intersects a gate frame.
    ObstacleOverlapsGate {
        /// Obstacle name (or index).
        obstacle: String,
        /// Gate id.
        gate: String,
    },
    /// A gate reaches outside the arena or below the ground.
    GateOutOfBounds(String),
    /// The start position lies outside the arena.
    StartOutOfBounds,
    /// The start position lies within a gate's frame volume.
    StartInsideGate(String),
    /// The start position lies within an obstacle.
    StartInsideObstacle(String),
    /// A number is not finite or a size is not positive.
    BadNumber(String),
    /// The start pad has less free height above it than a take-off needs (found by the
    /// planner, with the airframe's controller).
    TakeoffBlocked {
        /// Free height above the drone on the pad, m.
        headroom_m: f32,
        /// What the controller needs, m.
        needed_m: f32,
        /// What is above the pad.
        by: String,
    },
    /// No collision-free way was found into `order[order_index]` from the pass before it (or
    /// from the take-off). On the next lap's way back to the first gate it is a warning.
    GateUnreachable {
        /// Position in `order`.
        order_index: usize,
        /// Gate id.
        gate: String,
        /// Where the leg starts: the previous gate, or the take-off.
        from: String,
        /// What blocks the straight line.
        blocked_by: String,
        /// True for the way from the last pass back to the first, which only races of more
        /// than one lap fly.
        next_lap: bool,
    },
    /// A pass's straight run before (approach) or after (exit) its gate had to be shortened:
    /// the bots have less room to line up or to leave.
    ShortRun {
        /// Position in `order`.
        order_index: usize,
        /// Gate id.
        gate: String,
        /// "approach" or "exit".
        side: &'static str,
        /// The run the plan got, m.
        run_m: f32,
        /// The run it wanted, m.
        wanted_m: f32,
        /// What limited it: the arena bounds or a solid.
        limited_by: String,
    },
    /// A turn on the way into `order[order_index]`, or just after it, that the airframe flies
    /// only slowly.
    TightTurn {
        /// Position in `order`.
        order_index: usize,
        /// Gate id.
        gate: String,
        /// How far the line turns there, degrees.
        turn_deg: f32,
        /// The fastest speed the turn can be flown at within the lateral acceleration the
        /// planner allows, m/s.
        speed_mps: f32,
    },
}

impl TrackProblem {
    /// True for a problem that leaves the track flyable but worse (a short run, a tight turn,
    /// no way into the next lap); `track check` prints these as warnings and still succeeds.
    pub fn is_warning(&self) -> bool {
        matches!(
            self,
            TrackProblem::ShortRun { .. }
                | TrackProblem::TightTurn { .. }
                | TrackProblem::GateUnreachable { next_lap: true, .. }
        )
    }
}

impl fmt::Display for TrackProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TrackProblem::EmptyOrder => write!(f, "`order` is empty: nothing to fly"),
            TrackProblem::NoGates => write!(f, "the track has no gates"),
            TrackProblem::DuplicateGateId(id) => write!(f, "gate id \"{id}\" is used twice"),
            TrackProblem::UnknownGate { index, id } => {
                write!(
                    f,
                    "order[{index}] names gate \"{id}\", which does not exist"
                )
            }
            TrackProblem::OpeningTooSmall {
                gate,
                opening_m,
                needed_m,
            } => write!(
                f,
                "gate \"{gate}\": opening {opening_m:.2} m is too small for the airframe (needs ≥ {needed_m:.2} m)"
            ),
            TrackProblem::GatesOverlap(a, b) => write!(f, "gates \"{a}\" and \"{b}\" overlap"),
            TrackProblem::ObstacleOverlapsGate { obstacle, gate } => {
                write!(f, "obstacle \"{obstacle}\" overlaps gate \"{gate}\"")
            }
            TrackProblem::GateOutOfBounds(g) => {
                write!(
                    f,
                    "gate \"{g}\" reaches outside the arena bounds or below the ground"
                )
            }
            TrackProblem::StartOutOfBounds => {
                write!(f, "the start position is outside the arena bounds")
            }
            TrackProblem::StartInsideGate(g) => {
                write!(f, "the start position is inside gate \"{g}\"")
            }
            TrackProblem::StartInsideObstacle(o) => {
                write!(f, "the start position is inside obstacle \"{o}\"")
            }
            TrackProblem::BadNumber(what) => write!(f, "{what}"),
            TrackProblem::TakeoffBlocked {
                headroom_m,
                needed_m,
                by,
            } => write!(
                f,
                "take-off blocked: {by} is {headroom_m:.2} m above the start pad; a take-off needs {needed_m:.2} m"
            ),
            TrackProblem::GateUnreachable {
                order_index,
                gate,
                from,
                blocked_by,
                next_lap,
            } => write!(
                f,
                "order[{order_index}] gate \"{gate}\" cannot be reached from {from}{} without touching {blocked_by}",
                if *next_lap { " on the next lap" } else { "" }
            ),
            TrackProblem::ShortRun {
                order_index,
                gate,
                side,
                run_m,
                wanted_m,
                limited_by,
            } => write!(
                f,
                "order[{order_index}] gate \"{gate}\": {side} run {run_m:.1} m of the {wanted_m:.1} m wanted, limited by {limited_by}"
            ),
            TrackProblem::TightTurn {
                order_index,
                gate,
                turn_deg,
                speed_mps,
            } => write!(
                f,
                "order[{order_index}] gate \"{gate}\": a {turn_deg:.0}° turn on the way in or just after can be flown at {speed_mps:.1} m/s at most"
            ),
        }
    }
}

/// An oriented box: centre, rotation and half-extents, m.
#[derive(Debug, Clone, Copy)]
struct Obb {
    center: Vec3,
    rotation: Quat,
    half: Vec3,
}

impl Obb {
    fn intersects(&self, other: &Obb) -> bool {
        let p1 = Pose::from_parts(self.center, self.rotation);
        let p2 = Pose::from_parts(other.center, other.rotation);
        intersection_test_cuboid_cuboid(
            &p1.inv_mul(&p2),
            &Cuboid::new(self.half),
            &Cuboid::new(other.half),
        )
    }
    fn contains(&self, p: Vec3, margin: f32) -> bool {
        let local = self.rotation.inverse() * (p - self.center);
        local.abs().cmple(self.half + Vec3::splat(margin)).all()
    }
}

fn gate_obb(g: &Gate) -> Obb {
    let o = g.outer_half_m();
    Obb {
        center: g.center(),
        rotation: g.rotation(),
        half: Vec3::new(g.depth_m / 2.0, o, o),
    }
}

fn obstacle_name(t: &Track, i: usize) -> String {
    let n = &t.obstacles[i].name;
    if n.is_empty() {
        format!("#{i}")
    } else {
        n.clone()
    }
}

/// The physical ranges a track's numbers must lie in (beyond them a file is a mistake, not a
/// track): coordinates within ±[`MAX_COORD_M`]; gate opening, frame and depth and obstacle
/// sizes within [`SIZE_RANGE_M`]; headings within ±[`MAX_HEADING_DEG`]; the wind's mean within
/// ±[`MAX_WIND_MPS`] per axis, its gusts' sd within 0..=[`MAX_GUST_SD_MPS`] and their
/// correlation time within [`GUST_TIME_RANGE_S`].
pub const MAX_COORD_M: f32 = 10_000.0;
/// See [`MAX_COORD_M`], m.
pub const SIZE_RANGE_M: std::ops::RangeInclusive<f32> = 0.01..=1000.0;
/// See [`MAX_COORD_M`], deg (ten turns).
pub const MAX_HEADING_DEG: f32 = 3600.0;
/// See [`MAX_COORD_M`], m/s (a gale).
pub const MAX_WIND_MPS: f32 = 30.0;
/// See [`MAX_COORD_M`], m/s.
pub const MAX_GUST_SD_MPS: f32 = 20.0;
/// See [`MAX_COORD_M`], s.
pub const GUST_TIME_RANGE_S: std::ops::RangeInclusive<f32> = 0.05..=600.0;
/// The start pad must sit this far below the arena's ceiling, m (room to take off).
pub const START_CEILING_CLEARANCE_M: f32 = 1.0;

/// Checks a parsed track for an airframe of the given span (rotor tip to rotor tip), m: every
/// number finite and within the ranges above, every id non-empty and unique, every reference
/// resolved, then the geometry.
///
/// Returns every problem found, in a stable order; an empty list means the track is flyable.
pub fn check_track(t: &Track, airframe_span_m: f32) -> Vec<TrackProblem> {
    let mut out = Vec::new();
    let coord = |x: &f32| x.is_finite() && x.abs() <= MAX_COORD_M;
    let finite3 = |v: &[f32; 3]| v.iter().all(coord);
    let heading = |h: f32| h.is_finite() && h.abs() <= MAX_HEADING_DEG;
    let size = |x: f32| SIZE_RANGE_M.contains(&x);
    let (lo, hi) = (SIZE_RANGE_M.start(), SIZE_RANGE_M.end());
    if t.name.trim().is_empty() {
        out.push(TrackProblem::BadNumber("name: must not be empty".into()));
    }
    if let Some(w) = &t.wind {
        if !w
            .mean_mps
            .iter()
            .all(|v| v.is_finite() && v.abs() <= MAX_WIND_MPS)
        {
            out.push(TrackProblem::BadNumber(format!(
                "wind: mean_mps {:?} must be numbers within ±{MAX_WIND_MPS} m/s",
                w.mean_mps
            )));
        }
        if !(0.0..=MAX_GUST_SD_MPS).contains(&w.gust_sd_mps) {
            out.push(TrackProblem::BadNumber(format!(
                "wind: gust_sd_mps {} must be within 0..={MAX_GUST_SD_MPS} m/s",
                w.gust_sd_mps
            )));
        }
        if !GUST_TIME_RANGE_S.contains(&w.gust_time_s) {
            out.push(TrackProblem::BadNumber(format!(
                "wind: gust_time_s {} must be within {}..={} s",
                w.gust_time_s,
                GUST_TIME_RANGE_S.start(),
                GUST_TIME_RANGE_S.end()
            )));
        }
    }

    if !finite3(&t.bounds.min)
        || !finite3(&t.bounds.max)
        || (0..3).any(|i| t.bounds.min[i] >= t.bounds.max[i])
    {
        out.push(TrackProblem::BadNumber(format!(
            "bounds: `min` must be below `max` on every axis, each within ±{MAX_COORD_M} m"
        )));
    }
    if !finite3(&t.start.position) || !heading(t.start.heading_deg) {
        out.push(TrackProblem::BadNumber(format!(
            "start: position within ±{MAX_COORD_M} m and heading within ±{MAX_HEADING_DEG}°"
        )));
    } else if finite3(&t.bounds.min) && finite3(&t.bounds.max) {
        let p = t.start.position;
        // Outside the bounds is `StartOutOfBounds`, below; inside, the pad needs headroom.
        let inside = (0..3).all(|i| p[i] >= t.bounds.min[i] && p[i] <= t.bounds.max[i]);
        if inside && p[2] > t.bounds.max[2] - START_CEILING_CLEARANCE_M {
            out.push(TrackProblem::BadNumber(format!(
                "start: {p:?} must be {START_CEILING_CLEARANCE_M} m below the bounds' ceiling"
            )));
        }
    }
    if t.gates.is_empty() {
        out.push(TrackProblem::NoGates);
    }
    if t.order.is_empty() {
        out.push(TrackProblem::EmptyOrder);
    }
    for (i, g) in t.gates.iter().enumerate() {
        if g.id.trim().is_empty() {
            out.push(TrackProblem::BadNumber(format!(
                "gate {}: its id must not be empty",
                i + 1
            )));
        }
        if t.gates[..i].iter().any(|o| o.id == g.id) {
            out.push(TrackProblem::DuplicateGateId(g.id.clone()));
        }
        if !finite3(&g.center)
            || !heading(g.heading_deg)
            || !(size(g.opening_m) && size(g.frame_m) && size(g.depth_m))
        {
            out.push(TrackProblem::BadNumber(format!(
                "gate \"{}\": centre within ±{MAX_COORD_M} m, heading within ±{MAX_HEADING_DEG}°, opening/frame/depth within {lo}..={hi} m",
                g.id
            )));
        }
    }
    for (i, o) in t.obstacles.iter().enumerate() {
        let h = o.half_extents();
        if !finite3(&o.center)
            || !heading(o.heading_deg)
            || !h.is_finite()
            || !(size(2.0 * h.min_element()) && size(2.0 * h.max_element()))
        {
            out.push(TrackProblem::BadNumber(format!(
                "obstacle \"{}\": centre within ±{MAX_COORD_M} m, heading within ±{MAX_HEADING_DEG}° (a number), sizes within {lo}..={hi} m",
                obstacle_name(t, i)
            )));
        } else if finite3(&t.bounds.min) && finite3(&t.bounds.max) {
            let c = o.center;
            let inside = (0..3).all(|k| c[k] >= t.bounds.min[k] && c[k] <= t.bounds.max[k]);
            if !inside || c[2] + h.z < 0.0 {
                out.push(TrackProblem::BadNumber(format!(
                    "obstacle \"{}\": its centre {c:?} must be inside the bounds and it must reach above the ground",
                    obstacle_name(t, i)
                )));
            }
        }
    }
    if !out.is_empty() {
        // Geometry checks below assume sane numbers.
        return out;
    }
    for (index, pass) in t.order.iter().enumerate() {
        if t.gate_index(pass.gate_id()).is_none() {
            out.push(TrackProblem::UnknownGate {
                index,
                id: pass.gate_id().to_owned(),
            });
        }
    }
    let needed_m = airframe_span_m * OPENING_MARGIN_FACTOR;
    for g in &t.gates {
        if g.opening_m < needed_m {
            out.push(TrackProblem::OpeningTooSmall {
                gate: g.id.clone(),
                opening_m: g.opening_m,
                needed_m,
            });
        }
    }
    let obbs: Vec<Obb> = t.gates.iter().map(gate_obb).collect();
    for i in 0..obbs.len() {
        for j in i + 1..obbs.len() {
            if obbs[i].intersects(&obbs[j]) {
                out.push(TrackProblem::GatesOverlap(
                    t.gates[i].id.clone(),
                    t.gates[j].id.clone(),
                ));
            }
        }
    }
    let obstacle_obbs: Vec<Obb> = t
        .obstacles
        .iter()
        .map(|o| Obb {
            center: o.center.into(),
            rotation: Quat::from_rotation_z(o.heading_deg.to_radians()),
            half: o.half_extents(),
        })
        .collect();
    for (oi, ob) in obstacle_obbs.iter().enumerate() {
        for (gi, gb) in obbs.iter().enumerate() {
            if ob.intersects(gb) {
                out.push(TrackProblem::ObstacleOverlapsGate {
                    obstacle: obstacle_name(t, oi),
                    gate: t.gates[gi].id.clone(),
                });
            }
        }
    }
    for (g, b) in t.gates.iter().zip(&obbs) {
        let corners_inside = [-1.0f32, 1.0].iter().all(|&sx| {
            [-1.0f32, 1.0].iter().all(|&sy| {
                [-1.0f32, 1.0].iter().all(|&sz| {
                    t.bounds
                        .contains(b.center + b.rotation * (b.half * Vec3::new(sx, sy, sz)))
                })
            })
        });
        if !corners_inside {
            out.push(TrackProblem::GateOutOfBounds(g.id.clone()));
        }
    }
    let start = t.start_position();
    if !t.bounds.contains(start) {
        out.push(TrackProblem::StartOutOfBounds);
    }
    let radius = airframe_span_m / 2.0;
    for (g, b) in t.gates.iter().zip(&obbs) {
        if b.contains(start, radius) {
            out.push(TrackProblem::StartInsideGate(g.id.clone()));
        }
    }
    for (oi, b) in obstacle_obbs.iter().enumerate() {
        if b.contains(start, radius) {
            out.push(TrackProblem::StartInsideObstacle(obstacle_name(t, oi)));
        }
    }
    out
}
