//! Every wgpu call that changed between versions lives here (written against wgpu 30.0.2):
//! instance and adapter selection, device creation, offscreen colour/depth/resolve targets,
//! and the padded-row readback (`copy_texture_to_buffer`, `map_async`, `poll`).

use super::RenderError;

/// Environment variable that forces the CPU (software) adapter when set to `1`/`true`.
pub(crate) const FORCE_CPU_ENV: &str = "BOOMSIM_FORCE_CPU";

/// Which adapter to prefer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AdapterChoice {
    /// A real GPU if there is one, else the CPU adapter (or `BOOMSIM_FORCE_CPU=1` to force it).
    #[default]
    Auto,
    /// The CPU adapter (lavapipe, llvmpipe) first: same pixels everywhere, used by tests.
    Cpu,
}

impl AdapterChoice {
    /// The choice of a `--cpu` flag (or `cpu=True`): the CPU adapter when set, else `Auto`.
    pub fn cpu_if(cpu: bool) -> Self {
        if cpu {
            Self::Cpu
        } else {
            Self::Auto
        }
    }
}

/// The adapter a frame was drawn on, for the log and `run.json`.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct AdapterSummary {
    /// The adapter's name (`llvmpipe (LLVM ...)`, a GPU's model).
    pub name: String,
    /// The graphics API: `Vulkan` or `Gl`.
    pub backend: String,
    /// `Cpu`, `DiscreteGpu`, `IntegratedGpu`, ...
    pub device_type: String,
    /// The driver's name, as the adapter reports it (may be empty).
    pub driver: String,
    /// The driver's version text, as the adapter reports it (may be empty).
    pub driver_info: String,
}

impl std::fmt::Display for AdapterSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ({}, {}, {} {})",
            self.name, self.backend, self.device_type, self.driver, self.driver_info
        )
    }
}

pub(crate) struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub summary: AdapterSummary,
}

fn force_cpu_from_env() -> bool {
    std::env::var(FORCE_CPU_ENV)
        .map(|v| matches!(v.trim().to_ascii_lowercase().as_str(), "1" | "true" | "yes"))
        .unwrap_or(false)
}

fn rank(t: wgpu::DeviceType, cpu_first: bool) -> u32 {
    use wgpu::DeviceType::*;
    match (t, cpu_first) {
        (Cpu, true) => 0,
        (DiscreteGpu, _) => 1,
        (IntegratedGpu, _) => 2,
        (VirtualGpu, _) => 3,
        (Cpu, false) => 4,
        (Other, _) => 5,
    }
}

fn backend_rank(b: wgpu::Backend) -> u32 {
    // Vulkan (lavapipe on a CPU-only machine) before GL (llvmpipe through EGL).
    match b {
        wgpu::Backend::Vulkan | wgpu::Backend::Metal | wgpu::Backend::Dx12 => 0,
        _ => 1,
    }
}

/// Opens a device on the best adapter for `choice`.
pub(crate) fn open(choice: AdapterChoice) -> Result<Gpu, RenderError> {
    let cpu_first = choice == AdapterChoice::Cpu || force_cpu_from_env();
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    if std::env::var("WGPU_BACKEND").is_err() {
        desc.backends = wgpu::Backends::VULKAN
            | wgpu::Backends::GL
            | wgpu::Backends::METAL
            | wgpu::Backends::DX12;
    }
    let instance = wgpu::Instance::new(desc);
    let mut adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
    adapters.sort_by_key(|a| {
        let info = a.get_info();
        (
            rank(info.device_type, cpu_first),
            backend_rank(info.backend),
        )
    });
    let adapter = adapters.into_iter().next().ok_or(RenderError::NoAdapter)?;
    let info = adapter.get_info();
    let summary = AdapterSummary {
        name: info.name.clone(),
        backend: format!("{:?}", info.backend),
        device_type: format!("{:?}", info.device_type),
        driver: info.driver.clone(),
        driver_info: info.driver_info.clone(),
    };
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("boomsim"),
        required_features: wgpu::Features::empty(),
        required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
        ..Default::default()
    }))
    .map_err(|e| RenderError::Device {
        adapter: summary.to_string(),
        message: e.to_string(),
    })?;
    Ok(Gpu {
        device,
        queue,
        summary,
    })
}

