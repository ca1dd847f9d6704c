//! What the window shell draws with, set up once: the window, the wgpu surface and its
//! configuration, the scene [`Renderer`] and its render targets, and egui (context, winit
//! state, egui-wgpu renderer); plus the passes the shell records each frame (the egui pass, the
//! clear when there is no scene) and the screenshot, drawn once more off screen.

use super::options::{GameError, PlayOptions};
use crate::airframe::Airframe;
use crate::render::{GpuContext, Image, OffscreenTarget, RenderTargets, Renderer, save_png};
use crate::settings::Settings;
use crate::track::Track;
use glam::UVec2;
use std::path::Path;
use std::sync::Arc;
use winit::event_loop::ActiveEventLoop;
use winit::window::{Fullscreen, Window};

/// The window and everything drawn into it.
pub struct Gfx {
    /// The window.
    pub window: Arc<Window>,
    /// The device and queue.
    pub gpu: GpuContext,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    /// The scene renderer (its track is set once per selection or reload).
    pub renderer: Renderer,
    targets: RenderTargets,
    /// egui's context.
    pub egui_ctx: egui::Context,
    /// egui's view of the window's events.
    pub egui_state: egui_winit::State,
    /// egui's wgpu renderer.
    pub egui_renderer: egui_wgpu::Renderer,
}

/// The UI of one frame, tessellated, ready to encode.
pub struct PaintedUi {
    /// The triangles.
    pub jobs: Vec<egui::ClippedPrimitive>,
    /// The surface's size and scale.
    pub screen: egui_wgpu::ScreenDescriptor,
    /// Textures to free once the frame is submitted.
    pub free: Vec<egui::TextureId>,
}

