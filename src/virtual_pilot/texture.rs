//! The face's photo as a texture: linear float texels and the bilinear fetches the virtual
//! webcam's rasteriser shades with.

use crate::gaze::RgbFrame;
use glam::{Vec2, Vec3A};

/// A photo as linear 0..1 floats, four lanes per texel: the rasteriser's bilinear fetches
/// without a byte conversion each.
#[derive(Debug, Clone)]
pub(crate) struct Texture {
    width: usize,
    height: usize,
    texels: Vec<Vec3A>,
}

impl Texture {
    /// The texture of an RGB frame.
    pub(crate) fn new(img: &RgbFrame) -> Self {
        let texels = img
            .data
            .chunks_exact(3)
            .map(|c| Vec3A::new(c[0] as f32, c[1] as f32, c[2] as f32) / 255.0)
            .collect();
        Self {
            width: img.width as usize,
            height: img.height as usize,
            texels,
        }
    }

    /// True when a bilinear sample at `uv` needs no clamping: its four texels are inside, with
    /// 1/16 texel to spare (more than a rasterised point strays outside its triangle).
    pub(super) fn holds(&self, uv: Vec2) -> bool {
        const SPARE: f32 = 1.0 / 16.0;
        let (w, h) = (self.width as f32, self.height as f32);
        let (lo, hi) = (0.5 + SPARE, Vec2::new(w, h) - (1.5 + SPARE));
        w < 4e6 && h < 4e6 && uv.x >= lo && uv.y >= lo && uv.x <= hi.x && uv.y <= hi.y
    }

    /// A photo point `start` (one that [`Texture::holds`]) that moves by `step` each pixel,
    /// in fixed point (1/65536 texel): each pixel's cell and weights are then a shift and a
    /// mask. Over a triangle's row (a few pixels) it drifts by under 10⁻³ texel.
    pub(super) fn fixed_point(&self, start: Vec2, step: Vec2) -> FixedPoint {
        let [u, v, du, dv] =
            truncate([start.x - 0.5, start.y - 0.5, step.x, step.y].map(|v| v * FIXED_ONE));
        FixedPoint { u, v, du, dv }
    }

    /// The texels and their bounds, read once for a run of [`Inside::fetch`]es; `None` for a
    /// texture under 2×2 (which [`Texture::holds`] no point of).
    pub(super) fn inside(&self) -> Option<Inside<'_>> {
        (self.width >= 2 && self.height >= 2).then(|| Inside {
            texels: &self.texels,
            width: self.width,
            x_max: self.width - 2,
            y_max: self.height - 2,
        })
    }

    /// Bilinear sample at pixel coordinates (pixel centres at +0.5, clamped at the edges),
    /// 0..1; black for an empty texture.
    pub(super) fn sample(&self, uv: Vec2) -> Vec3A {
        let (w, h) = (self.width, self.height);
        if w == 0 || h == 0 {
            return Vec3A::ZERO;
        }
        // Clamped first, so the conversions to i32 are exact and in range.
        let x = (uv.x - 0.5).clamp(0.0, (w - 1) as f32);
        let y = (uv.y - 0.5).clamp(0.0, (h - 1) as f32);
        let (x0, y0) = (x as i32 as usize, y as i32 as usize);
        let (fx, fy) = (x - x0 as f32, y - y0 as f32);
        let dx = usize::from(x0 + 1 < w);
        let row0 = y0 * w + x0;
        let row1 = if y0 + 1 < h { row0 + w } else { row0 };
        let t = &self.texels;
        let top = t[row0].lerp(t[row0 + dx], fx);
        let bottom = t[row1].lerp(t[row1 + dx], fx);
        top.lerp(bottom, fy)
    }
}

/// One texel in fixed point.
const FIXED_ONE: f32 = 65536.0;

