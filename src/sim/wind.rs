//! Wind: a steady component plus Ornstein–Uhlenbeck gusts, drawn from the run's seed.

use crate::rng::Rng;
use crate::track::WindSpec;
use glam::Vec3;

/// The wind acting on the drone. Calm when the track specifies none.
#[derive(Debug, Clone)]
pub struct Wind {
    spec: Option<WindSpec>,
    gust: Vec3,
    rng: Rng,
}

impl Wind {
    /// Wind for a track's spec and a run seed.
    pub fn new(spec: Option<WindSpec>, seed: u64) -> Self {
        Self {
            spec,
            gust: Vec3::ZERO,
            rng: Rng::fork(seed, "wind"),
        }
    }

    /// Advances the gusts by `dt_s` and returns the wind velocity, m/s.
    pub fn step(&mut self, dt_s: f32) -> Vec3 {
        let Some(s) = self.spec else {
            return Vec3::ZERO;
        };
        if s.gust_sd_mps > 0.0 && s.gust_time_s > 0.0 {
            let k = dt_s / s.gust_time_s;
            let noise = Vec3::new(
                self.rng.normal(),
                self.rng.normal(),
                self.rng.normal() * 0.3,
            );
            self.gust += -self.gust * k + noise * s.gust_sd_mps * (2.0 * k).sqrt();
        }
        self.current()
    }

    /// The wind velocity now, m/s.
    pub fn current(&self) -> Vec3 {
        self.spec
            .map(|s| Vec3::from(s.mean_mps) + self.gust)
            .unwrap_or(Vec3::ZERO)
    }
}
