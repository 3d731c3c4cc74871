//! [`HitCaster`]: the one-call form of the queries for the CLI, the tests and the Python
//! package: rays from a slice, answers in `Vec`s. It runs [`HitQuery`]s over its own upload,
//! output and readback buffers, in host batches that fit one storage binding.

use super::super::sort;
use super::query::{HitQuery, QueryOutput, FLAG_BYTES};
use super::{exclusive_scan, HitsKind, ListHit};
use crate::error::Result;
use crate::gpu::kit::{read_pod, scoped, Scratch};
use crate::gpu::pass::RayCasterOptions;
use crate::gpu::scene::GpuScene;
use crate::layout::{RayDesc, LIST_HIT_BYTES, RAY_BYTES};

/// Every crossing of every ray, sorted per ray by (t, id): ray r's are
/// `offsets[r] .. offsets[r + 1]` of the flat arrays.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HitList {
    /// `N + 1` offsets (`offsets[N]` is the total).
    pub offsets: Vec<u32>,
    /// In units of each ray's given direction.
    pub t: Vec<f32>,
    /// Barycentrics: `P = (1 − u − v)·A + u·B + v·C`.
    pub uv: Vec<[f32; 2]>,
    /// Original (flattened) triangle ids, as [`RayHit::id`](crate::RayHit::id).
    pub ids: Vec<u32>,
    /// The instance id of each hit (the scene's instance table, as the render's instance
    /// target; 0 for a bare geometry).
    pub instance_ids: Vec<u32>,
}

impl HitList {
    /// The number of hits of ray `r`.
    pub fn count(&self, r: usize) -> usize {
        (self.offsets[r + 1] - self.offsets[r]) as usize
    }
}

/// The queries' pipelines (made on first use, one [`HitQuery`] per kind) and buffers.
pub struct HitCaster {
    opts: RayCasterOptions,
    queries: Vec<HitQuery>,
    rays: Scratch,
    out: Scratch,
    offsets: Scratch,
    readback: Scratch,
}

fn encoder(device: &wgpu::Device) -> wgpu::CommandEncoder {
    device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("tuvcast query"),
    })
}

impl HitCaster {
    pub fn new(opts: RayCasterOptions) -> Result<HitCaster> {
        opts.validate()?;
        use wgpu::BufferUsages as U;
        Ok(HitCaster {
            opts,
            queries: Vec::new(),
            rays: Scratch::new("tuvcast query rays", U::STORAGE | U::COPY_DST),
            out: Scratch::new("tuvcast query output", U::STORAGE | U::COPY_SRC),
            offsets: Scratch::new("tuvcast query offsets", U::STORAGE | U::COPY_DST),
            readback: Scratch::new("tuvcast query readback", U::MAP_READ | U::COPY_DST),
        })
    }

    pub fn options(&self) -> &RayCasterOptions {
        &self.opts
    }

    /// Bytes of internal GPU buffers held, for leak checks.
    pub fn scratch_bytes(&self) -> u64 {
        let q: u64 = self.queries.iter().map(|q| q.scratch_bytes()).sum();
        q + self.rays.bytes() + self.out.bytes() + self.offsets.bytes() + self.readback.bytes()
    }

    /// Per ray, whether anything lies in (t_min, t_max).
    pub fn any(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        rays: &[RayDesc],
    ) -> Result<Vec<bool>> {
        let n = self.per_ray(device, queue, scene, rays, HitsKind::Any)?;
        Ok(n.into_iter().map(|x| x != 0).collect())
    }

    /// Per ray, the number of hits in (t_min, t_max).
    pub fn count(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        rays: &[RayDesc],
    ) -> Result<Vec<u32>> {
        self.per_ray(device, queue, scene, rays, HitsKind::Count)
    }

