//! Opening a wgpu device, with or without a window.

use super::RenderError;

/// Depth buffer format of every render target.
pub(crate) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// A wgpu instance, adapter, device and queue: one per program.
pub struct GpuContext {
    /// The instance (surfaces are created from it).
    pub instance: wgpu::Instance,
    /// The adapter in use.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

impl GpuContext {
    /// A device with no surface, for off-screen rendering. Backends come from `WGPU_BACKEND`
    /// (`vulkan`, `gl`, ...) when set, else Vulkan, Metal, DX12 and GL; with no GPU, Vulkan
    /// finds lavapipe and GL finds EGL/llvmpipe.
    pub fn headless() -> Result<Self, RenderError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        pollster::block_on(Self::with_instance(instance, None))
    }

    /// A device on `instance` that can present to `surface` when given.
    pub async fn with_instance(
        instance: wgpu::Instance,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Self, RenderError> {
        let backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all());
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: surface,
                ..Default::default()
            })
            .await
            .map_err(|_| RenderError::NoAdapter {
                backends: format!("{backends:?}"),
            })?;
        let info = adapter.get_info();
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("gazerace"),
                required_limits: wgpu::Limits::default().using_resolution(adapter.limits()),
                ..Default::default()
            })
            .await
            .map_err(|source| RenderError::Device {
                adapter: info.name.clone(),
                source,
            })?;
        Ok(Self {
            instance,
            adapter,
            device,
            queue,
        })
    }

    /// A one-line description of the adapter: name, backend and device type.
    pub fn describe(&self) -> String {
        let i = self.adapter.get_info();
        format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type)
    }

    /// The default MSAA sample count: 4 where `format` and the depth format support it on a
    /// real GPU; 1 on a software rasteriser (lavapipe, llvmpipe), where 4× costs 2.5× the frame
    /// time (see the README's render figures). Callers can still ask for 4 explicitly.
    pub fn msaa_samples(&self, format: wgpu::TextureFormat) -> u32 {
        if self.adapter.get_info().device_type == wgpu::DeviceType::Cpu {
            return 1;
        }
        let ok = |f| {
            self.adapter
                .get_texture_format_features(f)
                .flags
                .sample_count_supported(4)
        };
        if ok(format) && ok(DEPTH_FORMAT) { 4 } else { 1 }
    }
}
