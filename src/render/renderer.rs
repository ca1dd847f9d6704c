//! The long-lived renderer: pipelines, the static track mesh, the drone mesh and per-frame
//! buffers, all created up front. A frame is two calls: [`Renderer::prepare`] writes the frame's
//! data into those buffers, [`Renderer::encode`] records one render pass.

use super::camera::Camera;
use super::gpu::{DEPTH_FORMAT, GpuContext};
use super::gpu_mesh::{GpuMesh, bind_uniform, uniform_layout};
use super::mesh::{Vertex, drone_mesh, srgb, world_mesh};
use super::ribbon::{MAX_RIBBON_POINTS, RibbonVertex, push_ribbon};
use super::{RenderError, shader_source};
use crate::airframe::Airframe;
use crate::scene::{DronePose, GateLook};
use crate::track::Track;
use glam::{Mat4, UVec2, Vec3};
use std::ops::Range;
use wgpu::util::DeviceExt;

/// The most gates a track may have and still get per-gate colours (the uniform palette size;
/// must match `gate_colors` in `shaders/globals.wgsl`).
pub const MAX_GATES: usize = 64;

/// How a gate's look is drawn: its colour (sRGB, 0–1) and emission (0 = lit only, 1 =
/// full-bright).
pub fn gate_color(look: GateLook) -> ([f32; 3], f32) {
    match look {
        GateLook::Upcoming => ([0.95, 0.42, 0.08], 0.15),
        GateLook::Next => ([1.0, 0.86, 0.1], 0.65),
        GateLook::Passed => ([0.25, 0.72, 0.35], 0.1),
        GateLook::Missed => ([0.85, 0.1, 0.12], 0.3),
    }
}

/// Fog distances, m: the grid fades into the horizon colour between them.
const FOG_START_M: f32 = 90.0;
const FOG_END_M: f32 = 380.0;

/// Uniform data shared by all pipelines (`Globals` in `shaders/globals.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Globals {
    view_proj: [[f32; 4]; 4],
    inv_view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    sun_dir: [f32; 4],
    bounds_min: [f32; 4],
    bounds_max: [f32; 4],
    fog: [f32; 4],
    sky_horizon: [f32; 4],
    sky_zenith: [f32; 4],
    flags: [f32; 4],
    gate_colors: [[f32; 4]; MAX_GATES],
}

/// Per-object uniform (`Object` in `shaders/world.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct ObjectUniform {
    model: [[f32; 4]; 4],
    rotors: [[f32; 4]; 4],
}

/// The draw data of one frame. Borrowed: the renderer copies what it needs into its buffers.
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    /// The camera.
    pub camera: &'a Camera,
    /// The drone to draw, or `None` (the FPV view does not show its own airframe).
    pub drone: Option<DronePose>,
    /// How each gate looks, one per track gate (missing entries look `Upcoming`).
    pub gates: &'a [GateLook],
    /// The live trajectory, oldest first, m.
    pub trail: &'a [Vec3],
    /// A second trajectory (a replay's ghost), m.
    pub ghost: &'a [Vec3],
}

/// Colour targets that go with one output size: the MSAA colour buffer (when sampling) and the
/// depth buffer. Recreate on resize.
pub struct RenderTargets {
    size: UVec2,
    msaa_view: Option<wgpu::TextureView>,
    depth_view: wgpu::TextureView,
}

impl RenderTargets {
    /// Targets of `size` for `renderer`'s format and sample count.
    pub fn new(device: &wgpu::Device, renderer: &Renderer, size: UVec2) -> Self {
        let extent = wgpu::Extent3d {
            width: size.x.max(1),
            height: size.y.max(1),
            depth_or_array_layers: 1,
        };
        let make = |label, format| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: extent,
                    mip_level_count: 1,
                    sample_count: renderer.sample_count,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&wgpu::TextureViewDescriptor::default())
        };
        Self {
            size,
            msaa_view: (renderer.sample_count > 1).then(|| make("msaa colour", renderer.format)),
            depth_view: make("depth", DEPTH_FORMAT),
        }
    }

    /// The size these targets were made for, px.
    pub fn size(&self) -> UVec2 {
        self.size
    }
}

/// Long-lived GPU state for drawing one track. Invariants: the world buffers hold the current
/// track's mesh; per-frame buffers have fixed capacity and are only written, never resized.
pub struct Renderer {
    format: wgpu::TextureFormat,
    sample_count: u32,
    world_pipeline: wgpu::RenderPipeline,
    sky_pipeline: wgpu::RenderPipeline,
    ribbon_pipeline: wgpu::RenderPipeline,
    globals_buffer: wgpu::Buffer,
    globals_group: wgpu::BindGroup,
    object_layout: wgpu::BindGroupLayout,
    world_object: wgpu::BindGroup,
    drone_buffer: wgpu::Buffer,
    drone_object: wgpu::BindGroup,
    world: GpuMesh,
    drone: GpuMesh,
    ribbon_buffer: wgpu::Buffer,
    ribbon_scratch: Vec<RibbonVertex>,
    trail_range: Range<u32>,
    ghost_range: Range<u32>,
    draw_drone: bool,
    rotor_hubs: [Vec3; 4],
    globals: Globals,
}

