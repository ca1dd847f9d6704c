//! Images and rotated square crops: how a region of a camera frame becomes a model input, and
//! how model coordinates map back to frame pixels.
//!
//! Frame coordinates are MediaPipe's (and OpenCV's): pixel (i, j)'s centre is the point
//! (i, j). A crop maps its box's corners onto the model input's corners, as MediaPipe's
//! ImageToTensor does (`cv::getPerspectiveTransform` of the box onto (0, 0)…(n, n), then
//! `warpPerspective`): input pixel (u, v) reads the frame at the box's corner plus u and v
//! steps of side / n. Sampling at the input pixels' centres instead (u + ½ steps, from pixel
//! centres at +½) put the detector's 128 px input of a 512 px frame 1.5 px off MediaPipe's,
//! which moved its keypoints by up to 6 px and the face mesh of a detected frame by 0.5 px.

use glam::Vec2;

/// An 8-bit RGB frame, rows top to bottom.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RgbFrame {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// `width × height × 3` bytes.
    pub data: Vec<u8>,
}

impl RgbFrame {
    /// A frame from an `image` RGB buffer.
    pub fn from_image(img: &image::RgbImage) -> Self {
        Self {
            width: img.width(),
            height: img.height(),
            data: img.as_raw().clone(),
        }
    }

    /// Bilinear sample at a point in frame coordinates (pixel centres at whole numbers),
    /// clamped to the edge. Returns RGB in 0..1.
    fn sample(&self, p: Vec2) -> [f32; 3] {
        let (w, h) = (self.width as i32, self.height as i32);
        let (x, y) = (p.x, p.y);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let px = |xi: i32, yi: i32| {
            let xi = xi.clamp(0, w - 1) as usize;
            let yi = yi.clamp(0, h - 1) as usize;
            let i = (yi * self.width as usize + xi) * 3;
            [
                self.data[i] as f32,
                self.data[i + 1] as f32,
                self.data[i + 2] as f32,
            ]
        };
        let (x0, y0) = (x0 as i32, y0 as i32);
        let (a, b, c, d) = (
            px(x0, y0),
            px(x0 + 1, y0),
            px(x0, y0 + 1),
            px(x0 + 1, y0 + 1),
        );
        let mut out = [0.0; 3];
        for k in 0..3 {
            let top = a[k] + (b[k] - a[k]) * fx;
            let bottom = c[k] + (d[k] - c[k]) * fx;
            out[k] = (top + (bottom - top) * fy) / 255.0;
        }
        out
    }
}

/// A rotated square region of a frame, in pixels: the crop a model sees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Roi {
    /// Centre, px.
    pub center: Vec2,
    /// Side, px.
    pub side: f32,
    /// Rotation, rad: the crop's x axis is (cos, sin) in the frame (y down).
    pub rotation: f32,
}

impl Roi {
    /// The frame point of a crop point given as 0..1 across and down the crop.
    pub fn to_frame(&self, normalized: Vec2) -> Vec2 {
        let (s, c) = self.rotation.sin_cos();
        let local = (normalized - Vec2::splat(0.5)) * self.side;
        self.center + Vec2::new(c * local.x - s * local.y, s * local.x + c * local.y)
    }

    /// Where input pixel (`u`, `v`) of an `n × n` crop reads the frame: the box's corner plus
    /// `u` and `v` steps of `side / n`; mirrored, the crop's pixels in reverse order along
    /// each row (pixel `u` is unmirrored pixel `n − 1 − u`).
    pub fn input_pixel(&self, u: usize, v: usize, n: usize, mirror: bool) -> Vec2 {
        let u = if mirror { n - 1 - u } else { u };
        self.to_frame(Vec2::new(u as f32, v as f32) / n as f32)
    }