    /// Every hit in (t_min, t_max) of every ray, sorted per ray by (t, id): count, scan,
    /// fill (exact memory), sort (on the GPU).
    pub fn list(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        rays: &[RayDesc],
    ) -> Result<HitList> {
        let counts = self.count(device, queue, scene, rays)?;
        let offsets = exclusive_scan(&counts)?;
        let mut hits: Vec<ListHit> = Vec::with_capacity(*offsets.last().unwrap() as usize);
        let what = || "listing ray hits".to_string();
        scoped(device, wgpu::ErrorFilter::Validation, what, || {
            for (b, part) in batches(device, rays) {
                let off: Vec<u32> = offsets[b..=b + part.len()]
                    .iter()
                    .map(|o| o - offsets[b])
                    .collect();
                let total = *off.last().unwrap();
                let longest = counts[b..b + part.len()].iter().copied().max().unwrap_or(0);
                let rb = self.upload(device, queue, part);
                let ob = self.offsets.ensure(device, off.len() as u64 * 4);
                queue.write_buffer(&ob, 0, bytemuck::cast_slice(&off));
                let bytes = total.max(1) as u64 * LIST_HIT_BYTES;
                let lb = self.out.ensure(device, bytes);
                let q = self.query(device, HitsKind::Fill)?;
                let output = QueryOutput::List {
                    offsets: &ob,
                    list: &lb,
                    total,
                    longest,
                };
                q.prepare(device, queue, scene, &rb, part.len() as u32, output)?;
                let back = self.readback.ensure(device, bytes);
                self.run(device, queue, HitsKind::Fill, &lb, &back, bytes)?;
                hits.extend(read_pod::<ListHit>(device, &back, total as usize)?);
            }
            Ok(())
        })?;
        Ok(HitList {
            t: hits.iter().map(|h| h.t).collect(),
            uv: hits.iter().map(|h| [h.u, h.v]).collect(),
            instance_ids: hits.iter().map(|h| h.instance).collect(),
            ids: hits.iter().map(|h| h.id).collect(),
            offsets,
        })
    }

    /// The any-hit or count query: one `u32` per ray.
    fn per_ray(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        rays: &[RayDesc],
        kind: HitsKind,
    ) -> Result<Vec<u32>> {
        // Reordered as the options' RaySort says (same answers, put back in the caller's
        // order): neighbouring invocations then walk mostly the same nodes (docs/rays.md).
        let order = sort::cast_order(rays, self.opts.ray_sort);
        let sorted = order.as_ref().map(|o| sort::gather(rays, o));
        let rays = sorted.as_deref().unwrap_or(rays);
        let mut out = Vec::with_capacity(rays.len());
        let what = || format!("the {} query", kind.name());
        scoped(device, wgpu::ErrorFilter::Validation, what, || {
            for (_, part) in batches(device, rays) {
                let rb = self.upload(device, queue, part);
                let bytes = part.len() as u64 * FLAG_BYTES;
                let ob = self.out.ensure(device, bytes);
                let q = self.query(device, kind)?;
                let n = part.len() as u32;
                q.prepare(device, queue, scene, &rb, n, QueryOutput::PerRay(&ob))?;
                let back = self.readback.ensure(device, bytes);
                self.run(device, queue, kind, &ob, &back, bytes)?;
                out.extend(read_pod::<u32>(device, &back, part.len())?);
            }
            Ok(())
        })?;
        Ok(match &order {
            Some(o) => sort::scatter(&out, o),
            None => out,
        })
    }

    fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        rays: &[RayDesc],
    ) -> wgpu::Buffer {
        let rb = self
            .rays
            .ensure(device, rays.len().max(1) as u64 * RAY_BYTES);
        queue.write_buffer(&rb, 0, bytemuck::cast_slice(rays));
        rb
    }

    /// The query of `kind`, made on first use.
    fn query(&mut self, device: &wgpu::Device, kind: HitsKind) -> Result<&mut HitQuery> {
        let i = match self.queries.iter().position(|q| q.kind() == kind) {
            Some(i) => i,
            None => {
                self.queries.push(HitQuery::new(device, self.opts, kind)?);
                self.queries.len() - 1
            }
        };
        Ok(&mut self.queries[i])
    }

    /// Encodes the prepared query of `kind` (with more continuation rounds while a
    /// two-level walk has rays left), then copies `bytes` of `out` into `back`.
    fn run(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        kind: HitsKind,
        out: &wgpu::Buffer,
        back: &wgpu::Buffer,
        bytes: u64,
    ) -> Result<()> {
        let q = self.query(device, kind)?;
        let mut enc = encoder(device);
        q.encode(&mut enc)?;
        if !q.is_complete() {
            q.copy_pending(&mut enc);
            queue.submit([enc.finish()]);
            while q.read_pending(device)? {
                let mut more = encoder(device);
                q.encode_continuation(&mut more)?;
                q.copy_pending(&mut more);
                queue.submit([more.finish()]);
            }
            enc = encoder(device);
        }
        enc.copy_buffer_to_buffer(out, 0, back, 0, bytes);
        queue.submit([enc.finish()]);
        Ok(())
    }
}

/// `rays` in host batches (first index, slice) that fit one storage binding, at most 1 Mi rays
/// each.
fn batches<'a>(
    device: &wgpu::Device,
    rays: &'a [RayDesc],
) -> impl Iterator<Item = (usize, &'a [RayDesc])> {
    let max_binding = device.limits().max_storage_buffer_binding_size;
    let per = (max_binding / RAY_BYTES).clamp(1, 1 << 20) as usize;
    rays.chunks(per).enumerate().map(move |(i, c)| (i * per, c))
}
