//! A small CPU rasteriser for the virtual pilot's webcam: the posed face mesh textured from
//! its photo (perspective-correct, depth-tested, Lambert-lit), ray-traced eyeballs behind the
//! eye openings (sclera, the photo's iris with a darker limbus, a pupil, a specular glint),
//! then a webcam's blur and sensor noise. No GPU: it runs wherever the tests run, and is
//! deterministic for a given noise generator.

use super::face::{Expression, FaceRig, IRIS_RADIUS_CM, PUPIL_RADIUS_CM, PosedFace};
use crate::gaze::RgbFrame;
use crate::rng::Rng;
use glam::{Vec2, Vec3};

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
pub fn render(
    rig: &FaceRig,
    e: &Expression,
    cam: &Webcam,
    look: &Look,
    noise: &mut Rng,
) -> (RgbFrame, Truth) {
    let posed = rig.pose(e);
    let (w, h) = (cam.width as usize, cam.height as usize);
    let mut color = vec![Vec3::ZERO; w * h];
    let bg = Vec3::from(look.background.map(|c| c as f32 / 255.0));
    for (y, row) in color.chunks_mut(w).enumerate() {
        let shade = 1.08 - 0.16 * y as f32 / h as f32;
        row.fill(bg * shade);
    }
    let mut depth = vec![f32::INFINITY; w * h];
    let light = look.light_dir.normalize_or(Vec3::NEG_Z);
    let screen: Vec<Option<Vec2>> = posed.vertices_m.iter().map(|&p| cam.project(p)).collect();
    for t in &rig.mesh.triangles {
        let [a, b, c] = t.map(|i| i as usize);
        let (Some(sa), Some(sb), Some(sc)) = (screen[a], screen[b], screen[c]) else {
            continue;
        };
        let p = [a, b, c].map(|i| posed.vertices_m[i]);
        let mut n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
        if n.dot(p[0]) > 0.0 {
            n = -n; // light the side the camera sees
        }
        let lit = look.ambient + look.light * n.dot(light).max(0.0);
        let tex = [a, b, c].map(|i| rig.identity.vertex_px[i]);
        fill_triangle(
            [sa, sb, sc],
            [p[0].z, p[1].z, p[2].z],
            cam,
            &mut depth,
            |px, bary, _z| {
                let uv = tex[0] * bary[0] + tex[1] * bary[1] + tex[2] * bary[2];
                color[px] = sample(&rig.identity.photo, uv) * lit;
            },
        );
    }
    for (k, eye) in posed.eyes.iter().enumerate() {
        draw_eyeball(rig, k, eye, cam, look, light, &mut color, &mut depth);
    }
    if look.blur {
        // Only the face has edges to soften: the wall is a smooth gradient.
        let (lo, hi) = screen.iter().flatten().fold(
            (Vec2::splat(f32::MAX), Vec2::splat(f32::MIN)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        let clip = |v: f32, n: usize| (v.max(0.0) as usize).min(n.saturating_sub(1));
        let x = clip(lo.x - 2.0, w)..=clip(hi.x + 2.0, w);
        let y = clip(lo.y - 2.0, h)..=clip(hi.y + 2.0, h);
        box_blur(&mut color, w, h, x, y);
    }
    let mut data = vec![0u8; w * h * 3];
    let table = GaussianTable::new(noise);
    let frame_key = noise.next_u64();
    // Rounded to the nearest level (values are clamped first, so adding ½ and truncating is
    // rounding: no libm call per value).
    let level = |v: f32| (v.clamp(0.0, 255.0) + 0.5) as u8;
    for (i, (c, out)) in color.iter().zip(data.chunks_exact_mut(3)).enumerate() {
        for (ch, (v, o)) in c.to_array().into_iter().zip(out).enumerate() {
            let n = if look.noise_sd > 0.0 {
                table.pick(frame_key, (i * 3 + ch) as u64) * look.noise_sd
            } else {
                0.0
            };
            *o = level(v * 255.0 + n);
        }
    }
    let frame = RgbFrame {
        width: cam.width,
        height: cam.height,
        data,
    };
    (frame, truth(&posed, &screen, cam))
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

/// Rasterises one screen triangle with perspective-correct barycentrics, depth-testing
/// against and writing `depth` (camera z, m); `shade(pixel, bary, z)` colours each pixel.
fn fill_triangle(
    s: [Vec2; 3],
    z: [f32; 3],
    cam: &Webcam,
    depth: &mut [f32],
    mut shade: impl FnMut(usize, [f32; 3], f32),
) {
    let area = (s[1] - s[0]).perp_dot(s[2] - s[0]);
    if area.abs() < 1e-6 {
        return;
    }
    let (w, h) = (cam.width as i32, cam.height as i32);
    let lo = s[0].min(s[1]).min(s[2]).floor();
    let hi = s[0].max(s[1]).max(s[2]).ceil();
    let (x0, y0) = ((lo.x as i32).max(0), (lo.y as i32).max(0));
    let (x1, y1) = ((hi.x as i32).min(w - 1), (hi.y as i32).min(h - 1));
    for y in y0..=y1 {
        for x in x0..=x1 {
            let q = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let b0 = (s[1] - q).perp_dot(s[2] - q) / area;
            let b1 = (s[2] - q).perp_dot(s[0] - q) / area;
            let b2 = 1.0 - b0 - b1;
            if b0 < 0.0 || b1 < 0.0 || b2 < 0.0 {
                continue;
            }
            let inv = b0 / z[0] + b1 / z[1] + b2 / z[2];
            let zq = 1.0 / inv;
            let i = (y * w + x) as usize;
            if zq >= depth[i] {
                continue;
            }
            depth[i] = zq;
            shade(i, [b0 / z[0] * zq, b1 / z[1] * zq, b2 / z[2] * zq], zq);
        }
    }
}

/// Ray-traces eyeball `k` where it is in front of what was drawn.
#[allow(clippy::too_many_arguments)]
fn draw_eyeball(
    rig: &FaceRig,
    k: usize,
    eye: &super::face::Eyeball,
    cam: &Webcam,
    look: &Look,
    light: Vec3,
    color: &mut [Vec3],
    depth: &mut [f32],
) {
    let Some(c_px) = cam.project(eye.center_m) else {
        return;
    };
    let f = cam.focal_px();
    let r_px = f * eye.radius_m / eye.center_m.z + 2.0;
    let (w, h) = (cam.width as i32, cam.height as i32);
    let (cx, cy) = (cam.width as f32 / 2.0, cam.height as f32 / 2.0);
    let iris_angle = (IRIS_RADIUS_CM / (eye.radius_m * 100.0)).asin();
    let pupil_angle = (PUPIL_RADIUS_CM / (eye.radius_m * 100.0)).asin();
    // The image's right on the iris (up × gaze): the photo's iris is drawn unmirrored.
    let right = eye.up.cross(eye.gaze);
    let id = &rig.identity;
    let iris_radius_px = rig.iris_radius_px();
    for y in ((c_px.y - r_px) as i32).max(0)..=((c_px.y + r_px) as i32).min(h - 1) {
        for x in ((c_px.x - r_px) as i32).max(0)..=((c_px.x + r_px) as i32).min(w - 1) {
            let d =
                Vec3::new((x as f32 + 0.5 - cx) / f, (y as f32 + 0.5 - cy) / f, 1.0).normalize();
            let b = d.dot(eye.center_m);
            let disc = b * b - (eye.center_m.length_squared() - eye.radius_m * eye.radius_m);
            if disc < 0.0 {
                continue;
            }
            let p = d * (b - disc.sqrt());
            let i = (y * w + x) as usize;
            if p.z >= depth[i] {
                continue;
            }
            depth[i] = p.z;
            let n = (p - eye.center_m) / eye.radius_m;
            let angle = n.dot(eye.gaze).clamp(-1.0, 1.0).acos();
            let albedo = if angle < pupil_angle {
                Vec3::splat(0.03)
            } else if angle < iris_angle {
                let frac = angle / iris_angle;
                let az = n.dot(eye.up).atan2(n.dot(right));
                let uv = id.iris_px[k] + Vec2::new(az.cos(), -az.sin()) * frac * iris_radius_px;
                let limbus = if frac > 0.8 {
                    1.0 - 2.5 * (frac - 0.8)
                } else {
                    1.0
                };
                sample(&id.photo, uv) * limbus.max(0.35)
            } else {
                Vec3::new(0.86, 0.82, 0.78)
            };
            let lit = look.ambient + look.light * n.dot(light).max(0.0);
            let reflected = d - 2.0 * d.dot(n) * n;
            let glint = reflected.dot(light).max(0.0).powf(120.0) * 1.5 * look.light;
            color[i] = albedo * lit + Vec3::splat(glint);
        }
    }
}

/// Bilinear sample of an RGB frame at pixel coordinates (clamped at the edges), 0..1.
fn sample(img: &RgbFrame, uv: Vec2) -> Vec3 {
    let (w, h) = (img.width as i32, img.height as i32);
    let x = (uv.x - 0.5).clamp(0.0, (w - 1) as f32);
    let y = (uv.y - 0.5).clamp(0.0, (h - 1) as f32);
    let (x0, y0) = (x as i32, y as i32);
    let (x1, y1) = ((x0 + 1).min(w - 1), (y0 + 1).min(h - 1));
    let (fx, fy) = (x - x0 as f32, y - y0 as f32);
    let at = |x: i32, y: i32| {
        let i = ((y * w + x) * 3) as usize;
        Vec3::new(
            img.data[i] as f32,
            img.data[i + 1] as f32,
            img.data[i + 2] as f32,
        ) / 255.0
    };
    let top = at(x0, y0).lerp(at(x1, y0), fx);
    let bottom = at(x0, y1).lerp(at(x1, y1), fx);
    top.lerp(bottom, fy)
}

/// Standard normal numbers for sensor noise, drawn once per frame and picked per pixel value
/// by a hash of the frame's key and the value's index: a million Box–Muller draws (or generator
/// steps) per frame would cost more than the rest of the frame.
struct GaussianTable([f32; 1024]);

impl GaussianTable {
    fn new(rng: &mut Rng) -> Self {
        Self(std::array::from_fn(|_| rng.normal()))
    }

    /// The table's entry for value `k` of the frame keyed `key` (SplitMix64's finaliser).
    fn pick(&self, key: u64, k: u64) -> f32 {
        let mut z = key ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        self.0[(z >> 54) as usize]
    }
}

/// 3×3 box blur in place over the pixels in `xs` × `ys` (edges use the pixels there are).
fn box_blur(
    c: &mut [Vec3],
    w: usize,
    h: usize,
    xs: std::ops::RangeInclusive<usize>,
    ys: std::ops::RangeInclusive<usize>,
) {
    // The source of each blurred pixel: its rows of the region (and one row each side).
    let (y0, y1) = (ys.start().saturating_sub(1), (*ys.end() + 1).min(h - 1));
    let src = c[y0 * w..(y1 + 1) * w].to_vec();
    let at = |x: usize, y: usize| src[(y - y0) * w + x];
    for y in ys {
        for x in xs.clone() {
            let mut sum = Vec3::ZERO;
            let mut n = 0.0;
            for yy in y.saturating_sub(1)..=(y + 1).min(h - 1) {
                for xx in x.saturating_sub(1)..=(x + 1).min(w - 1) {
                    sum += at(xx, yy);
                    n += 1.0;
                }
            }
            c[y * w + x] = sum / n;
        }
    }
}