    /// Samples the crop into `out` as `n × n × 3` floats (NHWC), mapped from 0..1 to
    /// `lo..hi`; `mirror` flips it left-right (the iris model sees every eye as a left eye).
    /// Outside the frame the edge pixels repeat.
    pub fn sample(
        &self,
        frame: &RgbFrame,
        n: usize,
        lo: f32,
        hi: f32,
        mirror: bool,
        out: &mut Vec<f32>,
    ) {
        if !(self.side.is_finite() && self.side.abs() < 1e6 && self.center.is_finite()) {
            // Beyond what fixed point holds (never a real crop): point by point.
            out.clear();
            for v in 0..n {
                for u in 0..n {
                    let p = self.input_pixel(u, v, n, mirror);
                    out.extend(frame.sample(p).iter().map(|c| lo + c * (hi - lo)));
                }
            }
            return;
        }
        // The crop is an affine map of the frame: one sin/cos, then a fixed-point step per
        // pixel.
        let (s, c) = self.rotation.sin_cos();
        let step = self.side / n as f32;
        let du = Vec2::new(c, s) * step;
        let dv = Vec2::new(-s, c) * step;
        let half = -self.side * 0.5;
        let origin = self.center + Vec2::new(c, s) * half + Vec2::new(-s, c) * half;
        let scale = (hi - lo) / 255.0;
        let (w, h) = (frame.width as i32, frame.height as i32);
        let row_len = frame.width as usize * 3;
        let data = &frame.data;
        // Inside the frame (the usual case) the sample is fixed point, as OpenCV's warpAffine
        // (which MediaPipe crops with) does it, only finer: positions in 1/65536 px, bilinear
        // weights in 1/1024 (error ≤ 0.25 of a grey level); one float conversion per channel.
        const POS: f32 = 65536.0;
        let fixed = |x: f32| (x * POS).round() as i64;
        let (du_x, du_y, dv_x, dv_y) = (fixed(du.x), fixed(du.y), fixed(dv.x), fixed(dv.y));
        let (o_x, o_y) = (fixed(origin.x), fixed(origin.y));
        let (max_x, max_y) = (i64::from(w - 1) << 16, i64::from(h - 1) << 16);
        let to_out = scale / (WEIGHT_ONE * WEIGHT_ONE) as f32;
        out.resize(n * n * 3, 0.0);
        let (step_x, step_y, first) = if mirror {
            (-du_x, -du_y, (n - 1) as i64)
        } else {
            (du_x, du_y, 0)
        };
        for (v, row_out) in out.chunks_exact_mut(n * 3).enumerate() {
            // Integer steps: at most ~0.002 px from the exact map across a 192 px row.
            let mut x = o_x + dv_x * v as i64 + du_x * first;
            let mut y = o_y + dv_y * v as i64 + du_y * first;
            let inside = |x: i64, y: i64| x >= 0 && y >= 0 && x < max_x && y < max_y;
            let last = (n as i64 - 1).max(0);
            if inside(x, y)
                && inside(x + step_x * last, y + step_y * last)
                && max_x.max(max_y) < 1 << 30
            {
                // Both ends of the row are inside the frame, so all of it is (a box is
                // convex): no test per pixel, and every position fits 32 bits.
                let at = [x, y, step_x, step_y].map(|v| v as i32);
                sample_row_inside(data, row_len, at, lo, to_out, row_out);
                continue;
            }
            for px in row_out.chunks_exact_mut(3) {
                if inside(x, y) {
                    sample_at(data, row_len, x, y, lo, to_out, px);
                } else {
                    let rgb = frame.sample(Vec2::new(x as f32, y as f32) / POS);
                    for k in 0..3 {
                        px[k] = lo + rgb[k] * (hi - lo);
                    }
                }
                x += step_x;
                y += step_y;
            }
        }
    }
}

/// One row of a crop that lies inside the frame: `at` is its first position and step (x, y,
/// step x, step y; 1/65536 px, from pixel centres), each value `lo + sum · to_out` of the
/// bilinear sum with weights in 1/1024. The same values as [`Roi::sample`]'s test per pixel
/// gives inside, bit for bit: on an x86-64 CPU with SSE4.1 the sum is taken three channels at
/// a time ([`sample_row_sse41`], about twice as fast), elsewhere one channel at a time
/// ([`sample_at`]).
fn sample_row_inside(
    data: &[u8],
    row_len: usize,
    at: [i32; 4],
    lo: f32,
    to_out: f32,
    out: &mut [f32],
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("sse4.1") {
        // SAFETY: the CPU has SSE4.1 (checked just above).
        unsafe { sample_row_sse41(data, row_len, at, lo, to_out, out) };
        return;
    }
    let [mut x, mut y, step_x, step_y] = at;
    for px in out.chunks_exact_mut(3) {
        sample_at(data, row_len, x.into(), y.into(), lo, to_out, px);
        x = x.wrapping_add(step_x);
        y = y.wrapping_add(step_y);
    }
}

