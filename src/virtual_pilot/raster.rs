//! A small CPU rasteriser for the virtual pilot's webcam: the posed face mesh textured from
//! its photo (depth-tested, Lambert-lit), ray-traced eyeballs behind the
//! eye openings (sclera, the photo's iris with a darker limbus, a pupil, a specular glint),
//! then a webcam's blur and sensor noise. No GPU: it runs wherever the tests run, and is
//! deterministic for a given noise generator.

use super::blur::Blur;
use super::face::{Expression, FaceRig, IRIS_RADIUS_CM, PUPIL_RADIUS_CM, PosedFace};
use super::sensor::{Levels, NoisePlane, Sensor, row_offset};
use super::texture::{Inside, Texture};
use crate::gaze::RgbFrame;
use crate::rng::Rng;
use glam::{Vec2, Vec3, Vec3A};
use std::ops::BitAnd;

/// A pinhole webcam: image size and horizontal field of view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Webcam {
    /// Image width, px.
    pub width: u32,
    /// Image height, px.
    pub height: u32,
    /// Horizontal field of view, deg.
    pub hfov_deg: f32,
}

impl Default for Webcam {
    /// 640×480 at 60°, a common laptop webcam.
    fn default() -> Self {
        Self {
            width: 640,
            height: 480,
            hfov_deg: 60.0,
        }
    }
}

impl Webcam {
    /// Focal length, px.
    pub fn focal_px(&self) -> f32 {
        self.width as f32 / 2.0 / (self.hfov_deg.to_radians() / 2.0).tan()
    }

    /// Where a camera-frame point (m; x right, y down, z forward) lands in the image, px;
    /// `None` behind the camera.
    pub fn project(&self, p: Vec3) -> Option<Vec2> {
        if p.z <= 1e-3 {
            return None;
        }
        let f = self.focal_px();
        Some(Vec2::new(
            f * p.x / p.z + self.width as f32 / 2.0,
            f * p.y / p.z + self.height as f32 / 2.0,
        ))
    }
}

/// Light and sensor: what the room and the camera add.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Look {
    /// Direction towards the light, camera frame (normalised when used).
    pub light_dir: Vec3,
    /// Diffuse light strength (1 = the photo's own brightness when facing the light).
    pub light: f32,
    /// Ambient light strength.
    pub ambient: f32,
    /// Sensor noise, standard deviation in 8-bit levels.
    pub noise_sd: f32,
    /// Soften the image with a 3×3 box blur (a webcam's optics).
    pub blur: bool,
    /// The wall behind the pilot, sRGB.
    pub background: [u8; 3],
}

impl Default for Look {
    fn default() -> Self {
        Self {
            light_dir: Vec3::new(0.2, -0.3, -1.0),
            light: 0.75,
            ambient: 0.35,
            noise_sd: 2.0,
            blur: true,
            background: [92, 98, 110],
        }
    }
}

/// What a rendered frame shows, known exactly: for tests and for scoring the pipeline. In the
/// gaze pipeline's frame coordinates (`crate::gaze::crop`: pixel centres at whole numbers;
/// the renderer itself samples pixel `x` at `x + 0.5` of its projection).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truth {
    /// Where each iris's centre is in the image, px: right eye, left eye.
    pub iris_px: [Vec2; 2],
    /// Eye corners (outer, inner) in the image, px: right eye, left eye.
    pub corners_px: [[Vec2; 2]; 2],
    /// True when the whole face is inside the image.
    pub face_in_frame: bool,
}

/// Renders `e` of `rig` through `cam` under `look`; `noise` draws the sensor noise.
///
/// Only the face's box (its projected vertices and eyeballs, with a margin for the blur) is
/// drawn pixel by pixel, in 16-bit fixed point; the rest of the frame is the wall's gradient.
/// Each triangle is shaded where it is nearest so far, then the eyeballs where they show.
/// The frame is then written row by row: the box blurred, every value rounded to a level and
/// the sensor noise added in 8 bits.
pub fn render(
    rig: &FaceRig,
    e: &Expression,
    cam: &Webcam,
    look: &Look,
    noise: &mut Rng,
) -> (RgbFrame, Truth) {
    render_with(rig, e, cam, look, noise, &mut Sensor::default())
}

