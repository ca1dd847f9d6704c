//! Generated tracks: new tracks to race, and many tracks nobody tuned the bots for.
//!
//! Gates stand on a randomly bent closed loop (radius, spacing, heights and headings vary),
//! so the order can be flown lap after lap; a few obstacles stand near the legs, some in the
//! way. A layout is kept only when it passes [`crate::track::check_track`] and the planner finds no error
//! on it, so everything generated is accepted by `track check`; consecutive gates stand at
//! least 5 m apart and each leaves at least 2 m to line up (other warnings are allowed). It lives
//! beside the planner because that is what accepts it.

use super::bot_problems;
use crate::airframe::Airframe;
use crate::rng::Rng;
use crate::track::{
    Bounds, DEFAULT_GATE_DEPTH_M, DEFAULT_GATE_FRAME_M, DEFAULT_GATE_OPENING_M, Gate, GatePass,
    Obstacle, ObstacleShape, StartPose, Track, TrackProblem,
};
use glam::{Vec2, Vec3};
use std::f32::consts::TAU;
use std::path::Path;

/// What to generate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GenerateOptions {
    /// Number of gates (3..=40).
    pub gates: usize,
    /// Number of obstacles (0..=20).
    pub obstacles: usize,
}

impl Default for GenerateOptions {
    fn default() -> Self {
        Self {
            gates: 7,
            obstacles: 2,
        }
    }
}

/// Why no track came out.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    /// The options are outside what the generator supports.
    #[error(
        "cannot generate {gates} gates and {obstacles} obstacles: gates must be 3–40, obstacles 0–20"
    )]
    Options {
        /// Gates asked for.
        gates: usize,
        /// Obstacles asked for.
        obstacles: usize,
    },
    /// No layout passed the checks within the attempts allowed (not seen in practice).
    #[error("no flyable layout found for seed {seed} in {attempts} attempts")]
    NoLayout {
        /// The seed.
        seed: u64,
        /// Attempts made.
        attempts: u32,
    },
}

/// A generated track and its commented RON text (what `track generate` writes; the track is
/// that text parsed back).
#[derive(Debug, Clone)]
pub struct Generated {
    /// The track.
    pub track: Track,
    /// The file's text.
    pub text: String,
}

/// Largest number of layouts tried for one seed.
const ATTEMPTS: u32 = 64;
/// Gate spacing along the loop, m.
const SPACING_M: (f32, f32) = (6.0, 10.0);
/// Closest two gates next in the order may stand, m.
const MIN_SPACING_M: f32 = 5.0;
/// Shortest straight approach a generated gate may leave (the planner wants 3 m), m.
const MIN_APPROACH_M: f32 = 2.0;
/// Gate centre heights, m above the ground.
const HEIGHT_M: (f32, f32) = (1.2, 4.2);
/// Largest height change from one gate to the next, m.
const MAX_CLIMB_M: f32 = 3.0;

/// Generates a track for `seed`, flyable by `airframe`. Deterministic: the same seed and
/// options give the same text.
pub fn generate(
    seed: u64,
    opts: GenerateOptions,
    airframe: &Airframe,
) -> Result<Generated, GenerateError> {
    if !(3..=40).contains(&opts.gates) || opts.obstacles > 20 {
        return Err(GenerateError::Options {
            gates: opts.gates,
            obstacles: opts.obstacles,
        });
    }
    for attempt in 0..ATTEMPTS {
        let mut rng = Rng::fork(seed, &format!("track-generate-{attempt}"));
        let track = layout(&mut rng, seed, opts);
        let text = to_ron(&track, seed, opts);
        // Parse the text back: what is written is what is checked.
        let Ok(track) = Track::from_ron_str(&text, Path::new("generated.ron"), airframe.span_m())
        else {
            continue;
        };
        let spaced = (0..track.gates.len()).all(|i| {
            let (a, b) = (&track.gates[i], &track.gates[(i + 1) % track.gates.len()]);
            Vec3::from(a.center).distance(Vec3::from(b.center)) >= MIN_SPACING_M
        });
        if !spaced {
            continue;
        }
        let fair = bot_problems(&track, airframe).iter().all(|(_, p)| match p {
            TrackProblem::ShortRun {
                side: "approach",
                run_m,
                ..
            } => *run_m >= MIN_APPROACH_M,
            p => p.is_warning(),
        });
        if fair {
            return Ok(Generated { track, text });
        }
    }
    Err(GenerateError::NoLayout {
        seed,
        attempts: ATTEMPTS,
    })
}

