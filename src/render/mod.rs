//! Offscreen wgpu renderer: a [`Scene`] of meshes in, an RGBA8 image out. No window system.
//!
//! The adapter is a real GPU when there is one, else Mesa's software Vulkan (lavapipe), else GL
//! through EGL (llvmpipe); `BOOMSIM_FORCE_CPU=1` or [`AdapterChoice::Cpu`] picks the CPU
//! adapter first (tests do, so they see the same pixels everywhere). Each frame: a sun shadow
//! map, the sky, the lit meshes into colour + depth (MSAA 1 or 4, resolved), overlays again
//! faintly where solids hide them, a padded-row readback, then the 2D overlay (text panel,
//! labels, colour bar) rasterised on the CPU.
//!
//! - [`gpu`]: the version-sensitive wgpu calls (adapter, device, targets, readback).
//! - [`pipeline`]: shaders and passes.
//! - [`text`]: the CPU overlay.

pub mod gpu;
pub mod pipeline;
pub mod text;

pub use gpu::{AdapterChoice, AdapterSummary};

use image::RgbaImage;

use crate::scene::Scene;

/// Why a renderer could not be made or a frame not drawn.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No Vulkan or GL adapter at all: the message says which driver to install.
    #[error("no graphics adapter found. On Debian/Ubuntu install Mesa's software Vulkan driver: `sudo apt-get install libvulkan1 mesa-vulkan-drivers` (or, for the GL fallback, `libegl1 libgl1-mesa-dri`); with a GPU, install its Vulkan driver")]
    NoAdapter,
    /// The adapter was found but refused a device.
    #[error("could not open a device on adapter {adapter}: {message}")]
    Device {
        /// The adapter's name.
        adapter: String,
        /// wgpu's reason.
        message: String,
    },
    /// The frame size is outside what the adapter can draw.
    #[error("render.width_px/height_px = {width}x{height} is outside 16..{max} on this adapter")]
    Size {
        /// Frame width asked for (px).
        width: u32,
        /// Frame height asked for (px).
        height: u32,
        /// The adapter's largest texture side (px).
        max: u32,
    },
    /// An MSAA sample count other than 1 or 4.
    #[error("render.msaa = {0} is not supported: use 1 or 4")]
    Msaa(u32),
    /// Mapping the readback buffer failed (the device was lost, ...).
    #[error("reading the frame back from the GPU failed: {0}")]
    Readback(String),
    /// An embedded font did not parse (a broken build).
    #[error("embedded font failed to load: {0}")]
    Font(String),
}

/// Frame size and quality, fixed for a renderer's life.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RenderOptions {
    /// Frame width (px), 16 to the adapter's largest texture side.
    pub width_px: u32,
    /// Frame height (px), 16 to the adapter's largest texture side.
    pub height_px: u32,
    /// 1 or 4.
    pub msaa: u32,
    /// Which adapter to open.
    pub adapter: AdapterChoice,
}

/// A frame submitted with [`Renderer::submit`], to be read with [`Renderer::collect`].
#[must_use]
pub struct Pending {
    slot: usize,
    index: wgpu::SubmissionIndex,
}

/// An offscreen renderer of one frame size: an open device, its targets, pipelines and fonts.
/// Draws [`Scene`]s into RGBA8 images, one or two frames in flight.
pub struct Renderer {
    next_slot: usize,
    gpu: gpu::Gpu,
    targets: gpu::Targets,
    pipelines: pipeline::Pipelines,
    main_bind: wgpu::BindGroup,
    fonts: text::Fonts,
}

impl Renderer {
    /// Opens the adapter `opts.adapter` picks and builds the targets and pipelines; refuses an
    /// MSAA other than 1 or 4 and a size outside 16 to the adapter's largest texture side.
    pub fn new(opts: RenderOptions) -> Result<Self, RenderError> {
        if opts.msaa != 1 && opts.msaa != 4 {
            return Err(RenderError::Msaa(opts.msaa));
        }
        let gpu = gpu::open(opts.adapter)?;
        let max = gpu.device.limits().max_texture_dimension_2d;
        let ok = |v: u32| (16..=max).contains(&v);
        if !ok(opts.width_px) || !ok(opts.height_px) {
            return Err(RenderError::Size {
                width: opts.width_px,
                height: opts.height_px,
                max,
            });
        }
        let targets = gpu::Targets::new(&gpu.device, opts.width_px, opts.height_px, opts.msaa);
        let pipelines = pipeline::Pipelines::new(&gpu.device, opts.msaa);
        let main_bind = pipelines.main_bind(&gpu.device, &targets);
        Ok(Self {
            next_slot: 0,
            gpu,
            targets,
            pipelines,
            main_bind,
            fonts: text::Fonts::load()?,
        })
    }

    /// The adapter in use.
    pub fn adapter(&self) -> &AdapterSummary {
        &self.gpu.summary
    }

    /// The frame size (px): `(width, height)`.
    pub fn size(&self) -> (u32, u32) {
        (self.targets.width, self.targets.height)
    }

    /// Starts drawing the 3D part of `scene` and returns at once, so that the caller can
    /// prepare the next frame meanwhile. At most two frames may be pending: collect the older
    /// before submitting a third.
    pub fn submit(&mut self, scene: &Scene) -> Pending {
        let slot = self.next_slot;
        self.next_slot = 1 - slot;
        let index = self.pipelines.draw(
            &self.gpu.device,
            &self.gpu.queue,
            &self.targets,
            &self.main_bind,
            scene,
            slot,
        );
        Pending { slot, index }
    }

    /// Waits for a submitted frame and reads it back (without the 2D overlay).
    pub fn collect(&mut self, pending: Pending) -> Result<RgbaImage, RenderError> {
        let bytes = self
            .targets
            .read(&self.gpu.device, pending.slot, pending.index)?;
        RgbaImage::from_raw(self.targets.width, self.targets.height, bytes)
            .ok_or_else(|| RenderError::Readback("frame has the wrong size".into()))
    }

    /// Draws the 3D part of `scene` and reads it back, without the 2D overlay.
    pub fn render_3d(&mut self, scene: &Scene) -> Result<RgbaImage, RenderError> {
        let pending = self.submit(scene);
        self.collect(pending)
    }

    /// Draws the 2D overlay of `scene` onto a frame from [`Renderer::render_3d`].
    pub fn draw_overlay(&self, img: &mut RgbaImage, scene: &Scene) {
        text::draw_overlay(img, &self.fonts, &scene.overlay, &scene.camera);
    }

    /// Draws an overlay seen by `camera` onto a frame (for frames collected later).
    pub(crate) fn draw_overlay_parts(
        &self,
        img: &mut RgbaImage,
        overlay: &crate::scene::Overlay,
        camera: &crate::scene::Camera,
    ) {
        text::draw_overlay(img, &self.fonts, overlay, camera);
    }

    /// Draws `scene` with its overlay.
    pub fn render(&mut self, scene: &Scene) -> Result<RgbaImage, RenderError> {
        let mut img = self.render_3d(scene)?;
        text::draw_overlay(&mut img, &self.fonts, &scene.overlay, &scene.camera);
        Ok(img)
    }
}
