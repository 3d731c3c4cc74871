//! [`Renderer`]: a headless convenience that owns its device and reads images back. It is
//! built on the same [`RayCaster`] pass that embedders record into their own encoders.

use std::time::Instant;

use crate::camera::{Camera, Projection};
use crate::error::{Error, Result};
use crate::frame::{Frame, MISS_ID};
use crate::gpu::context::GpuContext;
use crate::gpu::kit::{create, read_rows, scoped, wait};
use crate::gpu::pass::{
    create_layered_targets, DepthKind, RayCaster, RayCasterOptions, RenderOptions, Targets,
};
use crate::gpu::rays::{RayDesc, RayResults, SliceCaster};
use crate::gpu::scene::{GpuScene, UploadOptions};

pub use crate::gpu::kit::padded_row_bytes;
use crate::scene::Geometry;

mod many;

/// Bounds on one submission's work, so no single submission runs for seconds on lavapipe.
pub const DEFAULT_TESTS_PER_SUBMIT: u64 = 1 << 29;

/// Default bound on the pixels of one render (width × height): 64 Mpx, about 1.3 GiB of targets
/// and readback and more again for the host-side frame and its encoded files.
pub const DEFAULT_MAX_IMAGE_PIXELS: u64 = 1 << 26;

/// Timings and counts of the last [`Renderer::render`] (or [`Renderer::render_many`]: summed
/// over its views and batches).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct RenderStats {
    /// Wall time from the first submission to the end of the readback, in ms.
    pub wall_ms: f64,
    /// Wall time of the GPU work alone (submit → idle), in ms.
    pub gpu_wall_ms: f64,
    pub dispatches: usize,
    pub submissions: usize,
    /// Ray–triangle tests done (pixels × triangles for the brute-force path).
    pub tests: u64,
    /// Continuation rounds recorded after the plan's own (two levels: `RayCaster::is_complete`).
    pub continuation_rounds: usize,
}

/// The renderer's own targets: `layers` layers of `width × height` (one per view of a batch,
/// [`Renderer::render_many`]), and one readback buffer per target holding every layer.
struct TargetSet {
    width: u32,
    height: u32,
    layers: u32,
    textures: [wgpu::Texture; 3],
    readback: [wgpu::Buffer; 3],
}

/// A headless device plus a [`RayCaster`], targets and readback buffers (reused between
/// renders of the same size).
pub struct Renderer {
    ctx: GpuContext,
    caster: RayCaster,
    /// What [`Renderer::upload`] uploads with.
    upload: UploadOptions,
    targets: Option<TargetSet>,
    tests_per_submit: u64,
    max_image_pixels: u64,
    /// At most this many views in one batch of [`Renderer::render_many`].
    max_views_per_batch: u32,
    stats: RenderStats,
    /// The ray-batch pipeline and buffers, created on the first [`Renderer::cast_rays`].
    rays: Option<SliceCaster>,
}

impl Renderer {
    /// Creates a headless device (see [`GpuContext::new`]) and the pipelines.
    pub fn new(opts: RayCasterOptions) -> Result<Renderer> {
        Self::with_context(GpuContext::new()?, opts)
    }

    pub fn with_context(ctx: GpuContext, opts: RayCasterOptions) -> Result<Renderer> {
        let caster = RayCaster::new(&ctx.device, opts)?;
        Ok(Self::with_caster(ctx, caster))
    }

