//! A small CPU rasteriser for the virtual pilot's webcam: the posed face mesh textured from
//! its photo (depth-tested, Lambert-lit), ray-traced eyeballs behind the
//! eye openings (sclera, the photo's iris with a darker limbus, a pupil, a specular glint),
//! then a webcam's blur and sensor noise. No GPU: it runs wherever the tests run, and is
//! deterministic for a given noise generator.

use super::face::{Expression, FaceRig, IRIS_RADIUS_CM, PUPIL_RADIUS_CM, PosedFace};
use super::sensor::{NoisePlane, Sensor, row_offset};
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

/// What a rendered frame shows, known exactly: for tests and for scoring the pipeline.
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
/// shaded in floating point; the rest of the frame is the wall's gradient. The triangles are
/// rasterised first into depth and triangle ids only; each pixel of the box is then shaded
/// once, run by run of pixels that show the same triangle. Every value then gets the sensor
/// noise and is rounded to 8 bits in one pass, row by row.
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
        ids,
        skins,
        blur_rows,
        row_base,
        spare_frame,
    } = &mut sensor.scratch;
    let n = region.w * region.h;
    // Inverse depth, 1/m (0: nothing drawn), and which triangle is nearest at each pixel.
    depth.clear();
    depth.resize(n, 0.0);
    ids.clear();
    ids.resize(n, NO_TRIANGLE);
    skins.clear();
    // First where each triangle is nearest (depth and id only), ...
    for t in &rig.mesh.triangles {
        let [a, b, c] = t.map(|i| i as usize);
        let (Some(sa), Some(sb), Some(sc)) = (screen[a], screen[b], screen[c]) else {
            continue;
        };
        let p = [a, b, c].map(|i| posed.vertices_m[i]);
        let tex = [a, b, c].map(|i| rig.identity.vertex_px[i]);
        // Ids are u16 with one kept for none: `FaceMesh::from_obj` refuses larger meshes.
        if skins.len() >= usize::from(NO_TRIANGLE) {
            break;
        }
        let id = skins.len() as u16;
        let Some(map) = fill_triangle(
            [sa, sb, sc],
            [p[0].z, p[1].z, p[2].z],
            tex,
            &region,
            depth,
            ids,
            id,
        ) else {
            continue;
        };
        let mut normal = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
        if normal.dot(p[0]) > 0.0 {
            normal = -normal; // light the side the camera sees
        }
        skins.push(Skin {
            map,
            lit: look.ambient + look.light * normal.dot(light).max(0.0),
            // Every point of the triangle lies between its corners: no clamping needed there.
            inside: tex.iter().all(|&t| rig.texture.holds(t)),
        });
    }
    // ... then each pixel shaded once, row by row: the photo where a triangle is, the wall
    // elsewhere.
    // (Every value is written below: the buffer is only sized, not cleared.)
    color.resize(n, Vec3A::ZERO);
    let rows = ids
        .chunks_exact(region.w.max(1))
        .zip(color.chunks_exact_mut(region.w.max(1)));
    for (y, (ids, out)) in (region.y0..).zip(rows) {
        // Run by run of pixels that show the same triangle (or the wall).
        let mut x = 0;
        while let Some(&id) = ids.get(x) {
            let run = ids[x..].iter().take_while(|&&i| i == id).count();
            let out = &mut out[x..x + run];
            let at = |k: usize| (region.x0 + x + k) as f32;
            match skins.get(usize::from(id)) {
                None => out.fill(bg * shade(y)),
                Some(skin) if skin.inside => {
                    let start = skin.map.at(at(0), y as f32);
                    rig.texture
                        .shade_run_inside(start, skin.map.per_x, skin.lit, out);
                }
                Some(skin) => {
                    for (k, c) in out.iter_mut().enumerate() {
                        *c = rig.texture.sample(skin.map.at(at(k), y as f32)) * skin.lit;
                    }
                }
            }
            x += run;
        }
    }
    let (color, depth) = (&mut color[..], &mut depth[..]);
    for (k, eye) in posed.eyes.iter().enumerate() {
        draw_eyeball(rig, k, eye, cam, &region, look, light, color, depth);
    }
    if look.blur {
        // Only the face has edges to soften: the wall is a smooth gradient.
        box_blur(color, blur_rows, &region, w, h);
    }
    // A frame handed back with `Sensor::recycle` is written over (every byte of it), not
    // allocated and zeroed afresh.
    let mut data = std::mem::take(spare_frame);
    data.resize(w * h * 3, 0);
    let frame_offset = noise.next_u64() as usize;
    // Values in fixed point, 1/64 of a level, so that adding a row's noise and rounding are
    // integer steps over 8 values at a time.
    // Clamped, then rounded by truncating from a positive offset (no libm call per value).
    let fixed = |v: f32| ((v * 255.0 * 64.0).clamp(-4096.0, 20000.0) + 4096.5) as i32 as i16 - 4096;
    // Rounded to the nearest level, clamped to 8 bits.
    let level = |b: i16, n: i16| (b.saturating_add(n).saturating_add(32) >> 6).clamp(0, 255) as u8;
    // (Each row of the region writes every value: sized, not cleared.)
    row_base.resize(w * 3, 0);
    let plane = NoisePlane(&sensor.plane);
    for (y, out) in data.chunks_exact_mut(w * 3).enumerate() {
        let wall = (bg * shade(y)).to_array().map(fixed);
        // The wall, 8 pixels at a time.
        let pattern: [i16; 24] = std::array::from_fn(|i| wall[i % 3]);
        let offset = row_offset(frame_offset, y);
        let noise = plane.row(offset, w * 3);
        let in_region = (region.y0..region.y0 + region.h).contains(&y);
        if let (Some(noise), false) = (noise, in_region) {
            // A row of wall only: its three values and the noise, no row to build.
            let (mut o, mut n) = (out.chunks_exact_mut(24), noise.chunks_exact(24));
            for (o, n) in (&mut o).zip(&mut n) {
                for j in 0..24 {
                    o[j] = level(pattern[j], n[j]);
                }
            }
            let tail = o.into_remainder().iter_mut().zip(n.remainder());
            for (j, (o, &n)) in tail.enumerate() {
                *o = level(pattern[j], n);
            }
            continue;
        }
        let mut chunks = row_base.chunks_exact_mut(24);
        for c in &mut chunks {
            c.copy_from_slice(&pattern);
        }
        for (i, v) in chunks.into_remainder().iter_mut().enumerate() {
            *v = wall[i % 3];
        }
        if in_region {
            // The face's region over the wall.
            let src = &color[(y - region.y0) * region.w..][..region.w];
            let span = &mut row_base[region.x0 * 3..][..region.w * 3];
            // As `fixed`, four lanes at once: 1.5·2²³ added to a clamped value leaves it
            // rounded to an integer in the low bits of the mantissa.
            let (lo, hi) = (Vec3A::splat(-4096.0), Vec3A::splat(20000.0));
            for (d, c) in span.chunks_exact_mut(3).zip(src) {
                let q = (*c * (255.0 * 64.0)).clamp(lo, hi) + Vec3A::splat(12_582_912.0);
                d.copy_from_slice(&q.to_array().map(|v| v.to_bits() as i16));
            }
        }
        if let Some(noise) = noise {
            for ((o, &b), &n) in out.iter_mut().zip(row_base.iter()).zip(noise) {
                *o = level(b, n);
            }
        } else {
            // A row wider than the plane (never a webcam) reads it round.
            let noise = plane.0.iter().cycle().skip(offset % plane.0.len());
            for ((o, &b), &n) in out.iter_mut().zip(row_base.iter()).zip(noise) {
                *o = level(b, n);
            }
        }
    }
    let frame = RgbFrame {
        width: cam.width,
        height: cam.height,
        data,
    };
    (frame, truth(&posed, &screen, cam))
}

