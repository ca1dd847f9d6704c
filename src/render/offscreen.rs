//! Rendering into a texture and reading it back: `gazerace render`, `bench --frames` and
//! `bench --render`, and the tests. Works with no GPU on lavapipe or EGL/llvmpipe.

use super::RenderError;
use super::gpu::GpuContext;
use super::renderer::{Frame, RenderTargets, Renderer};
use glam::UVec2;
use std::path::Path;

/// An 8-bit RGBA image, sRGB, rows top to bottom with no padding.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Image {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// `width × height × 4` bytes.
    pub rgba: Vec<u8>,
}

impl Image {
    /// The pixel at (x, y), or `None` outside the image.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = ((y * self.width + x) * 4) as usize;
        Some([
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ])
    }
}

/// Writes an image as PNG, creating the folder it goes in.
pub fn save_png(path: &Path, image: &Image) -> Result<(), RenderError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| RenderError::Image {
            path: path.to_owned(),
            source: image::ImageError::IoError(e),
        })?;
    }
    image::save_buffer(
        path,
        &image.rgba,
        image.width,
        image.height,
        image::ExtendedColorType::Rgba8,
    )
    .map_err(|source| RenderError::Image {
        path: path.to_owned(),
        source,
    })
}

/// An off-screen colour texture of one size with its depth/MSAA targets and a readback buffer.
pub struct OffscreenTarget {
    size: UVec2,
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    targets: RenderTargets,
    readback: wgpu::Buffer,
    padded_row_bytes: u32,
    bgra: bool,
}

impl OffscreenTarget {
    /// The colour format of headless images (sRGB, so read-back bytes are display values).
    pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

    /// A target of `size` px in `renderer`'s format (RGBA or BGRA, 8 bits: a window's surface
    /// format works, for screenshots).
    pub fn new(gpu: &GpuContext, renderer: &Renderer, size: UVec2) -> Result<Self, RenderError> {
        let max = gpu.device.limits().max_texture_dimension_2d;
        if size.x == 0 || size.y == 0 || size.x > max || size.y > max {
            return Err(RenderError::BadSize {
                width: size.x,
                height: size.y,
                max,
            });
        }
        let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("offscreen colour"),
            size: wgpu::Extent3d {
                width: size.x,
                height: size.y,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: renderer.format(),
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row_bytes = (size.x * 4).div_ceil(align) * align;
        let readback = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: (padded_row_bytes * size.y) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Ok(Self {
            size,
            texture,
            view,
            targets: RenderTargets::new(&gpu.device, renderer, size),
            readback,
            padded_row_bytes,
            bgra: matches!(
                renderer.format(),
                wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
            ),
        })
    }

    /// The image size, px.
    pub fn size(&self) -> UVec2 {
        self.size
    }

    /// Renders `frame`. With `readback`, waits for the GPU and copies the pixels into it
    /// (reusing its allocation); without, only submits (call [`OffscreenTarget::wait`] to finish).
    pub fn render(
        &mut self,
        gpu: &GpuContext,
        renderer: &mut Renderer,
        frame: &Frame,
        readback: Option<&mut Image>,
    ) -> Result<(), RenderError> {
        renderer.prepare(&gpu.queue, frame);
        self.render_prepared(gpu, renderer, readback, |_, _| {})
    }

    /// Like [`OffscreenTarget::render`] for a renderer already prepared for this frame, with
    /// `overlay` recording more passes onto the image (a HUD) before it is read back.
    pub fn render_prepared(
        &mut self,
        gpu: &GpuContext,
        renderer: &Renderer,
        readback: Option<&mut Image>,
        overlay: impl FnOnce(&mut wgpu::CommandEncoder, &wgpu::TextureView),
    ) -> Result<(), RenderError> {
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("offscreen"),
            });
        renderer.encode(&mut encoder, &self.targets, &self.view);
        overlay(&mut encoder, &self.view);
        if readback.is_some() {
            encoder.copy_texture_to_buffer(
                self.texture.as_image_copy(),
                wgpu::TexelCopyBufferInfo {
                    buffer: &self.readback,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(self.padded_row_bytes),
                        rows_per_image: Some(self.size.y),
                    },
                },
                wgpu::Extent3d {
                    width: self.size.x,
                    height: self.size.y,
                    depth_or_array_layers: 1,
                },
            );
        }
        gpu.queue.submit([encoder.finish()]);
        let Some(image) = readback else {
            return Ok(());
        };
        let slice = self.readback.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        self.wait(gpu)?;
        {
            let mapped = slice
                .get_mapped_range()
                .map_err(|e| RenderError::Gpu(format!("readback: {e}")))?;
            let row = (self.size.x * 4) as usize;
            image.width = self.size.x;
            image.height = self.size.y;
            image.rgba.clear();
            for y in 0..self.size.y as usize {
                let start = y * self.padded_row_bytes as usize;
                image.rgba.extend_from_slice(&mapped[start..start + row]);
            }
            if self.bgra {
                for px in image.rgba.chunks_exact_mut(4) {
                    px.swap(0, 2);
                }
            }
        }
        self.readback.unmap();
        Ok(())
    }

    /// Blocks until the GPU has finished all submitted work.
    pub fn wait(&self, gpu: &GpuContext) -> Result<(), RenderError> {
        gpu.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| RenderError::Gpu(format!("poll: {e}")))
    }
}
