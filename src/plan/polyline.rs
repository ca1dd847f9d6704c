//! A polyline with arc length and per-vertex corner speeds: the shape of each path of the
//! racing line, and what the bots measure their progress and speed limits on.

use glam::Vec3;

/// A polyline with its arc length and the speed each vertex can be flown through.
#[derive(Debug, Clone, PartialEq)]
pub struct Polyline {
    /// Vertices, m.
    pub points: Vec<Vec3>,
    /// Arc length at each vertex from the first, m.
    pub s_m: Vec<f32>,
    /// Fastest speed through each vertex's turn, m/s (infinite where the line is straight).
    pub corner_mps: Vec<f32>,
}

impl Polyline {
    pub(super) fn new(points: Vec<Vec3>) -> Self {
        let mut s_m = Vec::with_capacity(points.len());
        let mut s = 0.0;
        for (i, p) in points.iter().enumerate() {
            if i > 0 {
                s += p.distance(points[i - 1]);
            }
            s_m.push(s);
        }
        let corner_mps = vec![f32::INFINITY; points.len()];
        Self {
            points,
            s_m,
            corner_mps,
        }
    }

    /// Total length, m.
    pub fn length_m(&self) -> f32 {
        self.s_m.last().copied().unwrap_or(0.0)
    }

    /// The point at arc length `s_m` (clamped to the line), m; the origin for an empty line.
    pub fn at(&self, s_m: f32) -> Vec3 {
        let n = self.points.len();
        if n <= 1 || s_m <= 0.0 {
            return self.points.first().copied().unwrap_or(Vec3::ZERO);
        }
        let i = self.s_m.partition_point(|&x| x <= s_m).clamp(1, n - 1);
        let (a, b) = (self.points[i - 1], self.points[i]);
        let seg = self.s_m[i] - self.s_m[i - 1];
        if seg <= 1e-6 {
            return b;
        }
        a.lerp(b, ((s_m - self.s_m[i - 1]) / seg).clamp(0.0, 1.0))
    }

    /// The arc length of the point nearest `p` among those with arc length in `lo_m..=hi_m`.
    pub fn nearest_s(&self, p: Vec3, lo_m: f32, hi_m: f32) -> f32 {
        let mut best = (f32::INFINITY, lo_m.max(0.0));
        for i in 1..self.points.len() {
            let (s0, s1) = (self.s_m[i - 1], self.s_m[i]);
            if s1 < lo_m || s0 > hi_m {
                continue;
            }
            let (a, b) = (self.points[i - 1], self.points[i]);
            let d = b - a;
            let len2 = d.length_squared();
            let t = if len2 < 1e-12 {
                0.0
            } else {
                ((p - a).dot(d) / len2).clamp(0.0, 1.0)
            };
            let s = (s0 + t * (s1 - s0)).clamp(lo_m, hi_m);
            let dist = self.at(s).distance_squared(p);
            if dist < best.0 {
                best = (dist, s);
            }
        }
        best.1
    }

    /// The fastest speed at `s_m` from which every turn ahead can still be reached at its
    /// corner speed, braking at `brake_mps2`, m/s.
    pub fn speed_limit_mps(&self, s_m: f32, brake_mps2: f32) -> f32 {
        let mut v = f32::INFINITY;
        for (s, c) in self.s_m.iter().zip(&self.corner_mps) {
            if *s < s_m || !c.is_finite() {
                continue;
            }
            let reach = 2.0 * brake_mps2 * (s - s_m);
            if reach.sqrt() > v {
                break;
            }
            v = v.min((c * c + reach).sqrt());
        }
        v
    }
}

pub(super) fn first_direction(p: &Polyline) -> Option<Vec3> {
    (p.points.len() >= 2).then(|| (p.points[1] - p.points[0]).normalize_or_zero())
}

/// Corner speed of a turn from direction `d0` to `d1` with `room_m` of straight line on
/// either side, at lateral acceleration `a`: the largest arc tangent to both within the room.
fn corner_speed(d0: Vec3, d1: Vec3, room_m: f32, a: f32) -> f32 {
    let turn = d0.dot(d1).clamp(-1.0, 1.0).acos();
    if turn < 1e-3 {
        return f32::INFINITY;
    }
    let half = turn / 2.0;
    let radius = room_m * half.cos().max(0.0) / half.sin().max(1e-6);
    (a * radius).sqrt()
}

pub(super) fn set_corners(p: &mut Polyline, a: f32, after: Option<Vec3>) {
    let n = p.points.len();
    for i in 1..n.saturating_sub(1) {
        let (l0, l1) = (p.s_m[i] - p.s_m[i - 1], p.s_m[i + 1] - p.s_m[i]);
        let d0 = (p.points[i] - p.points[i - 1]) / l0.max(1e-6);
        let d1 = (p.points[i + 1] - p.points[i]) / l1.max(1e-6);
        p.corner_mps[i] = corner_speed(d0, d1, l0.min(l1) / 2.0, a);
    }
    if let (Some(d1), true) = (after, n >= 2) {
        let l0 = p.s_m[n - 1] - p.s_m[n - 2];
        let d0 = (p.points[n - 1] - p.points[n - 2]) / l0.max(1e-6);
        // The exit run is short; give the turn the run's length as room.
        p.corner_mps[n - 1] = corner_speed(d0, d1, l0, a);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polyline_measures_and_projects() {
        let p = Polyline::new(vec![Vec3::ZERO, Vec3::X * 3.0, Vec3::new(3.0, 4.0, 0.0)]);
        assert_eq!(p.length_m(), 7.0);
        assert_eq!(p.at(5.0), Vec3::new(3.0, 2.0, 0.0));
        let s = p.nearest_s(Vec3::new(4.0, 1.0, 0.0), 0.0, 7.0);
        assert!((s - 4.0).abs() < 1e-5, "{s}");
        // Limited to a window, the nearest point is its end.
        assert_eq!(p.nearest_s(Vec3::new(4.0, 1.0, 0.0), 0.0, 2.0), 2.0);
    }

    #[test]
    fn a_right_angle_with_room_is_faster_than_one_without() {
        let fast = corner_speed(Vec3::X, Vec3::Y, 4.0, 2.5);
        let slow = corner_speed(Vec3::X, Vec3::Y, 0.5, 2.5);
        assert!(
            fast > slow && (fast - 10f32.sqrt()).abs() < 1e-3,
            "{fast} {slow}"
        );
        assert!(corner_speed(Vec3::X, -Vec3::X, 4.0, 2.5) < 0.1);
    }
}