impl Gfx {
    /// Opens the window (fullscreen if asked), the surface on the GPU, the renderer with
    /// `track` and egui.
    pub fn open(
        event_loop: &ActiveEventLoop,
        opts: &PlayOptions,
        settings: &Settings,
        track: &Track,
        airframe: &Airframe,
    ) -> Result<Self, GameError> {
        let mut attrs = Window::default_attributes()
            .with_title("GazeRace")
            .with_inner_size(winit::dpi::LogicalSize::new(1280.0, 720.0))
            .with_min_inner_size(winit::dpi::LogicalSize::new(320.0, 240.0));
        if opts.fullscreen {
            attrs = attrs.with_fullscreen(Some(Fullscreen::Borderless(None)));
        }
        let window = Arc::new(
            event_loop
                .create_window(attrs)
                .map_err(|e| GameError::Window(e.to_string()))?,
        );
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle_from_env(
                Box::new(event_loop.owned_display_handle()),
            ));
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| GameError::Window(format!("no surface for the window: {e}")))?;
        let gpu = pollster::block_on(GpuContext::with_instance(instance, Some(&surface)))?;
        let caps = surface.get_capabilities(&gpu.adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| GameError::Window("the surface offers no format".into()))?;
        let size = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: present_mode(settings),
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
            color_space: wgpu::SurfaceColorSpace::default(),
        };
        surface.configure(&gpu.device, &config);
        let samples = gpu.msaa_samples(format);
        let renderer = Renderer::new(&gpu, format, samples, track, airframe)?;
        let targets = RenderTargets::new(
            &gpu.device,
            &renderer,
            UVec2::new(config.width, config.height),
        );
        let egui_ctx = egui::Context::default();
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.device.limits().max_texture_dimension_2d as usize),
        );
        let egui_renderer =
            egui_wgpu::Renderer::new(&gpu.device, format, egui_wgpu::RendererOptions::default());
        eprintln!("gazerace: rendering on {}", gpu.describe());
        Ok(Self {
            window,
            gpu,
            surface,
            config,
            renderer,
            targets,
            egui_ctx,
            egui_state,
            egui_renderer,
        })
    }

    /// The surface's size, px.
    pub fn size(&self) -> UVec2 {
        UVec2::new(self.config.width, self.config.height)
    }

    /// Follows the window to a new size: the surface and the render targets.
    pub fn resize(&mut self, width: u32, height: u32) {
        self.config.width = width.max(1);
        self.config.height = height.max(1);
        self.surface.configure(&self.gpu.device, &self.config);
        self.targets = RenderTargets::new(&self.gpu.device, &self.renderer, self.size());
    }

    /// Presents with or without vsync as `settings` say.
    pub fn follow_settings(&mut self, settings: &Settings) {
        self.config.present_mode = present_mode(settings);
        self.surface.configure(&self.gpu.device, &self.config);
    }

    /// The surface texture to draw this frame into; `None` (skip the frame) when there is
    /// none (minimised, or resized under us: the surface is configured again).
    pub fn acquire(&mut self) -> Option<wgpu::SurfaceTexture> {
        match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => Some(t),
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.gpu.device, &self.config);
                None
            }
            _ => None,
        }
    }

    /// Tessellates egui's output, uploads its new textures and hands the platform output
    /// (cursor, clipboard) to the window.
    pub fn paint_ui(&mut self, mut full: egui::FullOutput) -> PaintedUi {
        self.egui_state
            .handle_platform_output(&self.window, std::mem::take(&mut full.platform_output));
        let jobs = self
            .egui_ctx
            .tessellate(std::mem::take(&mut full.shapes), full.pixels_per_point);
        let size = self.size();
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [size.x, size.y],
            pixels_per_point: full.pixels_per_point,
        };
        for (id, deltas) in full.textures_delta.set.drain() {
            for d in &deltas {
                self.egui_renderer
                    .update_texture(&self.gpu.device, &self.gpu.queue, id, d);
            }
        }
        PaintedUi {
            jobs,
            screen,
            free: full.textures_delta.free.drain().collect(),
        }
    }

    /// Records the frame into `view`: the prepared scene (or a clear when `scene` is false),
    /// then the UI over it. Returns the command buffers to submit, egui's first.
    pub fn encode(
        &mut self,
        view: &wgpu::TextureView,
        scene: bool,
        ui: &PaintedUi,
    ) -> Vec<wgpu::CommandBuffer> {
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        if scene {
            self.renderer.encode(&mut encoder, &self.targets, view);
        } else {
            clear(&mut encoder, view);
        }
        let mut buffers = self.egui_renderer.update_buffers(
            &self.gpu.device,
            &self.gpu.queue,
            &mut encoder,
            &ui.jobs,
            &ui.screen,
        );
        egui_pass(
            &self.egui_renderer,
            &mut encoder,
            view,
            &ui.jobs,
            &ui.screen,
        );
        buffers.push(encoder.finish());
        buffers
    }

    /// Frees the textures egui no longer uses (after the frame was submitted).
    pub fn free_textures(&mut self, ui: &PaintedUi) {
        for id in &ui.free {
            self.egui_renderer.free_texture(id);
        }
    }

    /// Draws this frame (the prepared scene and `ui`) once more into a texture and writes it
    /// to `path` as PNG.
    pub fn screenshot(&self, path: &Path, ui: &PaintedUi) -> Result<(), GameError> {
        let mut target = OffscreenTarget::new(&self.gpu, &self.renderer, self.size())?;
        let mut image = Image::default();
        target.render_prepared(
            &self.gpu,
            &self.renderer,
            Some(&mut image),
            |encoder, view| {
                egui_pass(&self.egui_renderer, encoder, view, &ui.jobs, &ui.screen);
            },
        )?;
        save_png(path, &image)?;
        eprintln!("gazerace: screenshot written to {}", path.display());
        Ok(())
    }
}

fn present_mode(s: &Settings) -> wgpu::PresentMode {
    if s.vsync {
        wgpu::PresentMode::AutoVsync
    } else {
        wgpu::PresentMode::AutoNoVsync
    }
}

fn clear(encoder: &mut wgpu::CommandEncoder, view: &wgpu::TextureView) {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("clear"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color {
                    r: 0.05,
                    g: 0.06,
                    b: 0.08,
                    a: 1.0,
                }),
                store: wgpu::StoreOp::Store,
            },
        })],
        ..Default::default()
    });
}

fn egui_pass(
    renderer: &egui_wgpu::Renderer,
    encoder: &mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
    jobs: &[egui::ClippedPrimitive],
    screen: &egui_wgpu::ScreenDescriptor,
) {
    let mut pass = encoder
        .begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("egui"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                },
            })],
            ..Default::default()
        })
        .forget_lifetime();
    renderer.render(&mut pass, jobs, screen);
}