    /// A renderer around `caster`, made on `ctx`'s device (e.g. by
    /// [`RayCaster::with_intersector`], for the lab's candidates).
    pub fn with_caster(ctx: GpuContext, caster: RayCaster) -> Renderer {
        Renderer {
            ctx,
            caster,
            upload: UploadOptions::default(),
            targets: None,
            tests_per_submit: DEFAULT_TESTS_PER_SUBMIT,
            max_image_pixels: DEFAULT_MAX_IMAGE_PIXELS,
            max_views_per_batch: u32::MAX,
            stats: RenderStats::default(),
            rays: None,
        }
    }

    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }
    pub fn device(&self) -> &wgpu::Device {
        &self.ctx.device
    }
    pub fn queue(&self) -> &wgpu::Queue {
        &self.ctx.queue
    }
    pub fn adapter_name(&self) -> String {
        self.ctx.adapter_name()
    }
    pub fn last_stats(&self) -> &RenderStats {
        &self.stats
    }
    pub fn set_tests_per_submit(&mut self, n: u64) {
        self.tests_per_submit = n.max(1);
    }
    /// Bounds the pixel count (width × height) of a render; a larger image fails with
    /// [`Error::LimitExceeded`] before anything is allocated. Default
    /// [`DEFAULT_MAX_IMAGE_PIXELS`]; each side is also bounded by the device's
    /// `max_texture_dimension_2d` ([`Error::DeviceLimit`]).
    pub fn set_max_image_pixels(&mut self, n: u64) {
        self.max_image_pixels = n;
    }
    pub fn max_image_pixels(&self) -> u64 {
        self.max_image_pixels
    }

    /// Sets what [`Renderer::upload`] uploads with (default: [`UploadOptions::default`], the
    /// acceleration picked by triangle count).
    pub fn with_upload_options(mut self, upload: UploadOptions) -> Renderer {
        self.upload = upload;
        self
    }
    pub fn set_upload_options(&mut self, upload: UploadOptions) {
        self.upload = upload;
    }
    pub fn upload_options(&self) -> &UploadOptions {
        &self.upload
    }

    /// Uploads geometry to this renderer's device with its [`UploadOptions`] (a BVH is built
    /// on the host first where they ask for one) and the per-triangle data of this renderer's
    /// method.
    pub fn upload(&self, geometry: &Geometry) -> Result<GpuScene> {
        self.ctx.faults.check()?;
        let scene = GpuScene::upload_accel(
            &self.ctx.device,
            &self.ctx.queue,
            geometry,
            &self.upload,
            self.caster.options().method,
        )?;
        self.ctx.faults.check()?;
        Ok(scene)
    }

    /// Uploads a loaded [`Scene`](crate::Scene) with this renderer's [`UploadOptions`]: the
    /// accel resolved for the scene ([`Accel::resolve_scene`](crate::Accel::resolve_scene)),
    /// flattened ([`Scene::geometry_within`](crate::Scene::geometry_within), held to
    /// `opts.max_flat_triangles`) or in two levels, each mesh once.
    pub fn upload_scene(&self, scene: &crate::Scene) -> Result<GpuScene> {
        self.ctx.faults.check()?;
        let gpu = GpuScene::upload_scene(
            &self.ctx.device,
            &self.ctx.queue,
            scene,
            &self.upload,
            self.caster.options().method,
        )?;
        self.ctx.faults.check()?;
        Ok(gpu)
    }

    /// Renders one view and reads it back. The [`Frame`] holds both depths: `t` from the GPU,
    /// and `z` computed on the host in f64 from `t` and the camera's exact ray directions. So
    /// the depth target must hold ray `t`, and `opts.depth` must be [`DepthKind::RayT`] (the
    /// default); [`DepthKind::CameraZ`] is for [`RayCaster`] targets an embedder reads
    /// itself, and is refused here with [`Error::InvalidArgument`] rather than ignored.
    pub fn render(
        &mut self,
        scene: &GpuScene,
        camera: &Camera,
        opts: &RenderOptions,
    ) -> Result<Frame> {
        let (w, h) = (camera.width(), camera.height());
        self.check_image(w, h, opts, "render")?;
        self.ensure_targets(w, h, 1)?;
        let device = &self.ctx.device;
        let queue = &self.ctx.queue;
        let set = self.targets.as_ref().unwrap();
        let targets = Targets::new(&set.textures[0], &set.textures[1], &set.textures[2]);
        let caster = &mut self.caster;
        let tests_per_submit = self.tests_per_submit;
        let start = Instant::now();
        let what = || "rendering".to_string();
        let stats = scoped(device, wgpu::ErrorFilter::Validation, what, || {
            caster.prepare(device, queue, scene, camera, &targets, opts)?;
            submit_views(device, queue, caster, tests_per_submit, |enc| {
                copy_out(enc, set, 1)
            })
        })?;
        let gpu_wall_ms = start.elapsed().as_secs_f64() * 1e3;
        let mut frames = read_frames(device, set, std::slice::from_ref(camera))?;
        self.ctx.faults.check()?;
        self.stats = RenderStats {
            wall_ms: start.elapsed().as_secs_f64() * 1e3,
            gpu_wall_ms,
            ..stats
        };
        Ok(frames.pop().unwrap())
    }

    /// The checks of a `w × h` view before anything is allocated: the device (faults), each
    /// side within `max_texture_dimension_2d`, the pixels within the bound.
    /// `who` (`render` or `render_many`) names the call in the depth kind's refusal.
    fn check_image(&self, w: u32, h: u32, opts: &RenderOptions, who: &str) -> Result<()> {
        if opts.depth != DepthKind::RayT {
            return Err(Error::InvalidArgument(format!(
                "Renderer::{who} reads ray t back and computes z itself (Frame::z): \
                 RenderOptions::depth must be DepthKind::RayT"
            )));
        }
        self.ctx.faults.check()?;
        let max_dim = self.ctx.device.limits().max_texture_dimension_2d;
        if w == 0 || h == 0 || w > max_dim || h > max_dim {
            return Err(Error::DeviceLimit(format!(
                "image {w}x{h}: each side must be in 1..={max_dim} on this device"
            )));
        }
        let pixels = w as u64 * h as u64;
        if pixels > self.max_image_pixels {
            return Err(Error::LimitExceeded {
                path: "<render>".into(),
                what: format!("image {w}x{h} pixel count"),
                value: pixels,
                limit: self.max_image_pixels,
            });
        }
        Ok(())
    }

    /// Casts arbitrary rays and reads their nearest hits back, one [`RayHit`] per ray, in order
    /// (semantics and units: [`crate::gpu::rays`]). Invalid rays are misses, counted in
    /// [`RayResults::invalid_rays`]. Uses the method of this renderer's [`RayCasterOptions`].
    ///
    /// [`RayHit`]: crate::gpu::rays::RayHit
    pub fn cast_rays(&mut self, scene: &GpuScene, rays: &[RayDesc]) -> Result<RayResults> {
        if self.rays.is_none() {
            self.rays = Some(SliceCaster::new(&self.ctx.device, *self.caster.options())?);
        }
        let caster = self.rays.as_mut().unwrap();
        caster.cast(
            &self.ctx.device,
            &self.ctx.queue,
            scene,
            rays,
            self.tests_per_submit,
        )
    }

    /// Bytes of internal GPU buffers held for [`Renderer::cast_rays`] (0 before the first call).
    pub fn ray_scratch_bytes(&self) -> u64 {
        self.rays.as_ref().map_or(0, |r| r.scratch_bytes())
    }

    /// Targets and readback buffers for `layers` views of `width × height` (reused when the
    /// last ones had that shape).
    fn ensure_targets(&mut self, width: u32, height: u32, layers: u32) -> Result<()> {
        if self
            .targets
            .as_ref()
            .is_some_and(|t| (t.width, t.height, t.layers) == (width, height, layers))
        {
            return Ok(());
        }
        // Free the old targets first, so a resize never holds both sets.
        self.targets = None;
        let device = &self.ctx.device;
        let what = || {
            format!(
                "out of memory allocating the {width}x{height}x{layers} targets and readback buffers"
            )
        };
        let set = scoped(device, wgpu::ErrorFilter::OutOfMemory, what, || {
            let usage = wgpu::TextureUsages::COPY_SRC;
            let textures = create_layered_targets(device, width, height, layers, usage);
            let readback = [4u32, 8, 4].map(|bpp| {
                create(
                    device,
                    "tuvcast readback",
                    padded_row_bytes(width, bpp) as u64 * height as u64 * layers as u64,
                    wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                )
            });
            Ok(TargetSet {
                width,
                height,
                layers,
                textures,
                readback,
            })
        })?;
        self.targets = Some(set);
        Ok(())
    }
}