/// [`sample_at`] with the three channels side by side in SSE4.1 lanes: the same integer sum,
/// so the same floats. Each neighbour is four bytes widened to i32 lanes (r, g, b and one
/// unused); a pixel whose loads would pass the frame's last byte falls back to [`sample_at`].
/// The weighted sums are taken as differences (`a·(W − f) + b·f = a·W + (b − a)·f`, exact in
/// i32), one multiply per step.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "sse4.1")]
fn sample_row_sse41(
    data: &[u8],
    row_len: usize,
    at: [i32; 4],
    lo: f32,
    to_out: f32,
    out: &mut [f32],
) {
    use std::arch::x86_64::*;
    let [mut x, mut y, step_x, step_y] = at;
    let (lo4, scale4) = (_mm_set1_ps(lo), _mm_set1_ps(to_out));
    for px in out.chunks_exact_mut(3) {
        let (xi, yi) = ((x >> 16) as usize, (y >> 16) as usize);
        let (fx, fy) = ((x >> 6) & 1023, (y >> 6) & 1023);
        let i = yi * row_len + xi * 3;
        let j = i + row_len;
        if j + 7 <= data.len() {
            // SAFETY: the four 4-byte reads end at `j + 7` at the latest, inside `data`.
            let [a, b, c, d] = [i, i + 3, j, j + 3]
                .map(|k| unsafe { _mm_cvtepu8_epi32(_mm_loadu_si32(data.as_ptr().add(k))) });
            let wx = _mm_set1_epi32(fx);
            // a·W + (b − a)·f, W = 1024.
            let lerp = |a: __m128i, b: __m128i, f: __m128i| {
                _mm_add_epi32(
                    _mm_slli_epi32::<10>(a),
                    _mm_mullo_epi32(_mm_sub_epi32(b, a), f),
                )
            };
            let (top, bottom) = (lerp(a, b, wx), lerp(c, d, wx));
            let sum = lerp(top, bottom, _mm_set1_epi32(fy));
            let v = _mm_add_ps(lo4, _mm_mul_ps(_mm_cvtepi32_ps(sum), scale4));
            let mut lanes = [0.0f32; 4];
            // SAFETY: `lanes` is four f32s, the unaligned store's 16 bytes.
            unsafe { _mm_storeu_ps(lanes.as_mut_ptr(), v) };
            px.copy_from_slice(&lanes[..3]);
        } else {
            sample_at(data, row_len, x.into(), y.into(), lo, to_out, px);
        }
        x = x.wrapping_add(step_x);
        y = y.wrapping_add(step_y);
    }
}

/// One crop pixel `px` at frame position (`x`, `y`) (1/65536 px, from pixel centres; inside
/// the frame, its right and lower neighbours too): `lo + sum · to_out` of the bilinear sum of
/// its four pixels with weights in 1/1024, as OpenCV's `warpAffine` rounds them.
#[inline]
fn sample_at(data: &[u8], row_len: usize, x: i64, y: i64, lo: f32, to_out: f32, px: &mut [f32]) {
    const W: i32 = WEIGHT_ONE;
    let (xi, yi) = ((x >> 16) as usize, (y >> 16) as usize);
    let (fx, fy) = (((x >> 6) & 1023) as i32, ((y >> 6) & 1023) as i32);
    let (w00, w10) = ((W - fx) * (W - fy), fx * (W - fy));
    let (w01, w11) = ((W - fx) * fy, fx * fy);
    let i = yi * row_len + xi * 3;
    let (Some(top), Some(bottom)) = (data.get(i..i + 6), data.get(i + row_len..i + row_len + 6))
    else {
        return; // never: the position is inside the frame
    };
    for k in 0..3 {
        let sum = i32::from(top[k]) * w00
            + i32::from(top[k + 3]) * w10
            + i32::from(bottom[k]) * w01
            + i32::from(bottom[k + 3]) * w11;
        px[k] = lo + sum as f32 * to_out;
    }
}

/// A bilinear weight of 1 in the fixed-point crop: weights in 1/1024.
const WEIGHT_ONE: i32 = 1024;

/// A rectangle's angle so that the line from `a` to `b` becomes horizontal (MediaPipe's rule
/// for rotated crops: target angle 0), rad.
pub fn rotation_from(a: Vec2, b: Vec2) -> f32 {
    let r = -(-(b.y - a.y)).atan2(b.x - a.x);
    // Wrap to −π..π.
    (r + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU) - std::f32::consts::PI
}

