//! [`RayCaster`]: tuvcast's compute pass, recorded into the caller's encoder.
//!
//! The caller owns the `Device`, `Queue`, `CommandEncoder` and the target textures. As in
//! glyphon and egui-wgpu, [`RayCaster::prepare`] uploads the per-view parameters and builds bind
//! groups, and [`RayCaster::encode`] records the dispatches. Nothing here submits or polls.
//!
//! Work is split into dispatches of one pixel tile × one triangle chunk ([`Plan`]). The
//! nearest hit is carried between chunks in an internal storage buffer, and a final resolve
//! dispatch per tile writes the targets. A BVH view's walks are budgeted, and the rays they
//! leave unfinished are finished by indirect continuation dispatches ([`crate::gpu::plan`],
//! the budget) before the resolves.
//!
//! Many views at once: [`RayCaster::prepare_views`] prepares one view per camera into the
//! layers of [`Targets`] ([`Targets::validate_layers`]), each with its own parameters and carried hits but the
//! caster's one set of pipelines, and [`RayCaster::encode_views`] records them all into one
//! encoder. Each view runs exactly the dispatches a single [`RayCaster::prepare`] of its
//! camera plans, so its layer holds the same bits as that single view's targets.

use std::ops::Range;

use super::options::{RayCasterOptions, RenderOptions};
use super::pipelines::Pipelines;
use super::targets::Targets;
use super::view::{hits_bytes, View, ViewPass};
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::gpu::plan::Plan;
use crate::gpu::scene::GpuScene;
use crate::shaders::Intersector;

/// Tuvcast's compute pipelines plus per-view scratch buffers (grown as needed, reused).
pub struct RayCaster {
    pipes: Pipelines,
    /// One state per view prepared at once; never fewer than one, never shrunk.
    views: Vec<View>,
    /// How many of `views` the last prepare prepared (1 after [`RayCaster::prepare`]).
    prepared: usize,
}

impl RayCaster {
    /// Builds the pipelines for `opts.method`: brute force, the configured BVH kernel, its
    /// continuation and the resolve pass.
    pub fn new(device: &wgpu::Device, opts: RayCasterOptions) -> Result<RayCaster> {
        Self::with_intersector(device, opts, opts.method.into())
    }

    /// [`RayCaster::new`] with `m` in `intersect()` instead of `opts.method`: how the lab runs
    /// its candidates (`lab::candidates`) through the product's passes. `opts.method` must be
    /// the method whose scene data `m` reads ([`Intersector::data_method`]).
    pub fn with_intersector(
        device: &wgpu::Device,
        opts: RayCasterOptions,
        m: Intersector,
    ) -> Result<RayCaster> {
        opts.validate()?;
        opts.method.check(device)?;
        if m.data_method() != opts.method {
            return Err(Error::InvalidArgument(format!(
                "{} reads the scene data of {}, but the options name {}",
                m.name(),
                m.data_method().name(),
                opts.method.name()
            )));
        }
        let (pipes, resume) = Pipelines::new(device, opts, m)?;
        Ok(RayCaster {
            pipes,
            views: vec![View::new(resume)],
            prepared: 0,
        })
    }

    pub fn options(&self) -> &RayCasterOptions {
        &self.pipes.opts
    }