/// [`render`] with a [`Sensor`] kept from frame to frame (its noise scaled once per noise
/// strength, not once per frame): what a camera filming many frames uses. The frame is the
/// same as [`render`]'s for the same generator.
pub fn render_with(
    rig: &FaceRig,
    e: &Expression,
    cam: &Webcam,
    look: &Look,
    noise: &mut Rng,
    sensor: &mut Sensor,
) -> (RgbFrame, Truth) {
    let posed = rig.pose(e);
    let (w, h) = (cam.width as usize, cam.height as usize);
    let bg = Vec3A::from(look.background.map(|c| c as f32 / 255.0));
    let shade = |y: usize| 1.08 - 0.16 * y as f32 / h as f32;
    let light = look.light_dir.normalize_or(Vec3::NEG_Z);
    let screen: Vec<Option<Vec2>> = posed.vertices_m.iter().map(|&p| cam.project(p)).collect();
    let region = face_region(&posed, &screen, cam);
    sensor.scale_noise(look.noise_sd);
    // The sensor's buffers from the frame before, refilled: no allocation per frame.
    let Scratch {
        color,
        depth,
        inv_depth,
        blur_ring,
        blurred,
        row_levels,
        spare_frame,
    } = &mut sensor.scratch;
    let n = region.w * region.h;
    // Inverse depth, 1/m (0: nothing drawn), and the colour: the wall until a triangle
    // covers it. (Every colour is written here: the buffer is only sized, not cleared.)
    depth.clear();
    depth.resize(n, 0.0);
    color.resize(n * 3, 0);
    for (y, row) in (region.y0..).zip(color.chunks_exact_mut(region.w.max(1) * 3)) {
        fill_pixels(row, to_fixed(bg * shade(y)));
    }
    draw_skin(
        rig, &posed, &screen, &region, look, light, depth, color, inv_depth,
    );
    let (color, depth) = (&mut color[..n * 3], &mut depth[..n]);
    for (k, eye) in posed.eyes.iter().enumerate() {
        draw_eyeball(rig, k, eye, cam, &region, look, light, color, depth);
    }
    // A frame handed back with `Sensor::recycle` is written over (every byte of it), not
    // allocated and zeroed afresh.
    let mut data = std::mem::take(spare_frame);
    data.resize(w * h * 3, 0);
    let frame_offset = noise.next_u64() as usize;
    // The blur, row by row as the frame is written (only the face has edges to soften: the
    // wall is a smooth gradient).
    let mut blur = look
        .blur
        .then(|| Blur::new(&region, w, h, blur_ring, blurred));
    // (Each row of the region writes every value: sized, not cleared.)
    row_levels.resize(w * 3, 0);
    let plane = NoisePlane::new(&sensor.rises, &sensor.falls);
    for (y, out) in data.chunks_exact_mut(w * 3).enumerate() {
        // (Rounded as the region's wall is: no seam at its edge.)
        let wall = to_fixed(bg * shade(y)).map(fixed_to_level);
        let offset = row_offset(frame_offset, y);
        if region.w == 0 || !(region.y0..region.y0 + region.h).contains(&y) {
            plane.add(out, Levels::Wall(wall), offset);
            continue;
        }
        // The wall's levels, and the face's region over them (its blur box softened).
        fill_pixels(row_levels, wall);
        let src = &color[(y - region.y0) * region.w * 3..][..region.w * 3];
        let face = &mut row_levels[region.x0 * 3..][..region.w * 3];
        let put = |face: &mut [u8], from: usize, values: &[u16]| {
            let to = &mut face[(from - region.x0) * 3..][..values.len()];
            for (d, &v) in to.iter_mut().zip(values) {
                *d = fixed_to_level(v);
            }
        };
        match blur.as_mut().and_then(|b| b.row(y, color)) {
            Some((from, soft)) => {
                let after = from + soft.len() / 3;
                put(face, region.x0, &src[..(from - region.x0) * 3]);
                put(face, from, soft);
                put(face, after, &src[(after - region.x0) * 3..]);
            }
            None => put(face, region.x0, src),
        }
        plane.add(out, Levels::Row(row_levels), offset);
    }
    let frame = RgbFrame {
        width: cam.width,
        height: cam.height,
        data,
    };
    (frame, truth(&posed, &screen, cam))
}