pub(crate) const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
pub(crate) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

fn texture(
    device: &wgpu::Device,
    label: &str,
    width: u32,
    height: u32,
    samples: u32,
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: samples,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// The offscreen targets of one frame size and sample count, and two readback buffers (one
/// frame can be read back while the next is drawn).
pub(crate) struct Targets {
    pub width: u32,
    pub height: u32,
    /// Multisampled colour (MSAA 4) or `None` (MSAA 1: draw straight into `resolve`).
    pub color_ms: Option<wgpu::TextureView>,
    pub resolve: wgpu::Texture,
    pub resolve_view: wgpu::TextureView,
    pub depth: wgpu::TextureView,
    pub shadow: wgpu::TextureView,
    readback: [wgpu::Buffer; 2],
    padded_row_bytes: u32,
}

pub(crate) const SHADOW_SIZE_PX: u32 = 1024;

impl Targets {
    pub fn new(device: &wgpu::Device, width: u32, height: u32, msaa: u32) -> Self {
        use wgpu::TextureUsages as U;
        let color_ms = (msaa > 1).then(|| {
            texture(
                device,
                "colour-ms",
                width,
                height,
                msaa,
                COLOR_FORMAT,
                U::RENDER_ATTACHMENT,
            )
            .create_view(&Default::default())
        });
        let resolve = texture(
            device,
            "colour",
            width,
            height,
            1,
            COLOR_FORMAT,
            // COPY_DST: the wheel close-up inset is copied in.
            U::RENDER_ATTACHMENT | U::COPY_SRC | U::COPY_DST,
        );
        let resolve_view = resolve.create_view(&Default::default());
        let depth = texture(
            device,
            "depth",
            width,
            height,
            msaa,
            DEPTH_FORMAT,
            U::RENDER_ATTACHMENT,
        )
        .create_view(&Default::default());
        let shadow = texture(
            device,
            "shadow",
            SHADOW_SIZE_PX,
            SHADOW_SIZE_PX,
            1,
            DEPTH_FORMAT,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
        )
        .create_view(&Default::default());
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row_bytes = (4 * width).div_ceil(align) * align;
        let readback = [0, 1].map(|_| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("readback"),
                size: padded_row_bytes as u64 * height as u64,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            })
        });
        Self {
            width,
            height,
            color_ms,
            resolve,
            resolve_view,
            depth,
            shadow,
            readback,
            padded_row_bytes,
        }
    }

    /// Where the colour pass draws and where it resolves to.
    pub(crate) fn color_attachment(
        &self,
        clear: wgpu::Color,
    ) -> wgpu::RenderPassColorAttachment<'_> {
        let (view, resolve_target) = match &self.color_ms {
            Some(ms) => (ms, Some(&self.resolve_view)),
            None => (&self.resolve_view, None),
        };
        wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(clear),
                store: wgpu::StoreOp::Store,
            },
        }
    }

    /// Records the copy of the resolved frame into readback buffer `slot` (0 or 1).
    pub(crate) fn encode_readback(&self, encoder: &mut wgpu::CommandEncoder, slot: usize) {
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.resolve,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback[slot],
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row_bytes),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d {
                width: self.width,
                height: self.height,
                depth_or_array_layers: 1,
            },
        );
    }

    /// Waits for submission `index` (which copied into `slot`), maps that buffer and returns
    /// tightly packed RGBA8 rows.
    pub fn read(
        &self,
        device: &wgpu::Device,
        slot: usize,
        index: wgpu::SubmissionIndex,
    ) -> Result<Vec<u8>, RenderError> {
        let buffer = &self.readback[slot];
        let slice = buffer.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(index),
                timeout: None,
            })
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let row = 4 * self.width as usize;
        let mut out = Vec::with_capacity(row * self.height as usize);
        {
            let view = slice
                .get_mapped_range()
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            for r in view.chunks(self.padded_row_bytes as usize) {
                out.extend_from_slice(&r[..row]);
            }
        }
        buffer.unmap();
        Ok(out)
    }
}

pub(crate) fn create_shader(
    device: &wgpu::Device,
    label: &str,
    source: &str,
) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}