/// The part of the image the face covers (with a margin for the blur), px: where the
/// rasteriser shades in floating point. Colour and depth buffers are this size.
#[derive(Debug, Clone, Copy)]
struct Region {
    x0: usize,
    y0: usize,
    w: usize,
    h: usize,
    /// The box the blur softens (the face's own box and 2 px), inside the region, image px.
    blur_x: (usize, usize),
    blur_y: (usize, usize),
}

impl Region {
    /// The buffer index of image pixel (x, y), which must be inside the region.
    fn index(&self, x: usize, y: usize) -> usize {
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

/// How one drawn triangle is shaded: where its pixels read the photo, and its light.
#[derive(Debug, Clone, Copy)]
struct Skin {
    map: TexMap,
    /// Ambient plus diffuse light on the triangle.
    lit: f32,
    /// True when the whole triangle reads the photo inside its edges (no clamping).
    inside: bool,
}

/// The id of no triangle, in [`Scratch::ids`].
const NO_TRIANGLE: u16 = u16::MAX;

/// An affine map from image pixels to photo points: the photo point at pixel (x, y)'s centre
/// is `at_origin + per_x·x + per_y·y` (the centre's +0.5 folded into `at_origin`).
#[derive(Debug, Clone, Copy)]
struct TexMap {
    at_origin: Vec2,
    per_x: Vec2,
    per_y: Vec2,
}

impl TexMap {
    /// The photo point at pixel (x, y) (its index, not its centre), px.
    fn at(&self, x: f32, y: f32) -> Vec2 {
        self.at_origin + self.per_x * x + self.per_y * y
    }
}

/// The rasteriser's working buffers, refilled by every frame.
#[derive(Debug, Clone, Default)]
pub(super) struct Scratch {
    /// Linear colour over the face's region.
    color: Vec<Vec3A>,
    /// Inverse depth over the face's region, 1/m.
    depth: Vec<f32>,
    /// Which of `skins` is nearest at each pixel of the region ([`NO_TRIANGLE`]: none).
    ids: Vec<u16>,
    /// How to shade each triangle drawn this frame.
    skins: Vec<Skin>,
    /// The blur's horizontal means.
    blur_rows: Vec<Vec3A>,
    /// One image row in fixed point, before the noise.
    row_base: Vec<i16>,
    /// A frame's pixels handed back to be filmed over (empty: none).
    pub(super) spare_frame: Vec<u8>,
}

/// Where the irises and corners are; `screen` is the posed vertices already projected.
fn truth(posed: &PosedFace, screen: &[Option<Vec2>], cam: &Webcam) -> Truth {
    use super::face::EYE_CORNERS;
    let px = |p: Vec3| cam.project(p).unwrap_or(Vec2::splat(-1.0));
    let inside =
        |q: Vec2| q.x >= 0.0 && q.y >= 0.0 && q.x < cam.width as f32 && q.y < cam.height as f32;
    Truth {
        iris_px: posed.eyes.map(|e| px(e.iris_center_m())),
        corners_px: EYE_CORNERS.map(|c| c.map(|i| px(posed.vertices_m[i]))),
        face_in_frame: screen.iter().all(|p| p.is_some_and(inside)),
    }
}

/// Rasterises one screen triangle into `region`: where it is nearer than what `depth` holds
/// (inverse camera depth, 1/m: larger is nearer, 0 is empty), writes its inverse depth there
/// and `id` into `ids`. Returns where its pixels read the photo (`tex`, the corners' photo
/// points), or `None` when it covers no pixel of the region's rows and columns.
///
/// Barycentrics, inverse depth and texture point are affine in the image. Inverse depth is
/// exact that way; the texture point is not perspective-corrected: across one face-mesh
/// triangle (≈ 1 cm, its depth varying by well under 1 % at 35–70 cm) that errs by a
/// hundredth of a texel.
fn fill_triangle(
    s: [Vec2; 3],
    z: [f32; 3],
    tex: [Vec2; 3],
    region: &Region,
    depth: &mut [f32],
    ids: &mut [u16],
    id: u16,
) -> Option<TexMap> {
    let area = (s[1] - s[0]).perp_dot(s[2] - s[0]);
    if area.abs() < 1e-6 || region.w == 0 {
        return None;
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
        return None;
    }
    // Barycentric k at q is (s[k+1] − q) ⊥ (s[k+2] − q) / area.
    let edge = |k: usize, q: Vec2| (s[(k + 1) % 3] - q).perp_dot(s[(k + 2) % 3] - q) / area;
    let q0 = Vec2::new(x0 as f32 + 0.5, y0 as f32 + 0.5);
    let at = |q: Vec2| {
        let b = [edge(0, q), edge(1, q)];
        let b2 = 1.0 - b[0] - b[1];
        let inv_z = b[0] / z[0] + b[1] / z[1] + b2 / z[2];
        let uv = tex[0] * b[0] + tex[1] * b[1] + tex[2] * b2;
        (b, inv_z, uv)
    };
    let (b_0, w_0, uv_0) = at(q0);
    let (bx, wx, uvx) = at(q0 + Vec2::X);
    let (by, wy, uvy) = at(q0 + Vec2::Y);
    let (dx0, dx1, dwx, duvx) = (bx[0] - b_0[0], bx[1] - b_0[1], wx - w_0, uvx - uv_0);
    let (dy0, dy1, dwy, duvy) = (by[0] - b_0[0], by[1] - b_0[1], wy - w_0, uvy - uv_0);
    let dx2 = -(dx0 + dx1);
    let last = (x1 - x0) as f32;
    // Where along row r (from y0) edge k crosses zero, in pixels from x0, is affine in r:
    // −(b_k + dy_k·r)/dx_k. An edge rising along the row (dx > 0) bounds the span on the left,
    // a falling one on the right; the other bound of each is ±∞. An edge level along the row
    // bounds neither: its sign holds for the whole row, checked once per row.
    let (b_0k, dxk, dyk) = (
        Vec3A::new(b_0[0], b_0[1], 1.0 - b_0[0] - b_0[1]),
        Vec3A::new(dx0, dx1, dx2),
        Vec3A::new(dy0, dy1, -(dy0 + dy1)),
    );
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
        let mut w = w_0 + dwy * r + dwx * from as f32;
        let base = region.index(x0 as usize, y as usize);
        let span = base + from as usize..=base + to as usize;
        for (d, i) in depth[span.clone()].iter_mut().zip(&mut ids[span]) {
            if w > *d {
                *d = w;
                *i = id;
            }
            w += dwx;
        }
    }
    Some(TexMap {
        at_origin: uv_0 - duvx * (x0 as f32) - duvy * (y0 as f32),
        per_x: duvx,
        per_y: duvy,
    })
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
    color: &mut [Vec3A],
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
            let angle = n.dot(eye.gaze).clamp(-1.0, 1.0).acos();
            let albedo = if angle < pupil_angle {
                Vec3A::splat(0.03)
            } else if angle < iris_angle {
                let frac = angle / iris_angle;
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
            let glint = reflected.dot(light).max(0.0).powf(120.0) * 1.5 * look.light;
            color[i] = albedo * lit + Vec3A::splat(glint);
        }
    }
}

