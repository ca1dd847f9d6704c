//! What a drone must not touch, as the planner sees it.
//!
//! Every gate is *closed* here: its whole outer square (frame and opening) is one solid slab,
//! so no planned leg passes through a gate out of turn (the race would count it, or miss the
//! gates skipped). Each pass's own straight run through its opening is the only way through a
//! gate, and the planner adds it itself. Posts and obstacles are their exact shapes. Tests grow
//! every shape by a clearance (boxes by a cube, pillars by a cylinder), which is conservative.

use crate::track::{ObstacleShape, Track};
use glam::{Quat, Vec2, Vec3};

/// Which part of the track a solid is, for messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolidRef {
    /// Gate `i` (its frame, opening closed).
    Gate(usize),
    /// One of the two posts under gate `i`.
    Post(usize),
    /// Obstacle `i`.
    Obstacle(usize),
}

impl SolidRef {
    /// A short phrase naming the solid on `track`: `gate "g3"`, `a post of gate "g3"`,
    /// `obstacle "tower"`.
    pub fn describe(self, track: &Track) -> String {
        match self {
            SolidRef::Gate(i) => format!("gate \"{}\"", track.gates[i].id),
            SolidRef::Post(i) => format!("a post of gate \"{}\"", track.gates[i].id),
            SolidRef::Obstacle(i) => {
                let n = &track.obstacles[i].name;
                if n.is_empty() {
                    format!("obstacle #{i}")
                } else {
                    format!("obstacle \"{n}\"")
                }
            }
        }
    }
}

#[derive(Debug, Clone, Copy)]
enum Shape {
    /// An oriented box: centre, rotation (about z only), half-extents, m.
    Box {
        center: Vec3,
        rotation: Quat,
        half: Vec3,
    },
    /// A vertical cylinder, m.
    Pillar {
        axis: Vec2,
        radius: f32,
        z_min: f32,
        z_max: f32,
    },
}

/// One solid and its world bounding box (without clearance), m.
#[derive(Debug, Clone, Copy)]
struct Solid {
    shape: Shape,
    what: SolidRef,
    lo: Vec3,
    hi: Vec3,
}

impl Solid {
    fn new(shape: Shape, what: SolidRef) -> Self {
        let (lo, hi) = match shape {
            Shape::Box {
                center,
                rotation,
                half,
            } => {
                let ext = (rotation * Vec3::new(half.x, 0.0, 0.0)).abs()
                    + (rotation * Vec3::new(0.0, half.y, 0.0)).abs()
                    + (rotation * Vec3::new(0.0, 0.0, half.z)).abs();
                (center - ext, center + ext)
            }
            Shape::Pillar {
                axis,
                radius,
                z_min,
                z_max,
            } => (
                Vec3::new(axis.x - radius, axis.y - radius, z_min),
                Vec3::new(axis.x + radius, axis.y + radius, z_max),
            ),
        };
        Self {
            shape,
            what,
            lo,
            hi,
        }
    }

    fn contains(&self, p: Vec3, c: f32) -> bool {
        if p.cmplt(self.lo - c).any() || p.cmpgt(self.hi + c).any() {
            return false;
        }
        match self.shape {
            Shape::Box {
                center,
                rotation,
                half,
            } => {
                let l = rotation.inverse() * (p - center);
                l.abs().cmple(half + c).all()
            }
            Shape::Pillar {
                axis,
                radius,
                z_min,
                z_max,
            } => p.z >= z_min - c && p.z <= z_max + c && p.truncate().distance(axis) <= radius + c,
        }
    }