/// Records the copy of the first `layers` layers of the targets into the readback buffers.
fn copy_out(enc: &mut wgpu::CommandEncoder, set: &TargetSet, layers: u32) {
    for ((tex, buf), bpp) in set.textures.iter().zip(&set.readback).zip([4u32, 8, 4]) {
        enc.copy_texture_to_buffer(
            tex.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: buf,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row_bytes(set.width, bpp)),
                    rows_per_image: Some(set.height),
                },
            },
            wgpu::Extent3d {
                width: set.width,
                height: set.height,
                depth_or_array_layers: layers,
            },
        );
    }
}

/// One frame per camera, read from the first `cameras.len()` layers of the readback buffers
/// (layers lie one after the other, so they read as one image of that many times the rows).
fn read_frames(device: &wgpu::Device, set: &TargetSet, cameras: &[Camera]) -> Result<Vec<Frame>> {
    let (w, h) = (set.width, set.height);
    let rows = h * cameras.len() as u32;
    let t: Vec<f32> =
        bytemuck::pod_collect_to_vec(&read_rows(device, &set.readback[0], w, rows, 4)?);
    let uv: Vec<[f32; 2]> =
        bytemuck::pod_collect_to_vec(&read_rows(device, &set.readback[1], w, rows, 8)?);
    let ids: Vec<u32> =
        bytemuck::pod_collect_to_vec(&read_rows(device, &set.readback[2], w, rows, 4)?);
    let n = w as usize * h as usize;
    let frames = cameras.iter().enumerate().map(|(k, camera)| {
        let r = k * n..(k + 1) * n;
        let (t, ids) = (t[r.clone()].to_vec(), ids[r.clone()].to_vec());
        Frame {
            width: w,
            height: h,
            z: camera_z(camera, &t, &ids),
            t,
            uv: uv[r].to_vec(),
            ids,
        }
    });
    Ok(frames.collect())
}