/// 3×3 box blur in place over the region's blur box (at the image's edges, of the pixels
/// there are): a horizontal pass, then a vertical one, each dividing by the taps it had.
fn box_blur(c: &mut [Vec3A], rows: &mut Vec<Vec3A>, region: &Region, w: usize, h: usize) {
    let (bx0, bx1) = region.blur_x;
    let (by0, by1) = region.blur_y;
    if bx0 > bx1 || by0 > by1 {
        return;
    }
    // The mean of a pixel's neighbours along one axis: `at(k)` for k in a..=b, the pixel at i.
    fn taps(at: impl Fn(usize) -> Vec3A, i: usize, last: usize) -> Vec3A {
        if i > 0 && i < last {
            (at(i - 1) + at(i) + at(i + 1)) * (1.0 / 3.0)
        } else {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(last));
            (a..=b).map(&at).sum::<Vec3A>() / (b + 1 - a) as f32
        }
    }
    // Horizontal means for the blur box's columns, over its rows and one row each side (the
    // region holds them).
    let (ry0, ry1) = (by0.saturating_sub(1), (by1 + 1).min(h - 1));
    let cols = bx1 + 1 - bx0;
    // (Every mean is written below: sized, not cleared.)
    rows.resize(cols * (ry1 + 1 - ry0), Vec3A::ZERO);
    for (y, out) in (ry0..=ry1).zip(rows.chunks_exact_mut(cols)) {
        let src = &c[region.index(region.x0, y)..][..region.w];
        let at = |x: usize| src[x - region.x0];
        if bx0 > 0 && bx1 + 1 < w {
            // Inside the image: three taps each, no edge to mind.
            let from = bx0 - 1 - region.x0;
            for (o, t) in out.iter_mut().zip(src[from..from + cols + 2].windows(3)) {
                *o = (t[0] + t[1] + t[2]) * (1.0 / 3.0);
            }
        } else {
            for (j, o) in out.iter_mut().enumerate() {
                *o = taps(at, bx0 + j, w - 1);
            }
        }
    }
    for y in by0..=by1 {
        let dst = region.index(bx0, y);
        let row = |yy: usize| &rows[(yy - ry0) * cols..][..cols];
        let out = &mut c[dst..dst + cols];
        if y > 0 && y + 1 < h {
            let (a, b, d) = (row(y - 1), row(y), row(y + 1));
            for (((o, &a), &b), &d) in out.iter_mut().zip(a).zip(b).zip(d) {
                *o = (a + b + d) * (1.0 / 3.0);
            }
        } else {
            for (j, o) in out.iter_mut().enumerate() {
                *o = taps(|yy| row(yy)[j], y, h - 1);
            }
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
        for (k, e) in [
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
        ]
        .iter()
        .enumerate()
        {
            let mut sensor = Sensor::default();
            let _ = render_with(&rig, e, &cam, &look, &mut Rng::new(k as u64), &mut sensor);
            let posed = rig.pose(e);
            let screen: Vec<Option<Vec2>> =
                posed.vertices_m.iter().map(|&p| cam.project(p)).collect();
            let (ids, w) = (&sensor.scratch.ids, face_region(&posed, &screen, &cam).w);
            let none = |i: usize| ids[i] == NO_TRIANGLE;
            let claimed = ids.iter().filter(|&&i| i != NO_TRIANGLE).count();
            assert!(claimed > 5000, "{claimed} pixels drawn");
            for i in w + 1..ids.len() - w - 1 {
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