    fn hits_segment(&self, a: Vec3, b: Vec3, c: f32) -> bool {
        if a.min(b).cmpgt(self.hi + c).any() || a.max(b).cmplt(self.lo - c).any() {
            return false;
        }
        match self.shape {
            Shape::Box {
                center,
                rotation,
                half,
            } => {
                let inv = rotation.inverse();
                let (la, lb) = (inv * (a - center), inv * (b - center));
                segment_hits_aabb(la, lb, -(half + c), half + c)
            }
            Shape::Pillar {
                axis,
                radius,
                z_min,
                z_max,
            } => {
                // Clip the segment to the pillar's height, then measure in the plane.
                let (mut t0, mut t1) = (0.0f32, 1.0f32);
                let dz = b.z - a.z;
                let (zl, zh) = (z_min - c, z_max + c);
                if dz.abs() < 1e-9 {
                    if a.z < zl || a.z > zh {
                        return false;
                    }
                } else {
                    let (u, v) = ((zl - a.z) / dz, (zh - a.z) / dz);
                    t0 = t0.max(u.min(v));
                    t1 = t1.min(u.max(v));
                    if t0 > t1 {
                        return false;
                    }
                }
                let (pa, pb) = (a.lerp(b, t0).truncate(), a.lerp(b, t1).truncate());
                point_segment_distance_2d(axis, pa, pb) <= radius + c
            }
        }
    }

    /// Distance straight up from `p` to this solid (0 inside it), or `None` when the vertical
    /// ray misses.
    fn distance_up(&self, p: Vec3) -> Option<f32> {
        if p.z > self.hi.z {
            return None;
        }
        let inside_xy = match self.shape {
            Shape::Box {
                center,
                rotation,
                half,
            } => {
                let l = rotation.inverse() * (p - center);
                l.x.abs() <= half.x && l.y.abs() <= half.y
            }
            Shape::Pillar { axis, radius, .. } => p.truncate().distance(axis) <= radius,
        };
        inside_xy.then(|| (self.lo.z - p.z).max(0.0))
    }
}