/// Submits every prepared view of `caster`, as few submissions as `tests_per_submit` allows
/// (each waited for, so none runs for seconds on lavapipe), then `copy` in the last. A view
/// whose plan leaves rays to more continuation rounds (`RayCaster::is_complete`) gets them,
/// view by view, before the copy. Returns the counts of [`RenderStats`] (times zero).
fn submit_views(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    caster: &RayCaster,
    tests_per_submit: u64,
    copy: impl Fn(&mut wgpu::CommandEncoder),
) -> Result<RenderStats> {
    let encoder = || {
        device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("tuvcast"),
        })
    };
    let mut stats = RenderStats::default();
    let submit = |enc: wgpu::CommandEncoder, stats: &mut RenderStats| {
        queue.submit([enc.finish()]);
        stats.submissions += 1;
        wait(device)
    };
    let views: Vec<_> = (0..caster.view_count())
        .filter_map(|k| caster.view(k))
        .collect();
    // `recorded`: whether `enc` holds a range yet; so one view's ranges get a submission each,
    // as `Plan::split` cut them, and a small view joins the one before where the bound allows.
    let (mut enc, mut acc, mut recorded) = (encoder(), 0u64, false);
    for v in &views {
        let plan = v.plan().expect("a prepared view has a plan");
        stats.dispatches += plan.dispatch_count();
        stats.tests += plan.total_tests();
        for r in plan.split(tests_per_submit) {
            let tests: u64 = plan.dispatches()[r.clone()].iter().map(|d| d.tests).sum();
            if recorded && acc + tests > tests_per_submit {
                submit(std::mem::replace(&mut enc, encoder()), &mut stats)?;
                acc = 0;
            }
            v.encode_range(&mut enc, r, None)?;
            (acc, recorded) = (acc + tests, true);
        }
        if !v.is_complete() {
            v.copy_pending(&mut enc);
        }
    }
    if views.iter().all(|v| v.is_complete()) {
        copy(&mut enc);
        submit(enc, &mut stats)?;
        return Ok(stats);
    }
    submit(enc, &mut stats)?;
    // More rounds of the continuation while rays are left (`RayCaster::is_complete`).
    for v in views.iter().filter(|v| !v.is_complete()) {
        while v.read_pending(device)? {
            stats.continuation_rounds += 1;
            let mut enc = encoder();
            v.encode_continuation(&mut enc)?;
            v.copy_pending(&mut enc);
            queue.submit([enc.finish()]);
            stats.submissions += 1;
        }
    }
    let mut enc = encoder();
    copy(&mut enc);
    submit(enc, &mut stats)?;
    Ok(stats)
}

/// Camera-space z from ray distance t, in f64 with the camera's exact ray directions.
pub fn camera_z(camera: &Camera, t: &[f32], ids: &[u32]) -> Vec<f32> {
    let w = camera.width() as usize;
    let fwd = camera.forward();
    t.iter()
        .zip(ids)
        .enumerate()
        .map(|(i, (&t, &id))| {
            if id == MISS_ID {
                return f32::INFINITY;
            }
            match camera.projection() {
                Projection::Orthographic { .. } => t,
                Projection::Perspective { .. } => {
                    let r = camera.pixel_ray((i % w) as u32, (i / w) as u32);
                    (t as f64 * r.dir.dot(fwd)) as f32
                }
            }
        })
        .collect()
}
