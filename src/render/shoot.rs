//! Off-screen pictures of a track in one call: a GPU context, a renderer and a target together.

use super::RenderError;
use super::camera::{Camera, CameraKind, CameraSettings};
use super::gpu::GpuContext;
use super::offscreen::{Image, OffscreenTarget};
use super::renderer::{Frame, Renderer};
use crate::airframe::Airframe;
use crate::scene::{DronePose, Moment};
use crate::track::Track;
use glam::{UVec2, Vec3};

/// A headless renderer for one track and image size.
pub struct Shooter {
    gpu: GpuContext,
    renderer: Renderer,
    target: OffscreenTarget,
    image: Image,
    track: Track,
}

impl Shooter {
    /// Opens a headless device and prepares `track`. `msaa` forces a sample count (1 or 4);
    /// `None` takes 4 where the adapter allows.
    pub fn new(
        track: &Track,
        airframe: &Airframe,
        size: UVec2,
        msaa: Option<u32>,
    ) -> Result<Self, RenderError> {
        let gpu = GpuContext::headless()?;
        let samples = msaa.unwrap_or_else(|| gpu.msaa_samples(OffscreenTarget::FORMAT));
        let renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, samples, track, airframe)?;
        let target = OffscreenTarget::new(&gpu, &renderer, size)?;
        Ok(Self {
            gpu,
            renderer,
            target,
            image: Image::default(),
            track: track.clone(),
        })
    }

    /// The adapter in use, one line.
    pub fn describe(&self) -> String {
        format!(
            "{}, {}× MSAA",
            self.gpu.describe(),
            self.renderer.sample_count()
        )
    }

    /// The image size, px.
    pub fn size(&self) -> UVec2 {
        self.target.size()
    }

    /// The camera of `kind` for a moment.
    pub fn camera(&self, kind: CameraKind, settings: &CameraSettings, moment: &Moment) -> Camera {
        Camera::new(
            kind,
            &moment.state,
            &self.track,
            settings,
            self.target.size(),
        )
    }

    /// Renders `moment` seen by `camera`, with `trail` (the film's trail, cut at the moment)
    /// and an optional `ghost`. With `readback` the image is returned; without, the frame is
    /// only submitted (for throughput measurements) and `None` comes back.
    pub fn shoot(
        &mut self,
        camera: &Camera,
        moment: &Moment,
        trail: &[Vec3],
        ghost: &[Vec3],
        readback: bool,
    ) -> Result<Option<&Image>, RenderError> {
        // The FPV camera sits on the airframe: the drone is not drawn for it.
        let drone = (camera.kind != CameraKind::Fpv).then_some(DronePose {
            position: moment.state.position,
            attitude: moment.state.attitude,
            rotor_angles_rad: moment.rotor_angles_rad,
        });
        let frame = Frame {
            camera,
            drone,
            gates: &moment.gates,
            trail: &trail[..moment.trail_len.min(trail.len())],
            ghost,
        };
        let image = readback.then_some(&mut self.image);
        let want = image.is_some();
        self.target
            .render(&self.gpu, &mut self.renderer, &frame, image)?;
        Ok(want.then_some(&self.image))
    }

    /// Waits for all submitted frames to finish.
    pub fn wait(&self) -> Result<(), RenderError> {
        self.target.wait(&self.gpu)
    }
}
