//! [`SliceCaster`]: the host side of [`Renderer::cast_rays`](crate::Renderer::cast_rays), which
//! casts rays from a slice through a [`RayBatch`] and its own upload, hits and readback
//! buffers.

use super::{sort, RayBatch, RayDesc, RayHit, RayResults, RAY_BYTES};
use crate::error::Result;
use crate::gpu::kit::{read_pod, scoped, Scratch};
use crate::gpu::pass::RayCasterOptions;
use crate::gpu::plan::{BVH_TESTS_PER_RAY, RAY_WORKGROUP};
use crate::gpu::scene::GpuScene;

/// The batch pipeline and the upload / hits / readback buffers, reused while large enough.
pub(crate) struct SliceCaster {
    batch: RayBatch,
    rays: Scratch,
    hits: Scratch,
    readback: Scratch,
}

impl SliceCaster {
    pub(crate) fn new(device: &wgpu::Device, opts: RayCasterOptions) -> Result<SliceCaster> {
        use wgpu::BufferUsages as U;
        Ok(SliceCaster {
            batch: RayBatch::new(device, opts)?,
            rays: Scratch::new("tuvcast rays", U::STORAGE | U::COPY_DST),
            hits: Scratch::new("tuvcast ray hits", U::STORAGE | U::COPY_SRC),
            readback: Scratch::new("tuvcast ray readback", U::MAP_READ | U::COPY_DST),
        })
    }

    pub(crate) fn scratch_bytes(&self) -> u64 {
        self.batch.scratch_bytes() + self.rays.bytes() + self.hits.bytes() + self.readback.bytes()
    }

    /// Casts `rays` in host batches that fit one storage binding, submitting and waiting per
    /// batch, with at most `tests_per_submit` ray–triangle tests per submission; reordered
    /// first as the options' [`RaySort`](super::RaySort) says ([`sort::cast_order`]), the hits
    /// returned in the caller's order.
    pub(crate) fn cast(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        rays: &[RayDesc],
        tests_per_submit: u64,
    ) -> Result<RayResults> {
        let order = sort::cast_order(rays, self.batch.options().ray_sort);
        let sorted = order.as_ref().map(|o| sort::gather(rays, o));
        let rays = sorted.as_deref().unwrap_or(rays);
        let max_binding = device.limits().max_storage_buffer_binding_size;
        // Rays per host batch: one binding's worth, and at most 1 Mi rays (32 MiB per buffer).
        let per_batch = (max_binding / RAY_BYTES).clamp(1, 1 << 20) as usize;
        let tris = if scene.is_bvh() {
            BVH_TESTS_PER_RAY
        } else {
            (scene.triangle_count as u64).max(1)
        };
        let per_submit = (tests_per_submit / tris).clamp(RAY_WORKGROUP as u64, 1 << 20) as usize;
        let per_batch = per_batch.min(per_submit);
        let mut hits = Vec::with_capacity(rays.len());
        let what = || "casting rays".to_string();
        scoped(device, wgpu::ErrorFilter::Validation, what, || {
            for part in rays.chunks(per_batch) {
                let bytes = part.len() as u64 * RAY_BYTES;
                let rb = self.rays.ensure(device, bytes);
                let hb = self.hits.ensure(device, bytes);
                let back = self.readback.ensure(device, bytes);
                queue.write_buffer(&rb, 0, bytemuck::cast_slice(part));
                self.batch
                    .prepare(device, queue, scene, &rb, part.len() as u32, &hb)?;
                let mut enc = encoder(device);
                self.batch.encode(&mut enc)?;
                // More rounds of a two-level continuation while rays are left
                // (`RayBatch::is_complete`).
                if !self.batch.is_complete() {
                    self.batch.copy_pending(&mut enc);
                    queue.submit([enc.finish()]);
                    while self.batch.read_pending(device)? {
                        let mut more = encoder(device);
                        self.batch.encode_continuation(&mut more)?;
                        self.batch.copy_pending(&mut more);
                        queue.submit([more.finish()]);
                    }
                    enc = encoder(device);
                }
                enc.copy_buffer_to_buffer(&hb, 0, &back, 0, bytes);
                queue.submit([enc.finish()]);
                hits.extend(read_pod::<RayHit>(device, &back, part.len())?);
            }
            Ok(())
        })?;
        let invalid_rays = hits.iter().filter(|h| h.is_invalid()).count();
        if let Some(o) = &order {
            hits = sort::scatter(&hits, o);
        }
        Ok(RayResults { hits, invalid_rays })
    }
}

fn encoder(device: &wgpu::Device) -> wgpu::CommandEncoder {
    device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("tuvcast rays"),
    })
}
