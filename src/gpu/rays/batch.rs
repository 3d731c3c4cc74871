//! [`RayBatch`]: the ray-batch pass over the caller's buffers (semantics: [`super`]).

use super::{HIT_BYTES, RAY_BYTES};
use crate::error::{Error, Result};
use crate::gpu::kit::bind::{entry, prefix, OUTPUT, RAYS};
use crate::gpu::kit::params::{offset, slot_binding};
use crate::gpu::kit::{compute_pipeline, pass_layout_entries, scoped, Output, ParamSlots};
use crate::gpu::pass::RayCasterOptions;
use crate::gpu::plan::ray_steps;
use crate::gpu::scene::{GpuScene, Stamp};
use crate::layout::RayParams;
use crate::shaders;

struct PreparedBatch {
    bind_group: Option<wgpu::BindGroup>,
    /// (param slot, workgroups) per dispatch.
    steps: Vec<(u32, u32)>,
    bvh: bool,
    /// The scene's generation the bind group was built at.
    scene: Stamp,
}

/// The ray-batch pipelines (plain list and BVH) plus their parameter buffer (grown as needed,
/// reused).
///
/// Like [`RayCaster`](crate::RayCaster): [`RayBatch::prepare`] writes the per-batch
/// parameters with the queue and binds the buffers; [`RayBatch::encode`] only records
/// dispatches into the caller's encoder (it never submits or polls).
pub struct RayBatch {
    opts: RayCasterOptions,
    pipeline: wgpu::ComputePipeline,
    bvh_pipeline: wgpu::ComputePipeline,
    params: ParamSlots,
    prepared: Option<PreparedBatch>,
}

impl RayBatch {
    /// Builds the `cast_rays` pipelines for `opts.method`: the plain list and the BVH.
    pub fn new(device: &wgpu::Device, opts: RayCasterOptions) -> Result<RayBatch> {
        opts.validate()?;
        let m = opts.method;
        let what = || format!("creating the {} ray-batch pipelines", m.name());
        let (pipeline, bvh_pipeline) = scoped(device, wgpu::ErrorFilter::Validation, what, || {
            Ok((
                rays_pipeline(device, &shaders::rays_module(m), false),
                rays_pipeline(device, &shaders::rays_bvh_module(m), true),
            ))
        })?;
        Ok(RayBatch {
            opts,
            pipeline,
            bvh_pipeline,
            params: ParamSlots::new("tuvcast ray params"),
            prepared: None,
        })
    }

    pub fn options(&self) -> &RayCasterOptions {
        &self.opts
    }

    /// Bytes of internal buffers this batch holds (its parameter buffer), for leak checks.
    pub fn scratch_bytes(&self) -> u64 {
        self.params.bytes()
    }

    /// Number of dispatches the last [`RayBatch::prepare`] planned.
    pub fn dispatch_count(&self) -> usize {
        self.prepared.as_ref().map_or(0, |p| p.steps.len())
    }

    /// Binds `scene`, the caller's `rays` buffer (`count` [`RayDesc`](super::RayDesc)s from
    /// offset 0, usage `STORAGE`) and `hits` buffer (room for `count`
    /// [`RayHit`](super::RayHit)s, usage `STORAGE`), and writes the dispatch parameters with
    /// `queue`. Call again when any of them changes. `count == 0` is allowed (nothing is
    /// recorded).
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        rays: &wgpu::Buffer,
        count: u32,
        hits: &wgpu::Buffer,
    ) -> Result<()> {
        scene.check_serves(self.opts.method, "batch")?;
        for (name, buf, per) in [("rays", rays, RAY_BYTES), ("hits", hits, HIT_BYTES)] {
            check_buffer(device, name, buf, count, per)?;
        }
        if count == 0 {
            self.prepared = Some(PreparedBatch {
                bind_group: None,
                steps: Vec::new(),
                bvh: false,
                scene: scene.stamp(),
            });
            return Ok(());
        }
        let bvh = scene.is_bvh();
        let o = &self.opts;
        let max_groups = device.limits().max_compute_workgroups_per_dimension;
        let plan = ray_steps(
            count,
            scene.triangle_count,
            bvh,
            o.max_chunk,
            o.max_tests_per_dispatch,
            max_groups,
        );
        let slots: Vec<RayParams> = plan
            .iter()
            .map(|s| RayParams {
                ray_first: s.ray_first,
                ray_count: s.ray_count,
                tri_first: s.chunk.first,
                tri_count: s.chunk.count,
                first_chunk: u32::from(s.first_chunk),
                last_chunk: u32::from(s.last_chunk),
                _pad: [0; 2],
            })
            .collect();
        let steps = (0..).zip(&plan).map(|(i, s)| (i, s.groups)).collect();
        let params = self.params.write(device, queue, &slots);
        let pipeline = if bvh {
            &self.bvh_pipeline
        } else {
            &self.pipeline
        };
        let mut entries = vec![
            entry(0, slot_binding::<RayParams>(&params)),
            entry(OUTPUT, prefix(hits, count as u64 * HIT_BYTES)),
            entry(RAYS, prefix(rays, count as u64 * RAY_BYTES)),
        ];
        entries.extend(scene.bind_entries());
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("tuvcast rays"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        self.prepared = Some(PreparedBatch {
            bind_group: Some(bind_group),
            steps,
            bvh,
            scene: scene.stamp(),
        });
        Ok(())
    }

    /// Records the prepared batch's dispatches into `encoder`, in one compute pass.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        let p = self.prepared.as_ref().ok_or_else(|| {
            Error::InvalidArgument("RayBatch::encode called before prepare".into())
        })?;
        p.scene.check("RayBatch")?;
        let Some(bind_group) = &p.bind_group else {
            return Ok(());
        };
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("tuvcast rays"),
            timestamp_writes: None,
        });
        pass.set_pipeline(if p.bvh {
            &self.bvh_pipeline
        } else {
            &self.pipeline
        });
        for &(slot, groups) in &p.steps {
            pass.set_bind_group(0, bind_group, &[offset(slot)]);
            pass.dispatch_workgroups(groups, 1, 1);
        }
        Ok(())
    }
}

/// A caller's buffer must have `STORAGE` and hold `count` elements of `per` bytes within one
/// binding.
fn check_buffer(
    device: &wgpu::Device,
    name: &str,
    buf: &wgpu::Buffer,
    count: u32,
    per: u64,
) -> Result<()> {
    if !buf.usage().contains(wgpu::BufferUsages::STORAGE) {
        return Err(Error::InvalidArgument(format!(
            "the {name} buffer lacks BufferUsages::STORAGE (has {:?})",
            buf.usage()
        )));
    }
    let need = count as u64 * per;
    if buf.size() < need {
        return Err(Error::InvalidArgument(format!(
            "the {name} buffer has {} bytes; {count} rays need {need}",
            buf.size()
        )));
    }
    let max = device.limits().max_storage_buffer_binding_size;
    if need > max {
        return Err(Error::DeviceLimit(format!(
            "{count} rays need a {need}-byte {name} binding, above the device's \
             max_storage_buffer_binding_size of {max}: split the batch"
        )));
    }
    Ok(())
}

fn rays_pipeline(device: &wgpu::Device, source: &str, bvh: bool) -> wgpu::ComputePipeline {
    let params = std::mem::size_of::<RayParams>() as u64;
    let entries = pass_layout_entries(params, Output::HitsAndRays, bvh);
    compute_pipeline(device, "tuvcast rays", source, "cast_rays", &entries)
}
