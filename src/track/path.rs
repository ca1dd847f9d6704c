//! The shortest flyable path from the start pad through every gate of the order.
//!
//! Model: the drone passes each gate of the order through its opening, shrunk by the airframe
//! radius, and travels straight along the gate normal (in the required direction) for the
//! frame depth plus one airframe radius on either side. Between gates it flies straight lines.
//! Obstacles and other gates are not avoided, so the figure is a lower bound on any real lap.
//! The problem is convex (a sum of norms of affine functions over boxes); it is solved by
//! projected gradient descent with backtracking, which is deterministic.

use super::Track;
use glam::{Vec2, Vec3};

/// Parameters of the shortest-path model.
#[derive(Debug, Clone, Copy)]
pub struct PathOptions {
    /// Airframe radius (half the rotor-tip span), m.
    pub airframe_radius_m: f32,
}

/// The result: the polyline and its length.
#[derive(Debug, Clone)]
pub struct ShortestPath {
    /// Length from the start position through the last gate of the order, m.
    pub length_m: f32,
    /// Length of one more lap: from the last gate's exit back through the whole order, m.
    pub loop_length_m: f32,
    /// Polyline: start, then for each pass its entry, crossing and exit points, m.
    pub points: Vec<Vec3>,
    /// For each pass of the order: the crossing point in the gate plane, m.
    pub crossings: Vec<Vec3>,
}

struct PassGeom {
    center: Vec3,
    lateral: Vec3,
    /// Signed travel direction (normal × direction sign).
    travel: Vec3,
    /// Half-size of the admissible crossing square, m.
    half: f32,
    /// Straight run before and after the crossing, m.
    run: f32,
}

impl PassGeom {
    fn crossing(&self, uv: Vec2) -> Vec3 {
        self.center + self.lateral * uv.x + Vec3::Z * uv.y
    }
}

fn total_length(start: Vec3, passes: &[PassGeom], uv: &[Vec2], laps: usize) -> f32 {
    let mut len = 0.0;
    let mut prev = start;
    for _ in 0..laps {
        for (p, q) in passes.iter().zip(uv) {
            let c = p.crossing(*q);
            len += (c - p.travel * p.run - prev).length() + 2.0 * p.run;
            prev = c + p.travel * p.run;
        }
    }
    len
}

/// Gradient of `total_length` w.r.t. each (u, v) for the given number of laps.
fn gradient(start: Vec3, passes: &[PassGeom], uv: &[Vec2], laps: usize) -> Vec<Vec2> {
    let mut g = vec![Vec2::ZERO; passes.len()];
    let mut prev = start;
    let mut prev_idx: Option<usize> = None;
    for _ in 0..laps {
        for (i, (p, q)) in passes.iter().zip(uv).enumerate() {
            let c = p.crossing(*q);
            let entry = c - p.travel * p.run;
            let d = entry - prev;
            let n = d.length();
            if n > 1e-9 {
                let dir = d / n;
                g[i] += Vec2::new(dir.dot(p.lateral), dir.z);
                if let Some(j) = prev_idx {
                    g[j] -= Vec2::new(dir.dot(passes[j].lateral), dir.z);
                }
            }
            prev = c + p.travel * p.run;
            prev_idx = Some(i);
        }
    }
    g
}

fn clamp_uv(passes: &[PassGeom], uv: &mut [Vec2]) {
    for (p, q) in passes.iter().zip(uv.iter_mut()) {
        *q = q.clamp(Vec2::splat(-p.half), Vec2::splat(p.half));
    }
}

fn solve(start: Vec3, passes: &[PassGeom], laps: usize) -> Vec<Vec2> {
    let mut uv = vec![Vec2::ZERO; passes.len()];
    let mut f = total_length(start, passes, &uv, laps);
    let mut step = 0.5f32;
    for _ in 0..4000 {
        let g = gradient(start, passes, &uv, laps);
        let mut improved = false;
        while step > 1e-6 {
            let mut cand: Vec<Vec2> = uv.iter().zip(&g).map(|(q, d)| *q - *d * step).collect();
            clamp_uv(passes, &mut cand);
            let fc = total_length(start, passes, &cand, laps);
            if fc < f - 1e-7 {
                uv = cand;
                f = fc;
                step *= 1.5;
                improved = true;
                break;
            }
            step *= 0.5;
        }
        if !improved {
            break;
        }
    }
    uv
}

/// Computes the shortest flyable path of a checked track.
pub fn shortest_path(track: &Track, opts: PathOptions) -> ShortestPath {
    let passes: Vec<PassGeom> = track
        .resolved_order()
        .into_iter()
        .map(|(gi, sign)| {
            let g = &track.gates[gi];
            PassGeom {
                center: g.center(),
                lateral: g.lateral(),
                travel: g.normal() * sign,
                half: (g.opening_m / 2.0 - opts.airframe_radius_m).max(0.0),
                run: g.depth_m / 2.0 + opts.airframe_radius_m,
            }
        })
        .collect();
    let start = track.start_position();
    let uv = solve(start, &passes, 1);
    let length_m = total_length(start, &passes, &uv, 1);
    let mut points = vec![start];
    let mut crossings = Vec::new();
    for (p, q) in passes.iter().zip(&uv) {
        let c = p.crossing(*q);
        points.extend([c - p.travel * p.run, c, c + p.travel * p.run]);
        crossings.push(c);
    }
    // Steady-state lap: optimise two laps from the start and take the second lap's length.
    let uv2 = solve(start, &passes, 2);
    let loop_length_m =
        total_length(start, &passes, &uv2, 2) - total_length(start, &passes, &uv2, 1);
    ShortestPath {
        length_m,
        loop_length_m,
        points,
        crossings,
    }
}
