//! The virtual webcam's sensor: its noise, drawn once as a plane of normal numbers and read a
//! window per row, and the working buffers a camera keeps from one frame to the next.

use super::raster::Scratch;
use crate::gaze::RgbFrame;
use crate::rng::Rng;

/// The webcam's sensor noise: a plane of normal numbers drawn once (from a fixed seed),
/// scaled to the look's strength and rounded to whole levels. Each row of a frame reads a
/// window of the plane at an offset mixed from one draw of the frame's generator and the row,
/// so a frame costs one draw, not a million; two rows share noise only where their windows
/// overlap. A frame's values are whole levels before the noise, so adding it is a saturating
/// 8-bit add and subtract, 16 values an instruction.
///
/// It also keeps the rasteriser's working buffers from one frame to the next, so that a
/// camera filming many frames allocates (and the kernel zeroes) none of them per frame.
#[derive(Debug, Clone, Default)]
pub struct Sensor {
    /// The strength the plane is scaled to, levels (sd).
    sd: f32,
    /// The scaled plane's rises and falls ([`NOISE_PLANE_LEN`] values each, whole levels; one
    /// of each pair is 0): the noise is `rises − falls`. Empty until first used.
    pub(super) rises: Vec<u8>,
    pub(super) falls: Vec<u8>,
    /// Working buffers, their contents meaningless between frames.
    pub(super) scratch: Scratch,
}

/// A row's values before the noise, whole levels.
pub(super) enum Levels<'a> {
    /// The wall: one pixel's three values, repeated.
    Wall([u8; 3]),
    /// A whole row.
    Row(&'a [u8]),
}

/// A sensor's noise at one strength, to read rows from.
pub(super) struct NoisePlane<'a> {
    rises: &'a [u8],
    falls: &'a [u8],
}

impl<'a> NoisePlane<'a> {
    /// A sensor's planes, [`Sensor::rises`] and [`Sensor::falls`] (fields, so that the
    /// sensor's working buffers can be borrowed beside them).
    pub(super) fn new(rises: &'a [u8], falls: &'a [u8]) -> Self {
        Self { rises, falls }
    }

    /// Writes `levels` plus the noise of the window drawn at `offset` into `out` (a row, its
    /// first value a pixel's first channel), clamped to 8 bits. A row longer than half the
    /// plane (never a webcam's) reads one window per half plane.
    pub(super) fn add(&self, out: &mut [u8], levels: Levels, offset: usize) {
        const RUN: usize = 48; // 16 pixels, a multiple of 3
        let n = self.rises.len().min(self.falls.len());
        if n < 2 * RUN {
            // No plane (never once scaled): the values as they are.
            for (i, o) in out.iter_mut().enumerate() {
                *o = match levels {
                    Levels::Wall(wall) => wall[i % 3],
                    Levels::Row(row) => row.get(i).copied().unwrap_or(0),
                };
            }
            return;
        }
        let piece = (n / 2 / RUN) * RUN;
        for (k, out) in out.chunks_mut(piece).enumerate() {
            let start = row_offset(offset, k) % (n - out.len());
            let rises = &self.rises[start..][..out.len()];
            let falls = &self.falls[start..][..out.len()];
            let noisy =
                |o: &mut u8, base: u8, r: u8, f: u8| *o = base.saturating_add(r).saturating_sub(f);
            let mut o = out.chunks_exact_mut(RUN);
            let (mut r, mut f) = (rises.chunks_exact(RUN), falls.chunks_exact(RUN));
            match levels {
                Levels::Wall(wall) => {
                    let pattern: [u8; RUN] = std::array::from_fn(|i| wall[i % 3]);
                    for ((o, r), f) in (&mut o).zip(&mut r).zip(&mut f) {
                        for j in 0..RUN {
                            noisy(&mut o[j], pattern[j], r[j], f[j]);
                        }
                    }
                    let tail = o.into_remainder().iter_mut().zip(r.remainder());
                    for (j, ((o, &r), &f)) in tail.zip(f.remainder()).enumerate() {
                        noisy(o, pattern[j], r, f);
                    }
                }
                Levels::Row(row) => {
                    let row = &row[k * piece..];
                    for (((o, b), r), f) in out.iter_mut().zip(row).zip(rises).zip(falls) {
                        noisy(o, *b, *r, *f);
                    }
                }
            }
        }
    }
}

impl Sensor {
    /// Hands a frame this sensor filmed back once it has been read, so that the next frame
    /// is written into its pixels instead of a fresh allocation. Optional: a frame kept costs
    /// only the allocation.
    pub fn recycle(&mut self, frame: RgbFrame) {
        self.scratch.spare_frame = frame.data;
    }

    /// Scales the plane to `sd` levels (only when `sd` changed).
    pub(super) fn scale_noise(&mut self, sd: f32) {
        let sd = if sd.is_finite() {
            sd.clamp(0.0, 64.0)
        } else {
            0.0
        };
        if self.rises.is_empty() || self.sd.to_bits() != sd.to_bits() {
            let k = sd / NOISE_ONE;
            // Whole levels, rounded half away from zero: as often up as down.
            let levels = unit_noise().iter().map(|&n| (f32::from(n) * k).round());
            (self.rises, self.falls) = levels
                .map(|l| (l.clamp(0.0, 255.0) as u8, (-l).clamp(0.0, 255.0) as u8))
                .unzip();
            self.sd = sd;
        }
    }
}

/// Where row `y` of a frame reads its noise: a 64-bit mix (SplitMix64's finaliser) of the
/// frame's draw and the row, so rows read unrelated windows of the plane.
pub(super) fn row_offset(frame: usize, y: usize) -> usize {
    let mut z = (frame as u64) ^ (y as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    (z ^ (z >> 31)) as usize
}

/// Unit normal numbers in fixed point ([`NOISE_ONE`] = 1 sd), drawn once from a fixed seed.
fn unit_noise() -> &'static [i16] {
    static PLANE: std::sync::OnceLock<Vec<i16>> = std::sync::OnceLock::new();
    PLANE.get_or_init(|| {
        let mut rng = Rng::fork(0x5e45_0a15, "virtual camera sensor noise");
        (0..NOISE_PLANE_LEN)
            .map(|_| (rng.normal() * NOISE_ONE).round().clamp(-32767.0, 32767.0) as i16)
            .collect()
    })
}

/// Values in the noise plane (128 KB each for its rises and falls: they stay in a core's
/// cache while a frame reads them).
const NOISE_PLANE_LEN: usize = 1 << 17;
/// The unit plane's fixed point: one standard deviation.
const NOISE_ONE: f32 = 1024.0;
