//! [`RayBatch`]: the ray-batch pass over the caller's buffers (semantics: [`super`]).

use super::{HIT_BYTES, RAY_BYTES};
use crate::error::{Error, Result};
use crate::gpu::kit::bind::{entry, prefix, OUTPUT, RAYS};
use crate::gpu::kit::params::slot_binding;
use crate::gpu::kit::{compute_pipeline, pass_layout_entries, scoped, Output, ParamSlots};
use crate::gpu::pass::resume::{resume_entry, Resume, ResumeBinding};
use crate::gpu::pass::steps::{
    cast_steps, check_buffer, push_resume_rounds, record_steps, Step, StepBindings,
};
use crate::gpu::pass::RayCasterOptions;
use crate::gpu::plan::{ray_steps, resume_ray_groups, walk_budget, RayStep};
use crate::gpu::scene::{GpuScene, Stamp};
use crate::layout::{RayParams, ResumeHead};
use crate::shaders;

struct PreparedBatch {
    bind_group: Option<wgpu::BindGroup>,
    steps: Vec<Step>,
    /// A BVH batch's continuation: its bind group and the resume state.
    resume: Option<(wgpu::BindGroup, ResumeBinding)>,
    /// The scene's generation the bind group was built at.
    scene: Stamp,
    /// Whether the scene is two-level (the BVH steps run the two-level pipelines).
    two_level: bool,
    /// Whether the steps' continuation covers every ray's worst case (else one round,
    /// `RayCasterOptions::two_level_round`: see [`RayBatch::is_complete`]).
    complete: bool,
}

/// A BVH batch's first pass and continuation.
struct BvhPair {
    first: wgpu::ComputePipeline,
    resume: wgpu::ComputePipeline,
}

impl BvhPair {
    /// `module`'s `cast_rays_bvh` and `resume_rays`.
    fn new(device: &wgpu::Device, module: &str) -> BvhPair {
        BvhPair {
            first: rays_pipeline(device, module, "cast_rays_bvh", true),
            resume: rays_pipeline(device, module, "resume_rays", true),
        }
    }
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
    /// The BVH first pass and its continuation (`resume_rays`, [`crate::gpu::plan`], the
    /// budget).
    bvh: BvhPair,
    /// The same over two levels, made by the first `prepare` with a two-level scene (a
    /// shader compile each, which most batches never need).
    two_level: Option<BvhPair>,
    params: ParamSlots,
    resume: Resume,
    prepared: Option<PreparedBatch>,
}

impl RayBatch {
    /// Builds the ray-batch pipelines for `opts.method`: the plain list, the BVH first pass and
    /// its continuation.
    pub fn new(device: &wgpu::Device, opts: RayCasterOptions) -> Result<RayBatch> {
        opts.validate()?;
        let m = opts.method;
        let what = || format!("creating the {} ray-batch pipelines", m.name());
        let (pipeline, bvh, resume) = scoped(device, wgpu::ErrorFilter::Validation, what, || {
            Ok((
                rays_pipeline(device, &shaders::rays_module(m), "cast_rays", false),
                BvhPair::new(device, &shaders::rays_bvh_module(m)),
                Resume::new(device),
            ))
        })?;
        Ok(RayBatch {
            opts,
            pipeline,
            bvh,
            two_level: None,
            params: ParamSlots::new("tuvcast ray params"),
            resume,
            prepared: None,
        })
    }

    pub fn options(&self) -> &RayCasterOptions {
        &self.opts
    }

