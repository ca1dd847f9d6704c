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
        let fixed = |v: f32| (v * FIXED_ONE) as i32;
        FixedPoint {
            u: fixed(start.x - 0.5),
            v: fixed(start.y - 0.5),
            du: fixed(step.x),
            dv: fixed(step.y),
        }
    }

    /// The bilinear sample at `at`, a point that [`Texture::holds`] (one outside is clamped
    /// to the edge cells, never read out of bounds), times `gain`; black for a texture under
    /// 2×2.
    #[inline]
    pub(super) fn fetch_inside(&self, at: FixedPoint, gain: f32) -> Vec3A {
        let (w, h) = (self.width, self.height);
        if w < 2 || h < 2 {
            return Vec3A::ZERO;
        }
        let x0 = ((at.u >> 16).max(0) as usize).min(w - 2);
        let y0 = ((at.v >> 16).max(0) as usize).min(h - 2);
        let fx = (at.u & 0xffff) as f32 * (1.0 / FIXED_ONE);
        let fy = (at.v & 0xffff) as f32 * (1.0 / FIXED_ONE);
        // The four texels' weights, the gain folded in: four scalar products, then four
        // vector ones.
        let (gx, gy) = (fx * gain, fy * gain);
        let w11 = gx * fy;
        let (w10, w01) = (gx - w11, gy - w11);
        let w00 = gain - gx - w01;
        let t = &self.texels;
        let (top, bottom) = (&t[y0 * w + x0..][..2], &t[(y0 + 1) * w + x0..][..2]);
        top[0] * w00 + top[1] * w10 + bottom[0] * w01 + bottom[1] * w11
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
            for k in 0..len {
                let uv = start + step * k as f32;
                let d = (tex.fetch_inside(at, 0.8) - tex.sample(uv) * 0.8)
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
                (tex.fetch_inside(at, 1.0) - tex.sample(uv))
                    .abs()
                    .max_element()
                    < 1e-6
            );
        }
    }
}
