//! [`Renderer`]: a headless convenience that owns its device and reads images back. It is
//! built on the same [`RayCaster`] pass that embedders record into their own encoders.

use std::time::Instant;

use crate::camera::{Camera, Projection};
use crate::error::{Error, Result};
use crate::frame::{Frame, MISS_ID};
use crate::gpu::context::GpuContext;
use crate::gpu::pass::{create_targets, RayCaster, RayCasterOptions, RenderOptions, Targets};
use crate::gpu::rays::{RayDesc, RayResults, SliceCaster};
use crate::gpu::scene::GpuScene;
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
        Ok(Renderer {
            ctx,
            caster,
            targets: None,
            tests_per_submit: DEFAULT_TESTS_PER_SUBMIT,
            max_image_pixels: DEFAULT_MAX_IMAGE_PIXELS,
            stats: RenderStats::default(),
            rays: None,
        })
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

    /// Uploads geometry to this renderer's device, with the per-triangle data of this
    /// renderer's method.
    pub fn upload(&self, geometry: &Geometry) -> Result<GpuScene> {
        self.ctx.faults.check()?;
        // The acceleration of the options (`RayCasterOptions::accel`; a BVH is built on the
        // host first) and the per-triangle data of this renderer's method.
        let o = self.caster.options();
        let scene = GpuScene::upload_accel(
            &self.ctx.device,
            &self.ctx.queue,
            geometry,
            o.accel,
            &o.bvh_build,
            o.method,
        )?;
        self.ctx.faults.check()?;
        Ok(scene)
    }

    /// Renders one view and reads it back. `z` is computed on the host in f64 from `t` and the
    /// camera's exact ray directions.
    pub fn render(
        &mut self,
        scene: &GpuScene,
        camera: &Camera,
        opts: &RenderOptions,
    ) -> Result<Frame> {
        let (w, h) = (camera.width, camera.height);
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
        let targets = Targets {
            depth: &set.textures[0],
            bary: &set.textures[1],
            ids: &set.textures[2],
        };
        let opts = RenderOptions {
            depth: crate::gpu::pass::DepthKind::RayT,
            ..*opts
        };
        let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let plan = self
            .caster
            .prepare(device, queue, scene, camera, &targets, &opts)?
            .clone();

        let start = Instant::now();
        let ranges = plan.split(self.tests_per_submit);
        for (i, r) in ranges.iter().enumerate() {
            let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("tuvcast"),
            });
            self.caster.encode_range(&mut enc, r.clone(), None)?;
            if i + 1 == ranges.len() {
                copy_out(&mut enc, set);
            }
            queue.submit([enc.finish()]);
            wait(device)?;
        }
        let gpu_wall_ms = start.elapsed().as_secs_f64() * 1e3;
        if let Some(e) = pollster::block_on(validation.pop()) {
            return Err(Error::Gpu(e.to_string()));
        }
        let frame = read_frame(device, set, camera)?;
        self.ctx.faults.check()?;
        self.stats = RenderStats {
            wall_ms: start.elapsed().as_secs_f64() * 1e3,
            gpu_wall_ms,
            dispatches: plan.dispatch_count(),
            submissions: ranges.len(),
            tests: plan.total_tests(),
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
        let scope = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let textures = create_targets(device, width, height, wgpu::TextureUsages::COPY_SRC);
        let readback = [4u32, 8, 4].map(|bpp| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("tuvcast readback"),
                size: padded_row_bytes(width, bpp) as u64 * height as u64,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu(format!(
                "out of memory allocating the {width}x{height} targets and readback buffers: {e}"
            )));
        }
        self.targets = Some(TargetSet {
            width,
            height,
            textures,
            readback,
        });
        Ok(())
    }
}

/// Bytes per row of a texture copy: `width × bytes_per_pixel`, padded up to wgpu's required
/// 256-byte alignment (`COPY_BYTES_PER_ROW_ALIGNMENT`).
pub fn padded_row_bytes(width: u32, bytes_per_pixel: u32) -> u32 {
    let row = width * bytes_per_pixel;
    row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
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

fn wait(device: &wgpu::Device) -> Result<()> {
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map(|_| ())
        .map_err(|e| Error::Gpu(format!("waiting for the GPU: {e}")))
}

/// Maps a readback buffer and strips the row padding, giving tightly packed rows, top-down.
fn read_rows(
    device: &wgpu::Device,
    buf: &wgpu::Buffer,
    width: u32,
    height: u32,
    bpp: u32,
) -> Result<Vec<u8>> {
    let slice = buf.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    wait(device)?;
    rx.recv()
        .map_err(|_| Error::Gpu("readback callback dropped".into()))?
        .map_err(|e| Error::Gpu(format!("mapping the readback buffer: {e}")))?;
    let padded = padded_row_bytes(width, bpp) as usize;
    let row = (width * bpp) as usize;
    let mut out = Vec::with_capacity(row * height as usize);
    {
        let data = slice
            .get_mapped_range()
            .map_err(|e| Error::Gpu(format!("reading the readback buffer: {e:?}")))?;
        for r in 0..height as usize {
            out.extend_from_slice(&data[r * padded..r * padded + row]);
        }
    }
    buf.unmap();
    Ok(out)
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
    let w = camera.width as usize;
    let fwd = camera.forward();
    t.iter()
        .zip(ids)
        .enumerate()
        .map(|(i, (&t, &id))| {
            if id == MISS_ID {
                return f32::INFINITY;
            }
            match camera.projection {
                Projection::Orthographic { .. } => t,
                Projection::Perspective { .. } => {
                    let r = camera.pixel_ray((i % w) as u32, (i / w) as u32);
                    (t as f64 * r.dir.dot(fwd)) as f32
                }
            }
        })
        .collect()
}