fn layout(rng: &mut Rng, seed: u64, opts: GenerateOptions) -> Track {
    let k = opts.gates;
    // A closed loop of about the right length, bent by two random harmonics.
    let mean_spacing = rng.range(SPACING_M.0, SPACING_M.1);
    let radius = mean_spacing * k as f32 / TAU;
    let (a2, p2) = (rng.range(0.0, 0.25), rng.range(0.0, TAU));
    let (a3, p3) = (rng.range(0.0, 0.15), rng.range(0.0, TAU));
    let loop_at = |t: f32| {
        let r = radius * (1.0 + a2 * (2.0 * t + p2).sin() + a3 * (3.0 * t + p3).sin());
        Vec2::new(r * t.cos(), r * t.sin())
    };
    let tangent = |t: f32| (loop_at(t + 1e-3) - loop_at(t - 1e-3)).normalize_or_zero();
    // Gate angles: evenly spread with jitter, never closer than half a step.
    let step = TAU / k as f32;
    let angles: Vec<f32> = (0..k)
        .map(|i| (i as f32 + 0.5 + rng.range(-0.25, 0.25)) * step)
        .collect();
    let mut gates = Vec::with_capacity(k);
    let mut z = rng.range(HEIGHT_M.0, 2.5);
    for (i, &t) in angles.iter().enumerate() {
        if i > 0 {
            let dz = rng.range(-MAX_CLIMB_M, MAX_CLIMB_M);
            z = (z + dz).clamp(HEIGHT_M.0, HEIGHT_M.1);
        }
        let p = loop_at(t);
        let dir = tangent(t);
        let heading = dir.y.atan2(dir.x).to_degrees() + rng.range(-20.0, 20.0);
        gates.push(Gate {
            id: format!("g{}", i + 1),
            center: [round2(p.x), round2(p.y), round2(z)],
            heading_deg: round1(heading.rem_euclid(360.0)),
            opening_m: DEFAULT_GATE_OPENING_M,
            frame_m: DEFAULT_GATE_FRAME_M,
            depth_m: DEFAULT_GATE_DEPTH_M,
        });
    }
    // The pad stands behind the first gate, facing it, far enough to climb to its height.
    let g1 = &gates[0];
    let back = Vec2::from_angle(g1.heading_deg.to_radians()) * -rng.range(6.0, 9.0);
    let s = gate_xy(g1) + back;
    let start = StartPose {
        position: [round2(s.x), round2(s.y), 0.0],
        heading_deg: g1.heading_deg,
    };
    // Obstacles: near the middle of a random leg, sometimes on it.
    let mut obstacles = Vec::with_capacity(opts.obstacles);
    for j in 0..opts.obstacles {
        let leg = rng.below(k as u32) as usize;
        let (a, b) = (gate_xy(&gates[leg]), gate_xy(&gates[(leg + 1) % k]));
        let along = rng.range(0.35, 0.65);
        let normal = (b - a).perp().normalize_or_zero();
        let c = a.lerp(b, along) + normal * rng.range(-2.0, 2.0);
        let (shape, half_h) = if rng.chance(0.5) {
            let h = rng.range(2.5, 7.0);
            (
                ObstacleShape::Pillar {
                    radius_m: round2(rng.range(0.3, 1.0)),
                    height_m: round2(h),
                },
                h / 2.0,
            )
        } else {
            let size = [
                round2(rng.range(0.8, 2.5)),
                round2(rng.range(0.8, 2.5)),
                round2(rng.range(1.0, 5.0)),
            ];
            (ObstacleShape::Box { size_m: size }, size[2] / 2.0)
        };
        obstacles.push(Obstacle {
            name: format!("{}-{}", shape_name(&shape), j + 1),
            center: [round2(c.x), round2(c.y), round2(half_h)],
            heading_deg: round1(rng.range(0.0, 90.0)),
            shape,
        });
    }
    // The arena: everything plus room to turn, and headroom above the highest gate.
    let mut lo = Vec3::from(start.position);
    let mut hi = lo;
    for g in &gates {
        lo = lo.min(Vec3::from(g.center));
        hi = hi.max(Vec3::from(g.center));
    }
    for o in &obstacles {
        lo = lo.min(Vec3::from(o.center));
        hi = hi.max(Vec3::from(o.center) * Vec3::new(1.0, 1.0, 2.0));
    }
    let margin = 6.0;
    let bounds = Bounds {
        min: [(lo.x - margin).floor(), (lo.y - margin).floor(), 0.0],
        max: [
            (hi.x + margin).ceil(),
            (hi.y + margin).ceil(),
            (hi.z + 3.5).ceil().max(8.0),
        ],
    };
    let order = gates
        .iter()
        .map(|g| GatePass::Forward(g.id.clone()))
        .collect();
    Track {
        name: format!("Generated {seed}"),
        description: format!(
            "{k} gates on a bent loop, {} obstacles (gazerace track generate --seed {seed})",
            opts.obstacles
        ),
        bounds,
        start,
        gates,
        order,
        obstacles,
        wind: None,
    }
}

fn gate_xy(g: &Gate) -> Vec2 {
    Vec2::new(g.center[0], g.center[1])
}

fn shape_name(s: &ObstacleShape) -> &'static str {
    match s {
        ObstacleShape::Pillar { .. } => "pillar",
        ObstacleShape::Box { .. } => "block",
    }
}

fn round2(v: f32) -> f32 {
    (v * 100.0).round() / 100.0
}

fn round1(v: f32) -> f32 {
    (v * 10.0).round() / 10.0
}

/// The track as a commented RON file (`track::write::to_commented_ron_with`), headed with the
/// command that made it.
fn to_ron(t: &Track, seed: u64, opts: GenerateOptions) -> String {
    crate::track::write::to_commented_ron_with(
        t,
        &format!(
            "Generated by `gazerace track generate --seed {seed} --gates {} --obstacles {}`.\n\
             Gates stand on a bent closed loop (flown lap after lap), each facing roughly along it;\n\
             obstacles stand near the legs, some in the way. `gazerace track check` accepts it.",
            opts.gates, opts.obstacles
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_text_and_other_seeds_differ() {
        let a = Airframe::default_iris();
        let one = generate(3, GenerateOptions::default(), &a).unwrap();
        assert_eq!(
            one.text,
            generate(3, GenerateOptions::default(), &a).unwrap().text
        );
        assert_ne!(
            one.text,
            generate(4, GenerateOptions::default(), &a).unwrap().text
        );
        let back = Track::from_ron_str(&one.text, Path::new("g.ron"), a.span_m()).unwrap();
        assert_eq!(back, one.track);
        assert_eq!(one.track.gates.len(), 7);
        assert_eq!(one.track.obstacles.len(), 2);
    }
}