/// Fills `row` (three values a pixel, from a pixel's first) with `pixel`, 16 pixels a copy.
fn fill_pixels<T: Copy>(row: &mut [T], pixel: [T; 3]) {
    let pattern: [T; 48] = std::array::from_fn(|i| pixel[i % 3]);
    let mut chunks = row.chunks_exact_mut(48);
    for c in &mut chunks {
        c.copy_from_slice(&pattern);
    }
    let tail = chunks.into_remainder();
    tail.copy_from_slice(&pattern[..tail.len()]);
}

/// The part of the image the face covers (with a margin for the blur), px: where the
/// rasteriser draws pixel by pixel. Colour and depth buffers are this size.
#[derive(Debug, Clone, Copy)]
pub(super) struct Region {
    pub(super) x0: usize,
    pub(super) y0: usize,
    pub(super) w: usize,
    pub(super) h: usize,
    /// The box the blur softens (the face's own box and 2 px), inside the region, image px.
    pub(super) blur_x: (usize, usize),
    pub(super) blur_y: (usize, usize),
}

impl Region {
    /// The buffer index of image pixel (x, y), which must be inside the region.
    pub(super) fn index(&self, x: usize, y: usize) -> usize {
        (y - self.y0) * self.w + (x - self.x0)
    }
}

