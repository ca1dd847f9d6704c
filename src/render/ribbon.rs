//! Trajectory ribbons: a trail or a ghost drawn as a camera-facing strip of constant minimum
//! width (in metres and in pixels), decimated to the ribbon buffer's fixed size.

use super::camera::Camera;
use glam::Vec3;
use std::ops::Range;

/// Points per trajectory ribbon; longer trails are drawn decimated.
pub const MAX_RIBBON_POINTS: usize = 16_384;

/// Ribbon half-width: at least this many metres, and at least this many pixels.
const RIBBON_MIN_HALF_M: f32 = 0.025;
const RIBBON_MIN_HALF_PX: f32 = 1.5;

/// One ribbon vertex (`RibbonIn` in `shaders/ribbon.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct RibbonVertex {
    /// World position, m.
    pub position: [f32; 3],
    /// Linear RGBA.
    pub color: [f32; 4],
}

/// Appends a camera-facing strip through `points` (decimated to [`MAX_RIBBON_POINTS`]) and
/// returns its vertex range. Zero-length steps (hovering) reuse the previous side vector.
pub(super) fn push_ribbon(
    out: &mut Vec<RibbonVertex>,
    points: &[Vec3],
    cam: &Camera,
    color: [f32; 4],
) -> Range<u32> {
    let start = out.len() as u32;
    if points.len() < 2 {
        return start..start;
    }
    let stride = points.len().div_ceil(MAX_RIBBON_POINTS);
    let last = points.len() - 1;
    let mut side = Vec3::X;
    let mut i = 0;
    loop {
        let p = points[i];
        let tangent = points[(i + stride).min(last)] - points[i.saturating_sub(stride)];
        let s = tangent.cross(p - cam.eye);
        if s.length_squared() > 1e-12 {
            side = s.normalize();
        }
        let half = (cam.pixel_size_at(p) * RIBBON_MIN_HALF_PX).max(RIBBON_MIN_HALF_M);
        out.push(RibbonVertex {
            position: (p + side * half).to_array(),
            color,
        });
        out.push(RibbonVertex {
            position: (p - side * half).to_array(),
            color,
        });
        if i == last {
            break;
        }
        i = (i + stride).min(last);
    }
    start..out.len() as u32
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::DroneState;
    use crate::render::CameraKind;
    use crate::track::Track;
    use glam::Quat;
    use glam::UVec2;

    fn camera() -> Camera {
        let track = Track::from_ron_str(
            r#"Track(name: "t", bounds: (min: (-50.0, -50.0, 0.0), max: (50.0, 50.0, 8.0)),
               start: (position: (0.0, 0.0, 0.0)), gates: [(id: "a", center: (20.0, 0.0, 2.0))],
               order: [Forward("a")])"#,
            std::path::Path::new("t.ron"),
            0.5,
        )
        .unwrap();
        let state = DroneState {
            position: Vec3::new(0.0, 0.0, 0.1),
            velocity: Vec3::ZERO,
            attitude: Quat::IDENTITY,
            body_rates: Vec3::ZERO,
            height_m: 0.1,
            on_ground: true,
        };
        Camera::new(
            CameraKind::Top,
            &state,
            &track,
            &Default::default(),
            UVec2::new(640, 480),
        )
    }

    #[test]
    fn long_trails_are_decimated_to_the_buffer_and_keep_both_ends() {
        let cam = camera();
        let n = 3 * MAX_RIBBON_POINTS + 7;
        let points: Vec<Vec3> = (0..n)
            .map(|i| Vec3::new(i as f32 * 1e-3, 0.0, 1.0))
            .collect();
        let mut out = Vec::new();
        let range = push_ribbon(&mut out, &points, &cam, [1.0; 4]);
        assert!(
            range.end as usize <= 2 * (MAX_RIBBON_POINTS + 1),
            "{range:?}"
        );
        let mid = |k: usize| (Vec3::from(out[k].position) + Vec3::from(out[k + 1].position)) / 2.0;
        assert!((mid(0) - points[0]).length() < 1e-5);
        assert!((mid(out.len() - 2) - points[n - 1]).length() < 1e-5);
    }

    #[test]
    fn hovering_in_place_gives_a_finite_ribbon() {
        let cam = camera();
        let points = vec![Vec3::new(1.0, 2.0, 1.0); 10];
        let mut out = Vec::new();
        let range = push_ribbon(&mut out, &points, &cam, [1.0; 4]);
        assert_eq!(range, 0..20);
        assert!(out.iter().all(|v| v.position.iter().all(|c| c.is_finite())));
        assert!(push_ribbon(&mut out, &points[..1], &cam, [1.0; 4]).is_empty());
    }
}
