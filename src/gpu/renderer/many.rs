//! [`Renderer::render_many`]: many views of one uploaded scene in one call. The views go in
//! batches: each batch is prepared at once into the layers of the renderer's layered targets
//! ([`RayCaster::prepare_views`](crate::RayCaster::prepare_views)), submitted together (split
//! only by the tests-per-submit bound) and read back in one copy per target. A batch holds as
//! many views as the device's limits (texture array layers, buffer size), the pixel bound and
//! [`Renderer::set_max_views_per_batch`] allow.

use std::time::Instant;

use super::{copy_out, read_frames, submit_views, RenderStats, Renderer};
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::frame_stack::FrameStack;
use crate::gpu::kit::{padded_row_bytes, scoped};
use crate::gpu::pass::{RenderOptions, Targets};
use crate::gpu::scene::GpuScene;

impl Renderer {
    /// Bounds the views of one batch of [`Renderer::render_many`] (at least 1; default: no
    /// bound beyond the device's limits and [`Renderer::max_image_pixels`] per batch).
    /// Smaller batches hold less memory; the results do not depend on it.
    pub fn set_max_views_per_batch(&mut self, n: u32) {
        self.max_views_per_batch = n.max(1);
    }
    pub fn max_views_per_batch(&self) -> u32 {
        self.max_views_per_batch
    }

    /// The views of one batch of `w × h` views on this device: the least of
    /// [`Renderer::max_views_per_batch`], the device's `max_texture_array_layers`, the
    /// readback buffers' `max_buffer_size` and [`Renderer::max_image_pixels`] over the
    /// pixels of a view (at least one view, which [`Renderer::render`]'s own checks bound).
    pub fn views_per_batch(&self, w: u32, h: u32) -> u32 {
        let limits = self.ctx.device.limits();
        let view_pixels = (w as u64 * h as u64).max(1);
        let readback = (padded_row_bytes(w, 8) as u64 * h as u64).max(1);
        let by_pixels = self.max_image_pixels / view_pixels;
        let by_buffer = limits.max_buffer_size / readback;
        let n = (self.max_views_per_batch as u64)
            .min(limits.max_texture_array_layers as u64)
            .min(by_pixels)
            .min(by_buffer);
        n.clamp(1, u32::MAX as u64) as u32
    }

    /// Renders one view per camera of the uploaded `scene` and reads them back, stacked
    /// ([`FrameStack`]: view `k` is `cameras[k]`). Every camera must have one size. View `k`
    /// is bit for bit what [`Renderer::render`] of `cameras[k]` gives (the same kernels and
    /// parameters), but the scene is bound once, the views of a batch
    /// ([`Renderer::views_per_batch`]) share submissions and one readback, and nothing waits
    /// between views. The checks are [`Renderer::render`]'s, per view; errors name the camera.
    pub fn render_many(
        &mut self,
        scene: &GpuScene,
        cameras: &[Camera],
        opts: &RenderOptions,
    ) -> Result<FrameStack> {
        let first = cameras.first().ok_or_else(|| {
            Error::InvalidArgument("Renderer::render_many needs at least one camera".into())
        })?;
        let (w, h) = (first.width(), first.height());
        if let Some((k, c)) =
            (cameras.iter().enumerate()).find(|(_, c)| c.width() != w || c.height() != h)
        {
            return Err(Error::InvalidArgument(format!(
                "Renderer::render_many stacks views of one size: camera 0 is {w}x{h}, camera {k} is {}x{}",
                c.width(),
                c.height()
            )));
        }
        self.check_image(w, h, opts, "render_many")?;
        let batch = self.views_per_batch(w, h) as usize;
        let start = Instant::now();
        let mut stats = RenderStats::default();
        let mut frames = Vec::with_capacity(cameras.len());
        for (b, group) in cameras.chunks(batch).enumerate() {
            let layers = group.len() as u32;
            // Every batch but a smaller last one reuses the first's targets.
            let want = if b == 0 { layers } else { batch as u32 };
            self.ensure_targets(w, h, want)?;
            let device = &self.ctx.device;
            let queue = &self.ctx.queue;
            let set = self.targets.as_ref().unwrap();
            let [depth, bary, ids] = &set.textures;
            let targets = Targets::new(depth, bary, ids);
            let caster = &mut self.caster;
            let tests_per_submit = self.tests_per_submit;
            let what = || format!("rendering views {}..", b * batch);
            let s = scoped(device, wgpu::ErrorFilter::Validation, what, || {
                caster
                    .prepare_views(device, queue, scene, group, &targets, opts)
                    .map_err(|e| at_view(e, b * batch))?;
                submit_views(device, queue, caster, tests_per_submit, |enc| {
                    copy_out(enc, set, layers)
                })
            })?;
            frames.extend(read_frames(device, set, group)?);
            self.ctx.faults.check()?;
            stats.dispatches += s.dispatches;
            stats.submissions += s.submissions;
            stats.tests += s.tests;
            stats.continuation_rounds += s.continuation_rounds;
        }
        let ms = start.elapsed().as_secs_f64() * 1e3;
        self.stats = RenderStats {
            wall_ms: ms,
            gpu_wall_ms: ms,
            ..stats
        };
        Ok(FrameStack::of(&frames).expect("the views have one size"))
    }
}

/// `e` with "camera k" renumbered from within a batch to within the whole call.
fn at_view(e: Error, first: usize) -> Error {
    match e {
        Error::InvalidArgument(m) if first > 0 => {
            Error::InvalidArgument(format!("{m} (in the batch from camera {first})"))
        }
        e => e,
    }
}
