//! The wgpu renderer: the arena, the gates (coloured by race state, numbered), obstacles, the
//! start pad, the drone with spinning rotors, trajectory ribbons, and the FPV, chase and
//! top-down cameras — on a window's surface or off-screen with no GPU (lavapipe, GL/EGL).
//!
//! It draws data it is handed and changes nothing: what a moment looks like ([`crate::scene`])
//! is built by the run side, so this module flies nothing and imports nothing of the sim, the
//! pilots or the runs; nothing in the core depends on it.
//!
//! Shape (after rerun's `re_renderer`): a [`Renderer`] holds everything long-lived — pipelines,
//! the static track mesh, the drone mesh, uniform and ribbon buffers — created once per track.
//! A [`Frame`] is the per-frame draw data (camera, drone pose, gate looks, trails); preparing it
//! only writes into buffers allocated up front, so the hot path allocates nothing.

mod camera;
mod gpu;
mod gpu_mesh;
mod mesh;
mod offscreen;
mod renderer;
mod ribbon;
mod shoot;

pub use camera::{Camera, CameraKind, CameraSettings, UnknownCamera};
pub use gpu::GpuContext;
pub use mesh::{MeshData, Tag, Vertex, drone_mesh, world_mesh};
pub use offscreen::{Image, OffscreenTarget, save_png};
pub use renderer::{Frame, MAX_GATES, RenderTargets, Renderer, gate_color};
pub use ribbon::MAX_RIBBON_POINTS;
pub use shoot::Shooter;

use std::path::PathBuf;

/// The WGSL sources, by file name, as shipped in `shaders/`. Each pipeline's source is
/// `globals.wgsl` followed by its own file (see [`shader_source`]).
pub const SHADER_FILES: [(&str, &str); 4] = [
    ("globals.wgsl", include_str!("../../shaders/globals.wgsl")),
    ("world.wgsl", include_str!("../../shaders/world.wgsl")),
    ("sky.wgsl", include_str!("../../shaders/sky.wgsl")),
    ("ribbon.wgsl", include_str!("../../shaders/ribbon.wgsl")),
];

/// The pipelines' shader files (each is compiled with `globals.wgsl` in front).
pub const PIPELINE_SHADERS: [&str; 3] = ["world.wgsl", "sky.wgsl", "ribbon.wgsl"];

/// The complete WGSL of one pipeline: `globals.wgsl` then the named file. `None` for an unknown
/// name. The renderer and the naga test both build their sources here, so they check the same text.
pub fn shader_source(file: &str) -> Option<String> {
    let find = |name: &str| {
        SHADER_FILES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, s)| *s)
    };
    if file == "globals.wgsl" {
        return None;
    }
    Some(format!("{}\n{}", find("globals.wgsl")?, find(file)?))
}

/// What can go wrong when rendering.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter of the allowed backends could be opened.
    #[error(
        "no graphics adapter found (backends: {backends}). Off-screen rendering with no GPU needs \
         lavapipe (`apt-get install mesa-vulkan-drivers libvulkan1`) or EGL/llvmpipe \
         (`WGPU_BACKEND=gl`)"
    )]
    NoAdapter {
        /// The backends that were tried.
        backends: String,
    },
    /// The adapter refused to open a device.
    #[error("could not open a device on {adapter}: {source}")]
    Device {
        /// Adapter name.
        adapter: String,
        /// The wgpu error.
        source: wgpu::RequestDeviceError,
    },
    /// The GPU reported an error (a validation error is a bug in the renderer).
    #[error("GPU error: {0}")]
    Gpu(String),
    /// The track has more gates than the renderer colours individually.
    #[error("the track has {gates} gates; the renderer draws at most {max}")]
    TooManyGates {
        /// Gates in the track.
        gates: usize,
        /// [`MAX_GATES`].
        max: usize,
    },
    /// A size of zero or beyond the device's texture limit.
    #[error("image size {width}×{height} is not renderable (1..={max} px per side)")]
    BadSize {
        /// Requested width, px.
        width: u32,
        /// Requested height, px.
        height: u32,
        /// The device's maximum texture side, px.
        max: u32,
    },
    /// A folder for images could not be made.
    #[error("{path}: {source}")]
    Io {
        /// The folder.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Writing an image failed.
    #[error("cannot write {path}: {source}")]
    Image {
        /// The image path.
        path: PathBuf,
        /// The encoder or I/O error.
        source: image::ImageError,
    },
}