fn vec4(v: Vec3, w: f32) -> [f32; 4] {
    v.extend(w).to_array()
}

struct PipelineSpec<'a> {
    shader: &'a str,
    buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    topology: wgpu::PrimitiveTopology,
    cull: Option<wgpu::Face>,
    depth_write: bool,
    depth_compare: wgpu::CompareFunction,
    blend: Option<wgpu::BlendState>,
}

impl Renderer {
    /// Creates pipelines and uploads `track`'s and `airframe`'s meshes, for colour targets of
    /// `format` with `sample_count` samples (1 or 4: see [`GpuContext::msaa_samples`]).
    pub fn new(
        gpu: &GpuContext,
        format: wgpu::TextureFormat,
        sample_count: u32,
        track: &Track,
        airframe: &Airframe,
    ) -> Result<Self, RenderError> {
        let device = &gpu.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let globals_layout = uniform_layout(
            device,
            "globals",
            wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
        );
        let object_layout = uniform_layout(device, "object", wgpu::ShaderStages::VERTEX);
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene"),
            bind_group_layouts: &[Some(&globals_layout), Some(&object_layout)],
            immediate_size: 0,
        });
        let pipeline = |spec: PipelineSpec| {
            let source = shader_source(spec.shader).expect("shader files are compiled in");
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(spec.shader),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            });
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(spec.shader),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: spec.buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology: spec.topology,
                    front_face: wgpu::FrontFace::Ccw,
                    cull_mode: spec.cull,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(spec.depth_write),
                    depth_compare: Some(spec.depth_compare),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: sample_count,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend: spec.blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let world_pipeline = pipeline(PipelineSpec {
            shader: "world.wgsl",
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x3, 3 => Uint32],
            })],
            topology: wgpu::PrimitiveTopology::TriangleList,
            cull: Some(wgpu::Face::Back),
            depth_write: true,
            depth_compare: wgpu::CompareFunction::Less,
            blend: None,
        });
        let sky_pipeline = pipeline(PipelineSpec {
            shader: "sky.wgsl",
            buffers: &[],
            topology: wgpu::PrimitiveTopology::TriangleList,
            cull: None,
            depth_write: false,
            depth_compare: wgpu::CompareFunction::LessEqual,
            blend: None,
        });
        let ribbon_pipeline = pipeline(PipelineSpec {
            shader: "ribbon.wgsl",
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<RibbonVertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4],
            })],
            topology: wgpu::PrimitiveTopology::TriangleStrip,
            cull: None,
            depth_write: false,
            depth_compare: wgpu::CompareFunction::Less,
            blend: Some(wgpu::BlendState::ALPHA_BLENDING),
        });

        let globals_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let globals_group = bind_uniform(device, &globals_layout, &globals_buffer);
        let identity = ObjectUniform {
            model: Mat4::IDENTITY.to_cols_array_2d(),
            rotors: [[0.0; 4]; 4],
        };
        let world_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("world object"),
            contents: bytemuck::bytes_of(&identity),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let world_object = bind_uniform(device, &object_layout, &world_buffer);
        let drone_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("drone object"),
            contents: bytemuck::bytes_of(&identity),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let drone_object = bind_uniform(device, &object_layout, &drone_buffer);
        // Two ribbons, two vertices per point; decimation may add the last point once more.
        let ribbon_capacity = 2 * 2 * (MAX_RIBBON_POINTS + 1);
        let ribbon_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ribbons"),
            size: (ribbon_capacity * std::mem::size_of::<RibbonVertex>()) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let drone = GpuMesh::upload(device, "drone", &drone_mesh(airframe));
        let world = GpuMesh::upload(device, "world", &world_mesh(track));
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu(e.to_string()));
        }
        let mut renderer = Self {
            format,
            sample_count,
            world_pipeline,
            sky_pipeline,
            ribbon_pipeline,
            globals_buffer,
            globals_group,
            object_layout,
            world_object,
            drone_buffer,
            drone_object,
            world,
            drone,
            ribbon_buffer,
            ribbon_scratch: Vec::with_capacity(ribbon_capacity),
            trail_range: 0..0,
            ghost_range: 0..0,
            draw_drone: false,
            rotor_hubs: airframe.rotor_positions(),
            globals: bytemuck::Zeroable::zeroed(),
        };
        renderer.set_track(gpu, track)?;
        Ok(renderer)
    }

    /// Replaces the static world with `track`'s (after a reload); pipelines are kept.
    pub fn set_track(&mut self, gpu: &GpuContext, track: &Track) -> Result<(), RenderError> {
        if track.gates.len() > MAX_GATES {
            return Err(RenderError::TooManyGates {
                gates: track.gates.len(),
                max: MAX_GATES,
            });
        }
        self.world = GpuMesh::upload(&gpu.device, "world", &world_mesh(track));
        let g = &mut self.globals;
        g.bounds_min = vec4(Vec3::from(track.bounds.min), 0.0);
        g.bounds_max = vec4(Vec3::from(track.bounds.max), 0.0);
        g.fog = [FOG_START_M, FOG_END_M, track.bounds.ground_z(), 0.0];
        g.sun_dir = vec4(Vec3::new(0.35, -0.45, 0.82).normalize(), 0.0);
        let sky = |c: [f32; 3]| [c[0], c[1], c[2], 1.0];
        g.sky_horizon = sky(srgb(0.78, 0.85, 0.93));
        g.sky_zenith = sky(srgb(0.27, 0.47, 0.80));
        Ok(())
    }

    /// The colour format the pipelines draw into.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// MSAA samples per pixel.
    pub fn sample_count(&self) -> u32 {
        self.sample_count
    }

    /// Writes one frame's data into the renderer's buffers. Allocates nothing.
    pub fn prepare(&mut self, queue: &wgpu::Queue, frame: &Frame) {
        let cam = frame.camera;
        let vp = cam.view_proj();
        let g = &mut self.globals;
        g.view_proj = vp.to_cols_array_2d();
        g.inv_view_proj = vp.inverse().to_cols_array_2d();
        g.eye = vec4(cam.eye, 0.0);
        g.flags = [if cam.orthographic() { 1.0 } else { 0.0 }, 0.0, 0.0, 0.0];
        for (i, slot) in g.gate_colors.iter_mut().enumerate() {
            let (c, emission) = gate_color(frame.gates.get(i).copied().unwrap_or_default());
            let lin = srgb(c[0], c[1], c[2]);
            *slot = [lin[0], lin[1], lin[2], emission];
        }
        queue.write_buffer(&self.globals_buffer, 0, bytemuck::bytes_of(&self.globals));

        self.draw_drone = frame.drone.is_some();
        if let Some(d) = frame.drone {
            let mut rotors = [[0.0; 4]; 4];
            for (r, slot) in rotors.iter_mut().enumerate() {
                *slot = vec4(self.rotor_hubs[r], d.rotor_angles_rad[r]);
            }
            let object = ObjectUniform {
                model: Mat4::from_rotation_translation(d.attitude, d.position).to_cols_array_2d(),
                rotors,
            };
            queue.write_buffer(&self.drone_buffer, 0, bytemuck::bytes_of(&object));
        }

        self.ribbon_scratch.clear();
        let trail_color = [0.1, 0.85, 1.0, 0.85];
        let ghost_color = [1.0, 0.25, 0.85, 0.6];
        self.trail_range = push_ribbon(&mut self.ribbon_scratch, frame.trail, cam, trail_color);
        self.ghost_range = push_ribbon(&mut self.ribbon_scratch, frame.ghost, cam, ghost_color);
        if !self.ribbon_scratch.is_empty() {
            queue.write_buffer(
                &self.ribbon_buffer,
                0,
                bytemuck::cast_slice(&self.ribbon_scratch),
            );
        }
    }

    /// Records the scene pass: clears, draws into `targets` and resolves into `output` (a view
    /// of a texture in [`Renderer::format`] with the targets' size).
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        targets: &RenderTargets,
        output: &wgpu::TextureView,
    ) {
        let (view, resolve_target) = match &targets.msaa_view {
            Some(msaa) => (msaa, Some(output)),
            None => (output, None),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            ..Default::default()
        });
        pass.set_bind_group(0, &self.globals_group, &[]);
        pass.set_pipeline(&self.world_pipeline);
        pass.set_bind_group(1, &self.world_object, &[]);
        self.world.draw(&mut pass);
        if self.draw_drone {
            pass.set_bind_group(1, &self.drone_object, &[]);
            self.drone.draw(&mut pass);
        }
        pass.set_pipeline(&self.sky_pipeline);
        pass.draw(0..3, 0..1);
        if !self.ribbon_scratch.is_empty() {
            pass.set_pipeline(&self.ribbon_pipeline);
            pass.set_vertex_buffer(0, self.ribbon_buffer.slice(..));
            for range in [&self.trail_range, &self.ghost_range] {
                if range.end - range.start >= 4 {
                    pass.draw(range.clone(), 0..1);
                }
            }
        }
    }

    /// The layout of per-object uniforms (for other passes drawing with these pipelines).
    pub fn object_layout(&self) -> &wgpu::BindGroupLayout {
        &self.object_layout
    }
}