/// The face's region: the box of its projected vertices and its eyeballs' discs, 2 px more for
/// the blur and one more for the blur's neighbours, clipped to the image.
fn face_region(posed: &PosedFace, screen: &[Option<Vec2>], cam: &Webcam) -> Region {
    let (mut lo, mut hi) = screen.iter().flatten().fold(
        (Vec2::splat(f32::MAX), Vec2::splat(f32::MIN)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    for eye in &posed.eyes {
        if let Some(c) = cam.project(eye.center_m) {
            let r = cam.focal_px() * eye.radius_m / eye.center_m.z + 2.0;
            lo = lo.min(c - Vec2::splat(r));
            hi = hi.max(c + Vec2::splat(r));
        }
    }
    let (w, h) = (cam.width as usize, cam.height as usize);
    let clip = |v: f32, n: usize| {
        if v.is_nan() {
            0
        } else {
            (v.max(0.0) as usize).min(n.saturating_sub(1))
        }
    };
    if lo.x > hi.x || lo.y > hi.y || w == 0 || h == 0 {
        return Region {
            x0: 0,
            y0: 0,
            w: 0,
            h: 0,
            blur_x: (1, 0),
            blur_y: (1, 0),
        };
    }
    let blur_x = (clip(lo.x - 2.0, w), clip(hi.x + 2.0, w));
    let blur_y = (clip(lo.y - 2.0, h), clip(hi.y + 2.0, h));
    let (x0, x1) = (blur_x.0.saturating_sub(1), (blur_x.1 + 1).min(w - 1));
    let (y0, y1) = (blur_y.0.saturating_sub(1), (blur_y.1 + 1).min(h - 1));
    Region {
        x0,
        y0,
        w: x1 + 1 - x0,
        h: y1 + 1 - y0,
        blur_x,
        blur_y,
    }
}

/// How one triangle's pixels are coloured: the photo under its light.
struct Paint<'a> {
    texture: &'a Texture,
    /// Ambient plus diffuse light on the triangle.
    lit: f32,
    /// The photo's texels when the whole triangle reads it inside its edges (no clamping).
    inside: Option<Inside<'a>>,
}

/// The rasteriser's working buffers, refilled by every frame.
#[derive(Debug, Clone, Default)]
pub(super) struct Scratch {
    /// Linear colour over the face's region, three [`Fixed`] values a pixel.
    color: Vec<Fixed>,
    /// Inverse depth over the face's region, 1/m (0: nothing drawn).
    depth: Vec<f32>,
    /// Each posed vertex's inverse depth, 1/m.
    inv_depth: Vec<f32>,
    /// The blur's horizontal means of three rows.
    blur_ring: Vec<Fixed>,
    /// One blurred row.
    blurred: Vec<Fixed>,
    /// One image row in whole levels, before the noise.
    row_levels: Vec<u8>,
    /// A frame's pixels handed back to be filmed over (empty: none).
    pub(super) spare_frame: Vec<u8>,
}

/// Where the irises and corners are; `screen` is the posed vertices already projected.
fn truth(posed: &PosedFace, screen: &[Option<Vec2>], cam: &Webcam) -> Truth {
    use super::face::EYE_CORNERS;
    let px = |p: Vec3| {
        cam.project(p)
            .map_or(Vec2::splat(-1.0), |q| q - Vec2::splat(0.5))
    };
    let inside =
        |q: Vec2| q.x >= 0.0 && q.y >= 0.0 && q.x < cam.width as f32 && q.y < cam.height as f32;
    Truth {
        iris_px: posed.eyes.map(|e| px(e.iris_center_m())),
        corners_px: EYE_CORNERS.map(|c| c.map(|i| px(posed.vertices_m[i]))),
        face_in_frame: screen.iter().all(|p| p.is_some_and(inside)),
    }
}

/// Draws the face mesh's triangles into `region`'s `depth` and `color` (which hold the wall
/// and no depth), each shaded where it is nearest so far: few pixels are drawn twice, the face
/// hides little of itself. `screen` is the posed vertices projected; `inv_depth` a buffer for
/// their inverse depths.
#[allow(clippy::too_many_arguments)]
fn draw_skin(
    rig: &FaceRig,
    posed: &PosedFace,
    screen: &[Option<Vec2>],
    region: &Region,
    look: &Look,
    light: Vec3,
    depth: &mut [f32],
    color: &mut [Fixed],
    inv_depth: &mut Vec<f32>,
) {
    inv_depth.clear();
    inv_depth.extend(posed.vertices_m.iter().map(|p| 1.0 / p.z));
    for t in &rig.mesh.triangles {
        let [a, b, c] = t.map(|i| i as usize);
        let (Some(sa), Some(sb), Some(sc)) = (screen[a], screen[b], screen[c]) else {
            continue;
        };
        let p = [a, b, c].map(|i| posed.vertices_m[i]);
        let tex = [a, b, c].map(|i| rig.identity.vertex_px[i]);
        let mut normal = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
        if normal.dot(p[0]) > 0.0 {
            normal = -normal; // light the side the camera sees
        }
        let paint = Paint {
            texture: &rig.texture,
            lit: look.ambient + look.light * normal.dot(light).max(0.0),
            // Every point of the triangle lies between its corners: no clamping needed there.
            inside: rig
                .texture
                .inside()
                .filter(|_| tex.iter().all(|&t| rig.texture.holds(t))),
        };
        let iz = [a, b, c].map(|i| inv_depth[i]);
        fill_triangle([sa, sb, sc], iz, tex, region, depth, color, &paint);
    }
}

/// Rasterises one screen triangle into `region`: where it is nearer than what `depth` holds
/// (inverse camera depth, 1/m: larger is nearer, 0 is empty), writes its inverse depth there
/// and its colour into `color` (three values a pixel). `iz` is its corners' inverse depth, 1/m; `tex` their photo
/// points, px.
///
/// Barycentrics, inverse depth and texture point are affine in the image. Inverse depth is
/// exact that way; the texture point is not perspective-corrected: across one face-mesh
/// triangle (≈ 1 cm, its depth varying by well under 1 % at 35–70 cm) that errs by a
/// hundredth of a texel.
fn fill_triangle(
    s: [Vec2; 3],
    iz: [f32; 3],
    tex: [Vec2; 3],
    region: &Region,
    depth: &mut [f32],
    color: &mut [Fixed],
    paint: &Paint,
) {
    let area = (s[1] - s[0]).perp_dot(s[2] - s[0]);
    if area.abs() < 1e-6 || region.w == 0 {
        return;
    }
    // The box of pixels the triangle can reach, clipped to the region (truncation is floor
    // for values ≥ 0; the spans below decide each row).
    let (s_lo, s_hi) = (s[0].min(s[1]).min(s[2]), s[0].max(s[1]).max(s[2]));
    let (rx1, ry1) = (
        (region.x0 + region.w - 1) as i32,
        (region.y0 + region.h - 1) as i32,
    );
    let (x0, y0) = (
        s_lo.x.max(region.x0 as f32) as i32,
        s_lo.y.max(region.y0 as f32) as i32,
    );
    let (x1, y1) = ((s_hi.x as i32).min(rx1), (s_hi.y as i32).min(ry1));
    if x0 > x1 || y0 > y1 || s_hi.x < 0.0 || s_hi.y < 0.0 {
        return;
    }
    // Barycentric k at q is (s[k+1] − q) ⊥ (s[k+2] − q) / area: its steps along x and y are
    // constant, (s[k+1].y − s[k+2].y) / area and (s[k+2].x − s[k+1].x) / area.
    let inv_area = 1.0 / area;
    let q0 = Vec2::new(x0 as f32 + 0.5, y0 as f32 + 0.5);
    let edge = |k: usize| (s[(k + 1) % 3] - q0).perp_dot(s[(k + 2) % 3] - q0) * inv_area;
    let (e0, e1) = (edge(0), edge(1));
    let b_0k = Vec3A::new(e0, e1, 1.0 - e0 - e1);
    let dxk = Vec3A::new(s[1].y - s[2].y, s[2].y - s[0].y, s[0].y - s[1].y) * inv_area;
    let dyk = Vec3A::new(s[2].x - s[1].x, s[0].x - s[2].x, s[1].x - s[0].x) * inv_area;
    let izk = Vec3A::from(iz);
    let (w_0, dwx, dwy) = (b_0k.dot(izk), dxk.dot(izk), dyk.dot(izk));
    let along = |b: Vec3A| tex[0] * b.x + tex[1] * b.y + tex[2] * b.z;
    let (uv_0, duvx, duvy) = (along(b_0k), along(dxk), along(dyk));
    let last = (x1 - x0) as f32;
    // Where along row r (from y0) edge k crosses zero, in pixels from x0, is affine in r:
    // −(b_k + dy_k·r)/dx_k. An edge rising along the row (dx > 0) bounds the span on the left,
    // a falling one on the right; the other bound of each is ±∞. An edge level along the row
    // bounds neither: its sign holds for the whole row, checked once per row.
    let (cross_a, cross_b) = (-b_0k / dxk, -dyk / dxk);
    let rising = dxk.cmpgt(Vec3A::ZERO);
    let falling = dxk.cmplt(Vec3A::ZERO);
    let level = !(rising | falling);
    let (lo_a, lo_b) = (
        Vec3A::select(rising, cross_a, Vec3A::NEG_INFINITY),
        Vec3A::select(rising, cross_b, Vec3A::ZERO),
    );
    let (hi_a, hi_b) = (
        Vec3A::select(falling, cross_a, Vec3A::INFINITY),
        Vec3A::select(falling, cross_b, Vec3A::ZERO),
    );
    // Rows whose pixel centres lie within the triangle's height (and SPAN_SLACK_PX).
    let first_row = (s_lo.y - 0.5 - SPAN_SLACK_PX - y0 as f32).max(0.0);
    let first_row = first_row as i32 + i32::from((first_row as i32 as f32) < first_row);
    let last_row = ((s_hi.y - 0.5 + SPAN_SLACK_PX).min(y1 as f32) - y0 as f32) as i32;
    for row in first_row.max(0)..=last_row.min(y1 - y0) {
        let y = y0 + row;
        let r = row as f32;
        if level.any() && (b_0k + dyk * r).cmplt(Vec3A::ZERO).bitand(level).any() {
            continue;
        }
        // The span of this row inside all three edges (each b + d·t ≥ 0), SPAN_SLACK_PX wider
        // each side, so that a pixel centre on an edge two triangles share is drawn by both
        // (the depth test picks one) and never by neither.
        let t_lo = ((lo_a + lo_b * r).max_element() - SPAN_SLACK_PX).max(0.0);
        let t_hi = ((hi_a + hi_b * r).min_element() + SPAN_SLACK_PX).min(last);
        if t_lo.partial_cmp(&t_hi).is_none_or(|o| o.is_gt()) {
            continue; // empty, or NaN
        }
        // Both are in 0..=last here: the first whole pixel at or after t_lo, the last at or
        // before t_hi, by truncation.
        let (from, to) = (t_lo as i32, t_hi as i32);
        let from = from + i32::from((from as f32) < t_lo);
        if from > to {
            continue;
        }
        let (fx, ry) = (from as f32, r);
        let w_from = w_0 + dwy * ry + dwx * fx;
        let uv_from = uv_0 + duvy * ry + duvx * fx;
        let base = region.index(x0 as usize, y as usize);
        let span = base + from as usize..=base + to as usize;
        let depth = &mut depth[span.clone()];
        let color = color[span.start() * 3..=span.end() * 3 + 2].chunks_exact_mut(3);
        // Each pixel's inverse depth from the span's start (no chain of sums from pixel to
        // pixel), its photo point stepped along.
        if let Some(texels) = paint.inside {
            let mut at = paint.texture.fixed_point(uv_from, duvx);
            for (k, (d, c)) in depth.iter_mut().zip(color).enumerate() {
                let w = w_from + dwx * k as f32;
                if w > *d {
                    *d = w;
                    c.copy_from_slice(&to_fixed(texels.fetch(at, paint.lit)));
                }
                at.step();
            }
        } else {
            for (k, (d, c)) in depth.iter_mut().zip(color).enumerate() {
                let w = w_from + dwx * k as f32;
                if w > *d {
                    *d = w;
                    let photo = paint.texture.sample(uv_from + duvx * k as f32) * paint.lit;
                    c.copy_from_slice(&to_fixed(photo));
                }
            }
        }
    }
}

/// The region's colours: 1/[`FIXED_PER_LEVEL`] of an 8-bit level, up to twice white (a glint),
/// so that a sum of three fits 16 bits.
pub(super) type Fixed = u16;
/// [`Fixed`] units per 8-bit level.
const FIXED_PER_LEVEL: f32 = 32.0;

/// A linear colour (1 = white) in [`Fixed`] units, rounded half to even, clamped to 0..=2
/// (NaN to 0).
#[inline]
fn to_fixed(c: Vec3A) -> [Fixed; 3] {
    let most = Vec3A::splat(2.0 * 255.0 * FIXED_PER_LEVEL);
    let v = (c * (255.0 * FIXED_PER_LEVEL)).clamp(Vec3A::ZERO, most);
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{__m128, _mm_cvtps_epi32, _mm_cvtsi128_si64, _mm_packs_epi32};
        // SAFETY: SSE2, all these need, is part of every x86-64 CPU (the target's baseline);
        // they only convert values in registers. All four lanes round (in the default
        // rounding mode, half to even) and pack into 16 bits at once; they are in 0..=16320.
        let packed = unsafe {
            let levels = _mm_cvtps_epi32(__m128::from(v));
            _mm_cvtsi128_si64(_mm_packs_epi32(levels, levels))
        } as u64;
        [
            packed as Fixed,
            (packed >> 16) as Fixed,
            (packed >> 32) as Fixed,
        ]
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        // 1.5·2²³ added to a value below 2²² leaves it rounded (half to even) to an integer
        // in the low bits of the mantissa.
        let v = v + Vec3A::splat(12_582_912.0);
        let [r, g, b] = v.to_array().map(|v| v.to_bits() as Fixed);
        [r, g, b]
    }
}