    /// Uploads the view's parameters and binds `scene` and `targets`. The camera's size must
    /// equal the targets' size. Call again whenever the camera, scene or targets change.
    ///
    /// Why a separate `prepare`: the per-view parameters (ray generator, tiles, chunks) go
    /// into a uniform buffer with `queue.write_buffer`, which needs the queue, and
    /// [`RayCaster::encode`] never touches the queue: it only records into the caller's
    /// encoder, so the caller decides when (and with what else) to submit. `queue.write_buffer`
    /// is ordered before any later `queue.submit`, so `prepare` → `encode` → `submit` is safe.
    /// Targets are validated here ([`Targets::validate`]): a wrong format, a missing
    /// `STORAGE_BINDING` or unequal sizes give [`Error::InvalidArgument`], not a panic.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        camera: &Camera,
        targets: &Targets,
        opts: &RenderOptions,
    ) -> Result<&Plan> {
        let size = targets.validate()?;
        check_camera(camera, size, None)?;
        self.check(device, scene, size, opts)?;
        self.pipes.ensure_for(device, scene)?;
        self.prepared = 0;
        let views = targets.views();
        self.views[0].prepare(&self.pipes, device, queue, scene, camera, &views, opts)?;
        self.prepared = 1;
        Ok(self.plan().unwrap())
    }

    /// Prepares one view per camera: view `k` renders `cameras[k]` into layer `k` of
    /// `targets` (each texture needs at least `cameras.len()` layers; every camera the size
    /// of a layer). Then [`RayCaster::encode_views`] records them all, or
    /// [`RayCaster::view`] one at a time (to bound each submission, as `Renderer::render_many`
    /// does). The per-view buffers grow to the largest count prepared and are reused. The
    /// checks are [`RayCaster::prepare`]'s, with the failing camera's index in the message.
    pub fn prepare_views(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        cameras: &[Camera],
        targets: &Targets,
        opts: &RenderOptions,
    ) -> Result<()> {
        if cameras.is_empty() {
            return Err(Error::InvalidArgument(
                "RayCaster::prepare_views needs at least one camera".into(),
            ));
        }
        let n = u32::try_from(cameras.len())
            .map_err(|_| Error::InvalidArgument("too many cameras".into()))?;
        let size = targets.validate_layers(n)?;
        for (k, c) in cameras.iter().enumerate() {
            check_camera(c, size, Some(k))?;
        }
        self.check(device, scene, size, opts)?;
        self.pipes.ensure_for(device, scene)?;
        self.prepared = 0;
        while self.views.len() < cameras.len() {
            let v = self.views[0].sibling(device);
            self.views.push(v);
        }
        for (k, (view, camera)) in self.views.iter_mut().zip(cameras).enumerate() {
            let layer = targets.layer_views(k as u32);
            view.prepare(&self.pipes, device, queue, scene, camera, &layer, opts)?;
        }
        self.prepared = cameras.len();
        Ok(())
    }

    /// How many views the last prepare prepared (1 after [`RayCaster::prepare`], the camera
    /// count after [`RayCaster::prepare_views`], 0 before either or after one failed).
    pub fn view_count(&self) -> usize {
        self.prepared
    }

    /// Prepared view `k` (`None` for `k >= view_count()`), to record on its own.
    pub fn view(&self, k: usize) -> Option<ViewPass<'_>> {
        (k < self.prepared).then(|| self.pass(k))
    }

    /// Records every dispatch of every prepared view into `encoder`, view after view. Where
    /// [`RayCaster::views_complete`] is false, finish each view as [`RayCaster::is_complete`]
    /// says, through [`RayCaster::view`].
    pub fn encode_views(&self, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        (0..self.prepared).try_for_each(|k| self.pass(k).encode(encoder))
    }

    /// Whether [`RayCaster::encode_views`] alone finishes every ray of every prepared view.
    pub fn views_complete(&self) -> bool {
        (0..self.prepared).all(|k| self.pass(k).is_complete())
    }

    fn pass(&self, k: usize) -> ViewPass<'_> {
        ViewPass {
            pipes: &self.pipes,
            view: &self.views[k],
        }
    }

    /// The checks of a prepare beyond the targets and the camera's size.
    fn check(
        &self,
        device: &wgpu::Device,
        scene: &GpuScene,
        (w, h): (u32, u32),
        opts: &RenderOptions,
    ) -> Result<()> {
        self.pipes.check_scene(scene)?;
        let max_dim = device.limits().max_texture_dimension_2d;
        if w > max_dim || h > max_dim {
            return Err(Error::DeviceLimit(format!(
                "image {w}x{h} exceeds the device's max_texture_dimension_2d of {max_dim}"
            )));
        }
        opts.validate()?;
        let (need, max) = (
            hits_bytes(w, h),
            device.limits().max_storage_buffer_binding_size,
        );
        if need > max {
            return Err(Error::DeviceLimit(format!(
                "image {w}x{h} needs a {need}-byte hit buffer, above the device's max_storage_buffer_binding_size of {max}"
            )));
        }
        Ok(())
    }

    /// Bytes of internal per-view buffers (parameters and carried hits) this caster holds.
    /// They are grown when a view needs more and reused otherwise, never shrunk: repeated
    /// `prepare` calls at one size, or a smaller size after a larger one, keep this constant.
    pub fn scratch_bytes(&self) -> u64 {
        self.views.iter().map(View::scratch_bytes).sum()
    }

    /// The plan of the last [`RayCaster::prepare`] (of the first view after
    /// [`RayCaster::prepare_views`]).
    pub fn plan(&self) -> Option<&Plan> {
        self.view(0).and_then(|v| v.plan())
    }

    /// Records every dispatch of the prepared view into `encoder`, in one compute pass.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        self.pass(0).encode(encoder)
    }

    /// Whether [`RayCaster::encode`] alone finishes every ray of the prepared view. False only
    /// for a two-level scene whose worst-case walk needs more continuation dispatches than one
    /// round ([`TWO_LEVEL_ROUND`](crate::gpu::budget::TWO_LEVEL_ROUND)): then, after
    /// submitting, record [`RayCaster::copy_pending`], submit, and while
    /// [`RayCaster::read_pending`] says so, record [`RayCaster::encode_continuation`] and check
    /// again. (`Renderer::render` does this.) Each round rewrites the targets.
    pub fn is_complete(&self) -> bool {
        self.pass(0).is_complete()
    }

    /// Records one more round of the prepared view's continuation and its resolves.
    pub fn encode_continuation(&self, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        self.pass(0).encode_continuation(encoder)
    }

    /// Records a copy of the continuation's state for [`RayCaster::read_pending`].
    pub fn copy_pending(&self, encoder: &mut wgpu::CommandEncoder) {
        self.pass(0).copy_pending(encoder);
    }

    /// Whether the work submitted up to the last [`RayCaster::copy_pending`] left a ray
    /// unfinished (waits for it).
    pub fn read_pending(&self, device: &wgpu::Device) -> Result<bool> {
        self.pass(0).read_pending(device)
    }

    /// Records dispatches `range` of the prepared plan (see [`Plan::split`]), optionally with
    /// timestamp writes at the pass's start and end.
    pub fn encode_range(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        range: Range<usize>,
        timestamps: Option<wgpu::ComputePassTimestampWrites<'_>>,
    ) -> Result<()> {
        self.pass(0).encode_range(encoder, range, timestamps)
    }
}

/// That `camera` is `size` (camera `k` of many, where given).
fn check_camera(camera: &Camera, (w, h): (u32, u32), k: Option<usize>) -> Result<()> {
    if (w, h) == (camera.width(), camera.height()) {
        return Ok(());
    }
    let which = k.map_or("camera".to_string(), |k| format!("camera {k}"));
    Err(Error::InvalidArgument(format!(
        "{which} is {}x{} but the targets are {w}x{h}",
        camera.width(),
        camera.height()
    )))
}
