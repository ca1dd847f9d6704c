//! Where to cross each gate: the points that make the straight-line path through the order
//! shortest.
//!
//! Model: the drone passes each gate of the order through its opening, shrunk by an inset (the
//! airframe radius, plus any margin), and travels straight along the gate normal (in the
//! required direction) for half the frame depth plus the inset on either side; between gates
//! it flies straight lines. Solids are ignored here: the planner (`crate::plan`) routes the
//! legs between these crossings around them. The problem is convex (a sum of norms of affine
//! functions over boxes); it is solved by projected gradient descent with backtracking, which
//! is deterministic.

use super::Track;
use glam::{Vec2, Vec3};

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

fn total_length(start: Vec3, passes: &[PassGeom], uv: &[Vec2]) -> f32 {
    let mut len = 0.0;
    let mut prev = start;
    for (p, q) in passes.iter().zip(uv) {
        let c = p.crossing(*q);
        len += (c - p.travel * p.run - prev).length() + 2.0 * p.run;
        prev = c + p.travel * p.run;
    }
    len
}

/// Gradient of `total_length` w.r.t. each (u, v).
fn gradient(start: Vec3, passes: &[PassGeom], uv: &[Vec2]) -> Vec<Vec2> {
    let mut g = vec![Vec2::ZERO; passes.len()];
    let mut prev = start;
    let mut prev_idx: Option<usize> = None;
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
    g
}

fn clamp_uv(passes: &[PassGeom], uv: &mut [Vec2]) {
    for (p, q) in passes.iter().zip(uv.iter_mut()) {
        *q = q.clamp(Vec2::splat(-p.half), Vec2::splat(p.half));
    }
}

fn solve(start: Vec3, passes: &[PassGeom]) -> Vec<Vec2> {
    let mut uv = vec![Vec2::ZERO; passes.len()];
    let mut f = total_length(start, passes, &uv);
    let mut step = 0.5f32;
    for _ in 0..4000 {
        let g = gradient(start, passes, &uv);
        let mut improved = false;
        while step > 1e-6 {
            let mut cand: Vec<Vec2> = uv.iter().zip(&g).map(|(q, d)| *q - *d * step).collect();
            clamp_uv(passes, &mut cand);
            let fc = total_length(start, passes, &cand);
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

/// For each pass of a checked track's order, the point in the gate plane where the shortest
/// straight-line path from the start crosses it, kept `inset_m` inside the opening, m.
pub fn best_crossings(track: &Track, inset_m: f32) -> Vec<Vec3> {
    let passes: Vec<PassGeom> = track
        .resolved_order()
        .into_iter()
        .map(|(gi, sign)| {
            let g = &track.gates[gi];
            PassGeom {
                center: g.center(),
                lateral: g.lateral(),
                travel: g.normal() * sign,
                half: (g.opening_m / 2.0 - inset_m).max(0.0),
                run: g.depth_m / 2.0 + inset_m,
            }
        })
        .collect();
    let uv = solve(track.start_position(), &passes);
    passes
        .iter()
        .zip(&uv)
        .map(|(p, q)| p.crossing(*q))
        .collect()
}