/// Four values truncated toward zero, each of which must lie within ±2³¹ (a photo point
/// inside the photo, a step across it): on x86-64 one conversion for all four, instead of
/// four that each test for overflow and NaN. (Out of range, x86-64 gives `i32::MIN` where
/// `as` saturates.)
#[inline]
fn truncate(v: [f32; 4]) -> [i32; 4] {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{
            _mm_cvtsi128_si32, _mm_cvttps_epi32, _mm_setr_ps, _mm_shuffle_epi32,
        };
        // SAFETY: SSE2, all these need, is part of every x86-64 CPU (the target's baseline);
        // they only move and convert values in registers.
        unsafe {
            let t = _mm_cvttps_epi32(_mm_setr_ps(v[0], v[1], v[2], v[3]));
            [
                _mm_cvtsi128_si32(t),
                _mm_cvtsi128_si32(_mm_shuffle_epi32::<1>(t)),
                _mm_cvtsi128_si32(_mm_shuffle_epi32::<2>(t)),
                _mm_cvtsi128_si32(_mm_shuffle_epi32::<3>(t)),
            ]
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        v.map(|v| v as i32)
    }
}

/// A texture's texels for fetches at points it [`Texture::holds`]: see [`Texture::inside`].
#[derive(Debug, Clone, Copy)]
pub(super) struct Inside<'a> {
    texels: &'a [Vec3A],
    width: usize,
    /// The last cells whose 2×2 texels are all there: width − 2, height − 2.
    x_max: usize,
    y_max: usize,
}

impl Inside<'_> {
    /// The bilinear sample at `at`, a point that [`Texture::holds`] (one outside is clamped
    /// to the edge cells, never read out of bounds), times `gain`.
    #[inline]
    pub(super) fn fetch(&self, at: FixedPoint, gain: f32) -> Vec3A {
        let x0 = ((at.u >> 16).max(0) as usize).min(self.x_max);
        let y0 = ((at.v >> 16).max(0) as usize).min(self.y_max);
        let fx = (at.u & 0xffff) as f32 * (1.0 / FIXED_ONE);
        let fy = (at.v & 0xffff) as f32 * (1.0 / FIXED_ONE);
        // The four texels' weights, the gain folded in: four scalar products, then four
        // vector ones.
        let (gx, gy) = (fx * gain, fy * gain);
        let w11 = gx * fy;
        let (w10, w01) = (gx - w11, gy - w11);
        let w00 = gain - gx - w01;
        let w = self.width;
        // The cell's four texels, one bounds check for all of them.
        let cell = &self.texels[y0 * w + x0..][..w + 2];
        cell[0] * w00 + cell[1] * w10 + cell[w] * w01 + cell[w + 1] * w11
    }
}

/// A photo point in fixed point (1/65536 texel, from the first texel's centre) and its step
/// per pixel: see [`Texture::fixed_point`].
#[derive(Debug, Clone, Copy)]
pub(super) struct FixedPoint {
    u: i32,
    v: i32,
    du: i32,
    dv: i32,
}

impl FixedPoint {
    /// Moves to the next pixel's point.
    #[inline]
    pub(super) fn step(&mut self) {
        self.u = self.u.wrapping_add(self.du);
        self.v = self.v.wrapping_add(self.dv);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::virtual_pilot::FaceRig;

    #[test]
    fn a_fixed_point_run_inside_samples_as_the_clamped_sample_does() {
        let tex = &FaceRig::astronaut().unwrap().texture;
        let mut rng = Rng::new(7);
        let mut runs = 0;
        for _ in 0..3000 {
            let start = Vec2::new(rng.range(-2.0, 130.0), rng.range(-2.0, 140.0));
            let step = Vec2::new(rng.range(-0.9, 0.9), rng.range(-0.9, 0.9));
            let len = 1 + (rng.next_u64() % 12) as usize;
            if !(0..len).all(|k| tex.holds(start + step * k as f32)) {
                continue;
            }
            runs += 1;
            let mut at = tex.fixed_point(start, step);
            let inside = tex.inside().unwrap();
            for k in 0..len {
                let uv = start + step * k as f32;
                let d = (inside.fetch(at, 0.8) - tex.sample(uv) * 0.8)
                    .abs()
                    .max_element();
                assert!(d < 1e-3, "at {uv} ({k} steps): {d}");
                at.step();
            }
        }
        assert!(runs > 1000, "{runs} runs inside");
        // Texel centres, where the lower cell is taken with weight 1.
        for k in 1..100 {
            let uv = Vec2::new(k as f32 + 0.5, 60.5);
            let at = tex.fixed_point(uv, Vec2::ZERO);
            assert!(
                (tex.inside().unwrap().fetch(at, 1.0) - tex.sample(uv))
                    .abs()
                    .max_element()
                    < 1e-6
            );
        }
    }
}