    /// Bytes of internal buffers this batch holds (its parameter buffer), for leak checks.
    pub fn scratch_bytes(&self) -> u64 {
        self.params.bytes() + self.resume.bytes()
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
            check_buffer(device, name, buf, (count, "rays"), per)?;
        }
        if count == 0 {
            self.prepared = Some(PreparedBatch {
                bind_group: None,
                steps: Vec::new(),
                resume: None,
                scene: scene.stamp(),
                two_level: false,
                complete: true,
            });
            return Ok(());
        }
        let two_level = scene.is_two_level();
        if two_level && self.two_level.is_none() {
            let m = self.opts.method;
            let what = || format!("creating the {} two-level ray-batch pipelines", m.name());
            self.two_level = Some(scoped(device, wgpu::ErrorFilter::Validation, what, || {
                Ok(BvhPair::new(device, &shaders::rays_tlas_module(m)))
            })?);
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
        let mut slots: Vec<RayParams> = plan.iter().map(ray_params).collect();
        let mut steps = cast_steps(plan.iter().map(|s| s.groups));
        let mut complete = true;
        let resume = match scene.bvh_info() {
            Some(_) => {
                // The continuation over the whole batch (its own slot), after every block.
                let slot = slots.len() as u32;
                slots.push(RayParams {
                    ray_count: count,
                    tri_count: scene.triangle_count,
                    last_chunk: 1,
                    ..Default::default()
                });
                let round = two_level.then_some(o.two_level_round);
                complete =
                    push_resume_rounds(&mut steps, slot, scene.walk_steps(), o.bvh_budget, round);
                let [gx, gy] = resume_ray_groups(count, max_groups);
                let head = ResumeHead {
                    groups: [gx, gy, 1],
                    walk_budget: walk_budget(o.bvh_budget, device.adapter_info().subgroup_max_size),
                    resume_budget: o.bvh_budget,
                    rays: count,
                    ..Default::default()
                };
                Some(self.resume.prepare(device, queue, head, two_level))
            }
            None => None,
        };
        let params = self.params.write(device, queue, &slots);
        let pair = self.pair(two_level);
        let pipeline = if bvh { &pair.first } else { &self.pipeline };
        let mut entries = vec![
            entry(0, slot_binding::<RayParams>(&params)),
            entry(OUTPUT, prefix(hits, count as u64 * HIT_BYTES)),
            entry(RAYS, prefix(rays, count as u64 * RAY_BYTES)),
        ];
        entries.extend(scene.bind_entries());
        let state = resume.as_ref().map(|r| r.state.clone());
        entries.extend(state.as_ref().map(resume_entry));
        let group = |pipeline: &wgpu::ComputePipeline| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("tuvcast rays"),
                layout: &pipeline.get_bind_group_layout(0),
                entries: &entries,
            })
        };
        let bind_group = group(pipeline);
        let resume = resume.map(|r| (group(&pair.resume), r));
        self.prepared = Some(PreparedBatch {
            bind_group: Some(bind_group),
            steps,
            resume,
            scene: scene.stamp(),
            two_level,
            complete,
        });
        Ok(())
    }

    /// Whether [`RayBatch::encode`] alone finishes every ray: false only for a two-level
    /// scene whose worst case needs more than one round of the continuation
    /// (`RayCasterOptions::two_level_round`). Then check [`RayBatch::read_pending`] after submitting
    /// [`RayBatch::copy_pending`], and record [`RayBatch::encode_continuation`] while it is set
    /// (as `RayCaster::is_complete` says for images; `Renderer::cast_rays` does this).
    pub fn is_complete(&self) -> bool {
        self.prepared.as_ref().is_none_or(|p| p.complete)
    }

    /// Records one more round of the continuation.
    pub fn encode_continuation(&self, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        self.encode_steps(encoder, true, None)
    }

    /// Records a copy of the continuation's state for [`RayBatch::read_pending`].
    pub fn copy_pending(&self, encoder: &mut wgpu::CommandEncoder) {
        self.resume.copy_pending(encoder);
    }

    /// Whether the work submitted up to the last [`RayBatch::copy_pending`] left a ray
    /// unfinished (waits for it).
    pub fn read_pending(&self, device: &wgpu::Device) -> Result<bool> {
        self.resume.read_pending(device)
    }

    /// The BVH pipelines for a one- or two-level scene (the two-level ones once made).
    fn pair(&self, two_level: bool) -> &BvhPair {
        match &self.two_level {
            Some(t) if two_level => t,
            _ => &self.bvh,
        }
    }

    /// Records the prepared batch's dispatches into `encoder`, in one compute pass.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        self.encode_steps(encoder, false, None)
    }

    /// As [`RayBatch::encode`], with GPU timestamps written at the start and end of the pass
    /// (for `tuvcast bench rays`' kernel times; needs `Features::TIMESTAMP_QUERY`).
    pub fn encode_timed(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        timestamps: wgpu::ComputePassTimestampWrites,
    ) -> Result<()> {
        self.encode_steps(encoder, false, Some(timestamps))
    }

    /// The prepared steps, or with `continuation` only those from the first continuation on
    /// (the last arm has armed it already: see `Plan::continuation`).
    fn encode_steps(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        continuation: bool,
        timestamp_writes: Option<wgpu::ComputePassTimestampWrites>,
    ) -> Result<()> {
        let p = self.prepared.as_ref().ok_or_else(|| {
            Error::InvalidArgument("RayBatch::encode called before prepare".into())
        })?;
        p.scene.check("RayBatch")?;
        let Some(bind_group) = &p.bind_group else {
            return Ok(());
        };
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("tuvcast rays"),
            timestamp_writes,
        });
        let pair = self.pair(p.two_level);
        let cast = if p.resume.is_some() {
            &pair.first
        } else {
            &self.pipeline
        };
        let bindings = StepBindings {
            cast,
            bind_group,
            resume: (p.resume.as_ref()).map(|(bg, r)| (&pair.resume, bg, r)),
        };
        record_steps(
            &mut pass,
            &p.steps,
            continuation,
            &bindings,
            &self.resume,
            "batch",
        )
    }
}

/// One planned dispatch's parameters (shared with the all-hits queries' list path).
pub(super) fn ray_params(s: &RayStep) -> RayParams {
    RayParams {
        ray_first: s.ray_first,
        ray_count: s.ray_count,
        tri_first: s.chunk.first,
        tri_count: s.chunk.count,
        first_chunk: u32::from(s.first_chunk),
        last_chunk: u32::from(s.last_chunk),
        _pad: [0; 2],
    }
}

fn rays_pipeline(
    device: &wgpu::Device,
    source: &str,
    entry_point: &str,
    bvh: bool,
) -> wgpu::ComputePipeline {
    let params = std::mem::size_of::<RayParams>() as u64;
    let entries = pass_layout_entries(params, Output::HitsAndRays, bvh);
    compute_pipeline(device, "tuvcast rays", source, entry_point, &entries)
}