/// A [`Fixed`] value rounded to an 8-bit level.
#[inline]
fn fixed_to_level(v: Fixed) -> u8 {
    ((v + 16) >> 5).min(255) as u8
}

/// How far past an edge's computed crossing a row's span reaches, px: far more than the
/// rounding of the crossing (≈ 10⁻⁴ px), far less than a pixel.
const SPAN_SLACK_PX: f32 = 1e-3;

/// Ray-traces eyeball `k` where it is in front of what was drawn.
#[allow(clippy::too_many_arguments)]
fn draw_eyeball(
    rig: &FaceRig,
    k: usize,
    eye: &super::face::Eyeball,
    cam: &Webcam,
    region: &Region,
    look: &Look,
    light: Vec3,
    color: &mut [Fixed],
    depth: &mut [f32],
) {
    let Some(c_px) = cam.project(eye.center_m) else {
        return;
    };
    let f = cam.focal_px();
    let r_px = f * eye.radius_m / eye.center_m.z + 2.0;
    let (cx, cy) = (cam.width as f32 / 2.0, cam.height as f32 / 2.0);
    if region.w == 0 {
        return;
    }
    let (rx1, ry1) = (
        (region.x0 + region.w - 1) as i32,
        (region.y0 + region.h - 1) as i32,
    );
    let iris_angle = (IRIS_RADIUS_CM / (eye.radius_m * 100.0)).asin();
    let pupil_angle = (PUPIL_RADIUS_CM / (eye.radius_m * 100.0)).asin();
    let (cos_iris, cos_pupil) = (iris_angle.cos(), pupil_angle.cos());
    // The image's right on the iris (up × gaze): the photo's iris is drawn unmirrored.
    let right = eye.up.cross(eye.gaze);
    let id = &rig.identity;
    let iris_radius_px = rig.iris_radius_px();
    for y in ((c_px.y - r_px) as i32).max(region.y0 as i32)..=((c_px.y + r_px) as i32).min(ry1) {
        for x in ((c_px.x - r_px) as i32).max(region.x0 as i32)..=((c_px.x + r_px) as i32).min(rx1)
        {
            let d =
                Vec3::new((x as f32 + 0.5 - cx) / f, (y as f32 + 0.5 - cy) / f, 1.0).normalize();
            let b = d.dot(eye.center_m);
            let disc = b * b - (eye.center_m.length_squared() - eye.radius_m * eye.radius_m);
            if disc < 0.0 {
                continue;
            }
            let p = d * (b - disc.sqrt());
            let i = region.index(x as usize, y as usize);
            if 1.0 / p.z <= depth[i] {
                continue;
            }
            depth[i] = 1.0 / p.z;
            let n = (p - eye.center_m) / eye.radius_m;
            // Inside the iris, how far round from the gaze (the angle itself only there:
            // most of the ball is sclera).
            let cos_angle = n.dot(eye.gaze);
            let albedo = if cos_angle > cos_pupil {
                Vec3A::splat(0.03)
            } else if cos_angle > cos_iris {
                let frac = cos_angle.clamp(-1.0, 1.0).acos() / iris_angle;
                let az = n.dot(eye.up).atan2(n.dot(right));
                let uv = id.iris_px[k] + Vec2::new(az.cos(), -az.sin()) * frac * iris_radius_px;
                let limbus = if frac > 0.8 {
                    1.0 - 2.5 * (frac - 0.8)
                } else {
                    1.0
                };
                rig.texture.sample(uv) * limbus.max(0.35)
            } else {
                Vec3A::new(0.86, 0.82, 0.78)
            };
            let lit = look.ambient + look.light * n.dot(light).max(0.0);
            let reflected = d - 2.0 * d.dot(n) * n;
            // The glint: 0.85¹²⁰ is 3·10⁻⁹, far below a level, so a power only near it.
            let towards = reflected.dot(light);
            let glint = if towards > 0.85 {
                towards.powf(120.0) * 1.5 * look.light
            } else {
                0.0
            };
            color[i * 3..][..3].copy_from_slice(&to_fixed(albedo * lit + Vec3A::splat(glint)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rig() -> FaceRig {
        FaceRig::astronaut().unwrap()
    }

    #[test]
    fn a_kept_sensor_renders_the_frame_a_fresh_one_does() {
        let (rig, cam, look) = (rig(), Webcam::default(), Look::default());
        let e = Expression::default();
        let mut sensor = Sensor::default();
        // The sensor is scaled for another strength first: it must rescale, not reuse.
        let weak = Look {
            noise_sd: 0.5,
            ..look
        };
        // A nearer, turned face first: its buffers are larger and laid out otherwise.
        let near = Expression {
            distance_m: 0.35,
            head_yaw_deg: 8.0,
            ..Default::default()
        };
        let (old, _) = render_with(&rig, &near, &cam, &weak, &mut Rng::new(9), &mut sensor);
        // And the frame before is handed back: its pixels must all be written over.
        sensor.recycle(old);
        let (kept, _) = render_with(&rig, &e, &cam, &look, &mut Rng::new(4), &mut sensor);
        let (fresh, _) = render(&rig, &e, &cam, &look, &mut Rng::new(4));
        assert_eq!(kept.data, fresh.data);
    }

    #[test]
    fn the_wall_gets_unbiased_noise_of_the_asked_strength_and_fresh_each_frame() {
        let (rig, cam) = (rig(), Webcam::default());
        let e = Expression::default();
        let quiet = Look {
            noise_sd: 0.0,
            ..Look::default()
        };
        let noisy = Look {
            noise_sd: 3.0,
            ..quiet
        };
        let mut rng = Rng::new(2);
        let mut sensor = Sensor::default();
        let (clean, _) = render_with(&rig, &e, &cam, &quiet, &mut rng, &mut sensor);
        let (a, _) = render_with(&rig, &e, &cam, &noisy, &mut rng, &mut sensor);
        let (b, _) = render_with(&rig, &e, &cam, &noisy, &mut rng, &mut sensor);
        // The top 40 rows are wall only.
        let n = 40 * 640 * 3;
        let diff: Vec<f64> = (0..n)
            .map(|i| f64::from(a.data[i]) - f64::from(clean.data[i]))
            .collect();
        let mean = diff.iter().sum::<f64>() / n as f64;
        let sd = (diff.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        assert!(mean.abs() < 0.05, "noise mean {mean}");
        // Rounding to levels adds 1/12 of a level² to the 9 asked.
        assert!(
            (sd - (9.0f64 + 1.0 / 12.0).sqrt()).abs() < 0.1,
            "noise sd {sd}"
        );
        let same = (0..n).filter(|&i| a.data[i] == b.data[i]).count();
        assert!(
            same < n / 4,
            "{same} of {n} values repeat from one frame to the next"
        );
        // Neighbouring values are not correlated.
        let corr = (0..n - 3).map(|i| diff[i] * diff[i + 3]).sum::<f64>() / (n as f64 * sd * sd);
        assert!(corr.abs() < 0.03, "neighbour correlation {corr}");
    }

    #[test]
    fn the_skin_has_no_cracks_between_its_triangles() {
        // A pixel no triangle claims, all four of whose neighbours one does, would be a crack
        // along an edge two triangles share (the wall showing through the skin).
        let (rig, cam, look) = (rig(), Webcam::default(), Look::default());
        let mut holes = 0;
        for e in [
            Expression::default(),
            Expression {
                head_yaw_deg: 9.0,
                head_pitch_deg: -6.0,
                distance_m: 0.35,
                ..Default::default()
            },
            Expression {
                head_roll_deg: 7.0,
                distance_m: 0.7,
                ..Default::default()
            },
        ] {
            // The skin alone (the eyeballs behind its eye openings left out).
            let posed = rig.pose(&e);
            let screen: Vec<Option<Vec2>> =
                posed.vertices_m.iter().map(|&p| cam.project(p)).collect();
            let region = face_region(&posed, &screen, &cam);
            let (w, n) = (region.w, region.w * region.h);
            let (mut depth, mut color) = (vec![0.0; n], vec![0; n * 3]);
            let light = look.light_dir.normalize();
            draw_skin(
                &rig,
                &posed,
                &screen,
                &region,
                &look,
                light,
                &mut depth,
                &mut color,
                &mut Vec::new(),
            );
            // (Depth 0: nothing drawn there.)
            let none = |i: usize| depth[i] == 0.0;
            let claimed = depth.iter().filter(|&&d| d != 0.0).count();
            assert!(claimed > 5000, "{claimed} pixels drawn");
            for i in w + 1..depth.len() - w - 1 {
                if none(i) && !none(i - 1) && !none(i + 1) && !none(i - w) && !none(i + w) {
                    holes += 1;
                }
            }
        }
        assert_eq!(holes, 0, "{holes} pixels of wall inside the skin");
    }

    #[test]
    fn only_the_face_region_is_shaded_and_it_holds_the_whole_face() {
        let (rig, cam) = (rig(), Webcam::default());
        for e in [
            Expression::default(),
            Expression {
                head_yaw_deg: 10.0,
                distance_m: 0.35,
                ..Default::default()
            },
        ] {
            let posed = rig.pose(&e);
            let screen: Vec<Option<Vec2>> =
                posed.vertices_m.iter().map(|&p| cam.project(p)).collect();
            let r = face_region(&posed, &screen, &cam);
            for p in screen.iter().flatten() {
                assert!(p.x >= r.blur_x.0 as f32 && p.x <= r.blur_x.1 as f32 + 1.0);
                assert!(p.y >= r.blur_y.0 as f32 && p.y <= r.blur_y.1 as f32 + 1.0);
            }
            assert!(r.x0 < r.blur_x.0 && r.blur_x.1 + 1 < r.x0 + r.w);
            assert!(r.w * r.h < 640 * 480 / 3, "{}×{}", r.w, r.h);
        }
    }
}
