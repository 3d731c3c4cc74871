//! [`Renderer`]: a headless convenience that owns its device and reads images back. It is
//! built on the same [`RayCaster`] pass that embedders record into their own encoders.

use std::time::Instant;

use crate::camera::{Camera, Projection};
use crate::error::{Error, Result};
use crate::frame::{Frame, MISS_ID};
use crate::gpu::context::GpuContext;
use crate::gpu::kit::{create, read_rows, scoped, wait};
use crate::gpu::pass::{
    create_targets, DepthKind, RayCaster, RayCasterOptions, RenderOptions, Targets,
};
use crate::gpu::rays::{RayDesc, RayResults, SliceCaster};
use crate::gpu::scene::{GpuScene, UploadOptions};

pub use crate::gpu::kit::padded_row_bytes;
use crate::scene::Geometry;

/// Bounds on one submission's work, so no single submission runs for seconds on lavapipe.
pub const DEFAULT_TESTS_PER_SUBMIT: u64 = 1 << 29;

/// Default bound on the pixels of one render (width × height): 64 Mpx, about 1.3 GiB of targets
/// and readback and more again for the host-side frame and its encoded files.
pub const DEFAULT_MAX_IMAGE_PIXELS: u64 = 1 << 26;

/// Timings and counts of the last [`Renderer::render`].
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

struct TargetSet {
    width: u32,
    height: u32,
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
        if opts.depth != DepthKind::RayT {
            return Err(Error::InvalidArgument(
                "Renderer::render reads ray t back and computes z itself (Frame::z): \
                 RenderOptions::depth must be DepthKind::RayT"
                    .into(),
            ));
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
        self.ensure_targets(w, h)?;
        let device = &self.ctx.device;
        let queue = &self.ctx.queue;
        let set = self.targets.as_ref().unwrap();
        let targets = Targets::new(&set.textures[0], &set.textures[1], &set.textures[2]);
        let caster = &mut self.caster;
        let tests_per_submit = self.tests_per_submit;
        let start = Instant::now();
        let what = || "rendering".to_string();
        let (plan, ranges, rounds) = scoped(device, wgpu::ErrorFilter::Validation, what, || {
            let plan = caster
                .prepare(device, queue, scene, camera, &targets, opts)?
                .clone();
            let ranges = plan.split(tests_per_submit);
            let encoder = || {
                device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("tuvcast"),
                })
            };
            let complete = caster.is_complete();
            for (i, r) in ranges.iter().enumerate() {
                let mut enc = encoder();
                caster.encode_range(&mut enc, r.clone(), None)?;
                if i + 1 == ranges.len() {
                    if complete {
                        copy_out(&mut enc, set);
                    } else {
                        caster.copy_pending(&mut enc);
                    }
                }
                queue.submit([enc.finish()]);
                wait(device)?;
            }
            // More rounds of the continuation while rays are left (`RayCaster::is_complete`).
            let mut rounds = 0;
            if !complete {
                while caster.read_pending(device)? {
                    rounds += 1;
                    let mut enc = encoder();
                    caster.encode_continuation(&mut enc)?;
                    caster.copy_pending(&mut enc);
                    queue.submit([enc.finish()]);
                }
                let mut enc = encoder();
                copy_out(&mut enc, set);
                queue.submit([enc.finish()]);
                wait(device)?;
            }
            Ok((plan, ranges, rounds))
        })?;
        let gpu_wall_ms = start.elapsed().as_secs_f64() * 1e3;
        let frame = read_frame(device, set, camera)?;
        self.ctx.faults.check()?;
        self.stats = RenderStats {
            wall_ms: start.elapsed().as_secs_f64() * 1e3,
            gpu_wall_ms,
            dispatches: plan.dispatch_count(),
            submissions: ranges.len(),
            tests: plan.total_tests(),
            continuation_rounds: rounds,
        };
        Ok(frame)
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

    fn ensure_targets(&mut self, width: u32, height: u32) -> Result<()> {
        if self
            .targets
            .as_ref()
            .is_some_and(|t| t.width == width && t.height == height)
        {
            return Ok(());
        }
        // Free the old targets first, so a resize never holds both sets.
        self.targets = None;
        let device = &self.ctx.device;
        let what = || {
            format!("out of memory allocating the {width}x{height} targets and readback buffers")
        };
        let set = scoped(device, wgpu::ErrorFilter::OutOfMemory, what, || {
            let textures = create_targets(device, width, height, wgpu::TextureUsages::COPY_SRC);
            let readback = [4u32, 8, 4].map(|bpp| {
                create(
                    device,
                    "tuvcast readback",
                    padded_row_bytes(width, bpp) as u64 * height as u64,
                    wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                )
            });
            Ok(TargetSet {
                width,
                height,
                textures,
                readback,
            })
        })?;
        self.targets = Some(set);
        Ok(())
    }
}

fn copy_out(enc: &mut wgpu::CommandEncoder, set: &TargetSet) {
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
                depth_or_array_layers: 1,
            },
        );
    }
}

fn read_frame(device: &wgpu::Device, set: &TargetSet, camera: &Camera) -> Result<Frame> {
    let (w, h) = (set.width, set.height);
    let t: Vec<f32> = bytemuck::pod_collect_to_vec(&read_rows(device, &set.readback[0], w, h, 4)?);
    let uv: Vec<[f32; 2]> =
        bytemuck::pod_collect_to_vec(&read_rows(device, &set.readback[1], w, h, 8)?);
    let ids: Vec<u32> =
        bytemuck::pod_collect_to_vec(&read_rows(device, &set.readback[2], w, h, 4)?);
    let z = camera_z(camera, &t, &ids);
    Ok(Frame {
        width: w,
        height: h,
        t,
        z,
        uv,
        ids,
    })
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
