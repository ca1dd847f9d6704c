//! Render figures for `gazerace bench`: FPV frames along a run (`--frames`) and off-screen
//! throughput (`--render`). Reads the wall clock; the films themselves are deterministic.

use crate::airframe::Airframe;
use crate::pilot::{Pilot, StickBot, StickBotParams};
use crate::render::{CameraKind, CameraSettings, RenderError, Shooter, save_png};
use crate::run::RunConfig;
use crate::run::film::film;
use crate::track::Track;
use glam::UVec2;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// One line of the render throughput table.
#[derive(Debug, Clone, Serialize)]
pub struct RenderBenchRow {
    /// Image width, px.
    pub width: u32,
    /// Image height, px.
    pub height: u32,
    /// True when every frame was copied back to the CPU.
    pub readback: bool,
    /// Frames rendered in the measurement.
    pub frames: u32,
    /// Frames per second of wall time.
    pub frames_per_s: f64,
    /// Mean wall time per frame, ms.
    pub ms_per_frame: f64,
    /// The adapter and MSAA setting.
    pub adapter: String,
}

/// Measures FPV frames/s on `track` along a stick-bot lap, at each size, without and with
/// readback. Each measurement runs for at least `min_seconds` and 60 frames after a warm-up.
pub fn render_throughput(
    track: &Track,
    airframe: &Airframe,
    sizes: &[UVec2],
    msaa: Option<u32>,
    min_seconds: f64,
) -> Result<Vec<RenderBenchRow>, RenderError> {
    let cfg = RunConfig::default();
    let mut pilot = StickBot::new(track, airframe, StickBotParams::default(), 1);
    // A moment every 0.1 s of a whole lap.
    let steps_per_moment = (cfg.sim.physics_rate_hz / 10) as u64;
    let f = film(track, airframe, &mut pilot, cfg, steps_per_moment, None);
    let settings = CameraSettings::default();
    let mut rows = Vec::new();
    for &size in sizes {
        let mut shooter = Shooter::new(track, airframe, size, msaa)?;
        for readback in [false, true] {
            let mut frames = 0u32;
            let mut i = 0usize;
            let mut shoot = |shooter: &mut Shooter, frames: &mut u32| -> Result<(), RenderError> {
                let m = &f.moments[i % f.moments.len()];
                i += 1;
                let cam = shooter.camera(CameraKind::Fpv, &settings, m);
                shooter.shoot(&cam, m, &f.trail, &[], readback)?;
                *frames += 1;
                Ok(())
            };
            let mut warm = 0;
            for _ in 0..10 {
                shoot(&mut shooter, &mut warm)?;
            }
            shooter.wait()?;
            let t0 = Instant::now();
            while frames < 60 || t0.elapsed().as_secs_f64() < min_seconds {
                shoot(&mut shooter, &mut frames)?;
            }
            shooter.wait()?;
            let wall = t0.elapsed().as_secs_f64();
            rows.push(RenderBenchRow {
                width: size.x,
                height: size.y,
                readback,
                frames,
                frames_per_s: frames as f64 / wall,
                ms_per_frame: wall * 1e3 / frames as f64,
                adapter: shooter.describe(),
            });
        }
    }
    Ok(rows)
}

/// Flies `pilot` and writes an FPV PNG every `every_samples` trajectory samples into `dir`
/// (`frame_00000.png`, ...). Returns the number of frames written.
pub fn write_frames(
    shooter: &mut Shooter,
    track: &Track,
    airframe: &Airframe,
    pilot: &mut dyn Pilot,
    cfg: RunConfig,
    every_samples: u32,
    dir: &Path,
) -> Result<usize, RenderError> {
    std::fs::create_dir_all(dir).map_err(|source| RenderError::Io {
        path: dir.to_owned(),
        source,
    })?;
    let every_steps = (every_samples.max(1) * cfg.sample_every_steps.max(1)) as u64;
    let f = film(track, airframe, pilot, cfg, every_steps, None);
    let settings = CameraSettings::default();
    for (k, m) in f.moments.iter().enumerate() {
        let cam = shooter.camera(CameraKind::Fpv, &settings, m);
        let image = shooter
            .shoot(&cam, m, &f.trail, &[], true)?
            .expect("readback was asked for");
        let path = dir.join(format!("frame_{k:05}.png"));
        save_png(&path, image)?;
    }
    Ok(f.moments.len())
}

/// The render throughput table, one line per size and readback mode.
pub fn render_table(rows: &[RenderBenchRow]) -> String {
    let mut s = String::new();
    if let Some(r) = rows.first() {
        s += &format!(
            "render throughput, FPV view along a stick-bot lap, on {}\n",
            r.adapter
        );
    }
    s += "| size | readback | frames | frames/s | ms/frame |\n|---|---|---|---|---|\n";
    for r in rows {
        s += &format!(
            "| {}×{} | {} | {} | {:.0} | {:.2} |\n",
            r.width,
            r.height,
            if r.readback { "yes" } else { "no" },
            r.frames,
            r.frames_per_s,
            r.ms_per_frame
        );
    }
    s
}