/// The square ROI around an axis-aligned box (centre, size px), scaled and turned by
/// `rotation` (MediaPipe's RectTransformation with square_long).
pub fn square_roi(center: Vec2, size: Vec2, rotation: f32, scale: f32) -> Roi {
    Roi {
        center,
        side: size.x.max(size.y) * scale,
        rotation,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crops_map_back_to_where_they_came_from() {
        let roi = Roi {
            center: Vec2::new(100.0, 50.0),
            side: 40.0,
            rotation: 0.3,
        };
        assert!((roi.to_frame(Vec2::splat(0.5)) - roi.center).length() < 1e-5);
        let right = roi.to_frame(Vec2::new(1.0, 0.5)) - roi.center;
        assert!((right.length() - 20.0).abs() < 1e-4);
        assert!(
            (right.y.atan2(right.x) - 0.3).abs() < 1e-5,
            "x axis turned by the rotation"
        );
        // A level eye line gives no rotation; one dropping to the right a positive one.
        assert!(rotation_from(Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0)).abs() < 1e-6);
        let r = rotation_from(Vec2::new(0.0, 0.0), Vec2::new(10.0, 10.0));
        assert!((r - std::f32::consts::FRAC_PI_4).abs() < 1e-5, "{r}");
    }

    #[test]
    fn sampling_reads_the_frame_and_mirrors_on_request() {
        // A 4×1 frame: black, dark, light, white.
        let frame = RgbFrame {
            width: 4,
            height: 1,
            data: [0u8, 85, 170, 255]
                .iter()
                .flat_map(|&v| [v, v, v])
                .collect(),
        };
        let roi = Roi {
            center: Vec2::new(2.0, 0.5),
            side: 4.0,
            rotation: 0.0,
        };
        let mut out = Vec::new();
        roi.sample(&frame, 4, 0.0, 1.0, false, &mut out);
        let firsts: Vec<f32> = out.chunks(3).take(4).map(|p| p[0]).collect();
        assert!(
            (firsts[0] - 0.0).abs() < 1e-6 && (firsts[3] - 1.0).abs() < 1e-6,
            "{firsts:?}"
        );
        roi.sample(&frame, 4, -1.0, 1.0, true, &mut out);
        assert!(
            (out[0] - 1.0).abs() < 1e-6,
            "mirrored and mapped to −1..1: {}",
            out[0]
        );
    }

    #[test]
    fn a_row_sampled_three_channels_at_a_time_matches_one_channel_at_a_time() {
        // Noise-like bytes, so that every weight and channel matters; rows anywhere inside
        // the frame, the last pixel pair included (where the wide loads give way to `sample_at`).
        let (w, h) = (37usize, 23usize);
        let mut seed = 12345u32;
        let mut next = move || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            seed >> 8
        };
        let data: Vec<u8> = (0..w * h * 3).map(|_| next() as u8).collect();
        let (max_x, max_y) = (((w - 1) << 16) as u32, ((h - 1) << 16) as u32);
        for row in 0..400 {
            let n = 1 + (next() % 24) as usize;
            let mut inside = || ((next() % max_x) as i32, (next() % max_y) as i32);
            let (x0, y0) = if row == 0 {
                ((max_x - 1) as i32, (max_y - 1) as i32)
            } else {
                inside()
            };
            let (x1, y1) = inside();
            let steps = (n as i32 - 1).max(1);
            let at = [x0, y0, (x1 - x0) / steps, (y1 - y0) / steps];
            let to_out = 2.0 / (255.0 * 1024.0 * 1024.0);
            let mut fast = vec![0.0; n * 3];
            sample_row_inside(&data, w * 3, at, -1.0, to_out, &mut fast);
            let [mut x, mut y, sx, sy] = at;
            for (k, px) in fast.chunks_exact(3).enumerate() {
                let mut want = [0.0f32; 3];
                sample_at(&data, w * 3, x.into(), y.into(), -1.0, to_out, &mut want);
                let same = px
                    .iter()
                    .zip(&want)
                    .all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(
                    same,
                    "row {row} pixel {k} at ({x}, {y}): {px:?} vs {want:?}"
                );
                x += sx;
                y += sy;
            }
        }
    }

    #[test]
    fn the_stepped_crop_matches_a_per_pixel_mapping_inside_and_across_the_edge() {
        // A 40×30 gradient frame with some texture.
        let (w, h) = (40u32, 30u32);
        let data = (0..w * h)
            .flat_map(|i| {
                let (x, y) = (i % w, i / w);
                [(x * 6) as u8, (y * 8) as u8, ((x * y) % 251) as u8]
            })
            .collect();
        let frame = RgbFrame {
            width: w,
            height: h,
            data,
        };
        for (center, side, rotation, mirror) in [
            (Vec2::new(20.0, 15.0), 12.0, 0.3, false),
            (Vec2::new(20.0, 15.0), 12.0, -0.7, true),
            (Vec2::new(3.0, 28.0), 20.0, 1.1, false), // partly outside: edge pixels repeat
        ] {
            let roi = Roi {
                center,
                side,
                rotation,
            };
            let n = 16;
            let mut out = Vec::new();
            roi.sample(&frame, n, -1.0, 1.0, mirror, &mut out);
            for v in 0..n {
                for u in 0..n {
                    let want = frame.sample(roi.input_pixel(u, v, n, mirror));
                    let i = (v * n + u) * 3;
                    for k in 0..3 {
                        let got = (out[i + k] + 1.0) / 2.0;
                        assert!(
                            (got - want[k]).abs() < 1.5e-3,
                            "{roi:?} ({u}, {v}) channel {k}: {got} vs {}",
                            want[k]
                        );
                    }
                }
            }
        }
    }
}
