//! The virtual webcam's sensor: its noise, drawn once as a plane of normal numbers and read a
//! window per row, and the working buffers a camera keeps from one frame to the next.

use super::raster::Scratch;
use crate::gaze::RgbFrame;
use crate::rng::Rng;

/// The webcam's sensor noise: a plane of normal numbers drawn once (from a fixed seed),
/// scaled to the look's strength in 1/64 of a level. Each row of a frame reads a window of the
/// plane at an offset mixed from one draw of the frame's generator and the row, so a frame
/// costs one draw, not a million; two rows share noise only where their windows overlap.
///
/// It also keeps the rasteriser's working buffers from one frame to the next, so that a
/// camera filming many frames allocates (and the kernel zeroes) none of them per frame.
#[derive(Debug, Clone, Default)]
pub struct Sensor {
    /// The strength the plane is scaled to, levels (sd).
    sd: f32,
    /// The scaled plane, [`NOISE_PLANE_LEN`] values (empty until first used).
    pub(super) plane: Vec<i16>,
    /// Working buffers, their contents meaningless between frames.
    pub(super) scratch: Scratch,
}

/// A sensor's noise at one strength, to read rows from.
pub(super) struct NoisePlane<'a>(pub(super) &'a [i16]);

impl NoisePlane<'_> {
    /// `len` noise values starting at `offset`; `None` for a row as wide as the plane.
    pub(super) fn row(&self, offset: usize, len: usize) -> Option<&[i16]> {
        let n = self.0.len();
        (len < n).then(|| {
            let start = offset % (n - len);
            &self.0[start..start + len]
        })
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
        if self.plane.is_empty() || self.sd.to_bits() != sd.to_bits() {
            let k = sd * 64.0 / NOISE_ONE;
            self.plane = unit_noise()
                .iter()
                .map(|&n| (f32::from(n) * k).round().clamp(-12000.0, 12000.0) as i16)
                .collect();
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

/// Values in the noise plane (256 KB: it stays in a core's cache while a frame reads it).
const NOISE_PLANE_LEN: usize = 1 << 17;
/// The unit plane's fixed point: one standard deviation.
const NOISE_ONE: f32 = 1024.0;