fn segment_hits_aabb(a: Vec3, b: Vec3, lo: Vec3, hi: Vec3) -> bool {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for i in 0..3 {
        if d[i].abs() < 1e-9 {
            if a[i] < lo[i] || a[i] > hi[i] {
                return false;
            }
        } else {
            let (u, v) = ((lo[i] - a[i]) / d[i], (hi[i] - a[i]) / d[i]);
            t0 = t0.max(u.min(v));
            t1 = t1.min(u.max(v));
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

fn point_segment_distance_2d(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    let d = b - a;
    let len2 = d.length_squared();
    let t = if len2 < 1e-12 {
        0.0
    } else {
        ((p - a).dot(d) / len2).clamp(0.0, 1.0)
    };
    p.distance(a + d * t)
}

/// Every solid of a track, in a stable order (gates, their posts, obstacles).
#[derive(Debug, Clone)]
pub struct Solids {
    /// Gates closed, posts, obstacles: what legs avoid.
    closed: Vec<Solid>,
    /// Frame bars, posts, obstacles: what the simulation collides with (for the headroom).
    exact: Vec<Solid>,
}

impl Solids {
    /// The solids of a checked track.
    pub fn of(track: &Track) -> Self {
        let ground = track.bounds.ground_z();
        let mut closed = Vec::new();
        let mut exact = Vec::new();
        for (i, g) in track.gates.iter().enumerate() {
            let o = g.outer_half_m();
            closed.push(Solid::new(
                Shape::Box {
                    center: g.center(),
                    rotation: g.rotation(),
                    half: Vec3::new(g.depth_m / 2.0, o, o),
                },
                SolidRef::Gate(i),
            ));
            for (center, half) in g.frame_boxes() {
                exact.push(Solid::new(
                    Shape::Box {
                        center,
                        rotation: g.rotation(),
                        half,
                    },
                    SolidRef::Gate(i),
                ));
            }
            for (center, half) in g.post_boxes(ground) {
                let post = Solid::new(
                    Shape::Box {
                        center,
                        rotation: g.rotation(),
                        half,
                    },
                    SolidRef::Post(i),
                );
                closed.push(post);
                exact.push(post);
            }
        }
        for (i, ob) in track.obstacles.iter().enumerate() {
            let center = Vec3::from(ob.center);
            let shape = match ob.shape {
                ObstacleShape::Box { size_m } => Shape::Box {
                    center,
                    rotation: Quat::from_rotation_z(ob.heading_deg.to_radians()),
                    half: Vec3::from(size_m) / 2.0,
                },
                ObstacleShape::Pillar { radius_m, height_m } => Shape::Pillar {
                    axis: center.truncate(),
                    radius: radius_m,
                    z_min: center.z - height_m / 2.0,
                    z_max: center.z + height_m / 2.0,
                },
            };
            let s = Solid::new(shape, SolidRef::Obstacle(i));
            closed.push(s);
            exact.push(s);
        }
        Self { closed, exact }
    }

    /// The first solid (gates closed) within `clearance_m` of point `p`, if any.
    pub fn at_point(&self, p: Vec3, clearance_m: f32) -> Option<SolidRef> {
        self.closed
            .iter()
            .find(|s| s.contains(p, clearance_m))
            .map(|s| s.what)
    }

    /// The first solid (gates closed; gate `except` and its posts left out) that the segment
    /// `a`–`b` comes within `clearance_m` of, if any.
    pub fn on_segment(
        &self,
        a: Vec3,
        b: Vec3,
        clearance_m: f32,
        except: Option<usize>,
    ) -> Option<SolidRef> {
        self.closed
            .iter()
            .filter(|s| {
                !matches!((s.what, except), (SolidRef::Gate(i) | SolidRef::Post(i), Some(j)) if i == j)
            })
            .find(|s| s.hits_segment(a, b, clearance_m))
            .map(|s| s.what)
    }

    /// Free height straight above `p`, m, against what the simulation collides with (frame
    /// bars, posts, obstacles; an opening is free), and the solid that limits it. Infinite
    /// when nothing is above. The same ray the simulated controller casts before take-off.
    pub fn headroom_m(&self, p: Vec3) -> (f32, Option<SolidRef>) {
        self.exact
            .iter()
            .filter_map(|s| s.distance_up(p).map(|d| (d, Some(s.what))))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap_or((f32::INFINITY, None))
    }

    /// Visits every solid that legs avoid, grown by `clearance_m`: its world bounding box and
    /// a point test.
    pub(super) fn each_grown(
        &self,
        clearance_m: f32,
        mut f: impl FnMut(Vec3, Vec3, &dyn Fn(Vec3) -> bool),
    ) {
        for s in &self.closed {
            f(s.lo - clearance_m, s.hi + clearance_m, &|p| {
                s.contains(p, clearance_m)
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_box_and_pillar_tests() {
        let b = Solid::new(
            Shape::Box {
                center: Vec3::ZERO,
                rotation: Quat::IDENTITY,
                half: Vec3::ONE,
            },
            SolidRef::Obstacle(0),
        );
        assert!(b.hits_segment(Vec3::new(-3.0, 0.0, 0.0), Vec3::new(3.0, 0.0, 0.0), 0.0));
        assert!(!b.hits_segment(Vec3::new(-3.0, 1.5, 0.0), Vec3::new(3.0, 1.5, 0.0), 0.4));
        assert!(b.hits_segment(Vec3::new(-3.0, 1.5, 0.0), Vec3::new(3.0, 1.5, 0.0), 0.6));
        let p = Solid::new(
            Shape::Pillar {
                axis: Vec2::ZERO,
                radius: 1.0,
                z_min: 0.0,
                z_max: 2.0,
            },
            SolidRef::Obstacle(1),
        );
        assert!(p.hits_segment(Vec3::new(-3.0, 0.5, 1.0), Vec3::new(3.0, 0.5, 1.0), 0.0));
        assert!(!p.hits_segment(Vec3::new(-3.0, 0.5, 2.5), Vec3::new(3.0, 0.5, 2.5), 0.4));
        assert!(!p.hits_segment(Vec3::new(-3.0, 1.3, 1.0), Vec3::new(3.0, 1.3, 1.0), 0.2));
        assert_eq!(p.distance_up(Vec3::new(0.0, 0.0, -1.0)), Some(1.0));
        assert_eq!(p.distance_up(Vec3::new(2.0, 0.0, -1.0)), None);
    }
}
