//! [`HitQuery`]: one all-hits query (any hit, count, or the fill of a count-then-fill list)
//! over the caller's buffers, recorded into the caller's encoder (semantics and layouts:
//! [`super`]).

use super::super::batch::ray_params;
use super::super::RAY_BYTES;
use crate::error::{Error, Result};
use crate::gpu::kit::bind::{entry, params_entry, prefix, storage_entry, OUTPUT, RAYS};
use crate::gpu::kit::params::{offset, slot_binding};
use crate::gpu::kit::{
    compute_pipeline_with, pass_layout_entries, scoped, Output, ParamSlots, Scratch,
};
use crate::gpu::pass::resume::{resume_entry, Resume, ResumeBinding};
use crate::gpu::pass::steps::check_buffer;
use crate::gpu::pass::RayCasterOptions;
use crate::gpu::plan::{ray_steps, resume_dispatches, resume_ray_groups};
use crate::gpu::scene::{GpuScene, Stamp};
use crate::layout::{RayParams, ResumeHead, SortParams, CARRY_BYTES, LIST_HIT_BYTES};
use crate::methods::Method;
use crate::shaders::binding_map::{LIST_INSTANCES, LIST_OFFSETS, QUERY_CARRY};
use crate::shaders::{self, HitsKind, Traversal};

/// Bytes per ray of an any-hit or count output (one `u32`).
pub const FLAG_BYTES: u64 = 4;

/// One dispatch of a prepared query.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Step {
    /// A direct dispatch: (param slot, workgroups x, y).
    Cast(u32, u32, u32),
    /// Arms the next continuation ([`Resume::arm`]).
    Arm,
    /// The BVH continuation over the whole batch, indirect, with this param slot.
    Resume(u32),
    /// One round of the list sort: (sort param slot, workgroups x, y).
    Sort(u32, u32, u32),
}

struct Prepared {
    bind_group: Option<wgpu::BindGroup>,
    /// The fill's sort rounds' bind group.
    sort: Option<wgpu::BindGroup>,
    steps: Vec<Step>,
    resume: Option<ResumeBinding>,
    scene: Stamp,
    traversal: Traversal,
    complete: bool,
}

/// What a query writes: the output buffer, and for [`HitsKind::Fill`] the offsets.
#[derive(Clone, Copy, Debug)]
pub enum QueryOutput<'a> {
    /// [`HitsKind::Any`] or [`HitsKind::Count`]: room for `count` `u32`s (usage `STORAGE`).
    PerRay(&'a wgpu::Buffer),
    /// [`HitsKind::Fill`]: `offsets` holds `count + 1` `u32`s (ray r's hits go to
    /// `offsets[r] .. offsets[r + 1]`, the exclusive scan of the counts,
    /// [`super::exclusive_scan`]), `list` room for `total` = `offsets[count]`
    /// [`ListHit`](crate::layout::ListHit)s (20 bytes each). Both usage `STORAGE`.
    /// `longest` is the largest count: the sort records that many rounds (fewer leave the
    /// longer segments unsorted).
    List {
        offsets: &'a wgpu::Buffer,
        list: &'a wgpu::Buffer,
        total: u32,
        longest: u32,
    },
}

/// The pipelines of one [`HitsKind`] over the triangle list and the BVH (the two-level one
/// made by the first two-level `prepare`), the parameter slots, the per-ray carry buffer
/// and the continuation's resume state.
///
/// As [`RayBatch`](crate::RayBatch): [`HitQuery::prepare`] writes parameters with the queue
/// and binds the buffers; [`HitQuery::encode`] only records dispatches into the caller's
/// encoder (it never submits or polls).
pub struct HitQuery {
    opts: RayCasterOptions,
    kind: HitsKind,
    list: wgpu::ComputePipeline,
    bvh: wgpu::ComputePipeline,
    two_level: Option<wgpu::ComputePipeline>,
    /// The fill's sort rounds (hits_sort.wgsl) and their parameters.
    sort: Option<(wgpu::ComputePipeline, ParamSlots)>,
    params: ParamSlots,
    carry: Scratch,
    resume: Resume,
    prepared: Option<Prepared>,
}

impl HitQuery {
    /// Builds `kind`'s pipelines for `opts.method` over the list and the BVH.
    pub fn new(device: &wgpu::Device, opts: RayCasterOptions, kind: HitsKind) -> Result<HitQuery> {
        opts.validate()?;
        let m = opts.method;
        let what = || format!("creating the {} {} query pipelines", m.name(), kind.name());
        let (list, bvh, resume, sort) =
            scoped(device, wgpu::ErrorFilter::Validation, what, || {
                Ok((
                    query_pipeline(device, opts, kind, Traversal::List),
                    query_pipeline(device, opts, kind, Traversal::Bvh),
                    Resume::new(device),
                    (kind == HitsKind::Fill).then(|| {
                        (
                            sort_pipeline(device),
                            ParamSlots::new("tuvcast sort params"),
                        )
                    }),
                ))
            })?;
        use wgpu::BufferUsages as U;
        Ok(HitQuery {
            opts,
            kind,
            list,
            bvh,
            two_level: None,
            sort,
            params: ParamSlots::new("tuvcast query params"),
            carry: Scratch::new("tuvcast query carry", U::STORAGE),
            resume,
            prepared: None,
        })
    }

    pub fn kind(&self) -> HitsKind {
        self.kind
    }

    pub fn options(&self) -> &RayCasterOptions {
        &self.opts
    }

    /// Bytes of internal buffers held (parameters, carry, resume state), for leak checks.
    pub fn scratch_bytes(&self) -> u64 {
        self.params.bytes() + self.carry.bytes() + self.resume.bytes()
    }

    /// Number of dispatches the last [`HitQuery::prepare`] planned.
    pub fn dispatch_count(&self) -> usize {
        self.prepared.as_ref().map_or(0, |p| p.steps.len())
    }

    /// Binds `scene`, the caller's `rays` (`count` [`RayDesc`](crate::RayDesc)s, usage
    /// `STORAGE`) and `output` (which must match the query's kind), and writes the dispatch
    /// parameters with `queue`. Call again when any of them changes. `count == 0` records
    /// nothing.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        rays: &wgpu::Buffer,
        count: u32,
        output: QueryOutput<'_>,
    ) -> Result<()> {
        scene.check_serves(self.opts.method, "query")?;
        check_buffer(device, "rays", rays, (count, "rays"), RAY_BYTES)?;
        let (out, out_bytes, offsets) = match (self.kind, output) {
            (HitsKind::Any | HitsKind::Count, QueryOutput::PerRay(b)) => {
                check_buffer(device, "output", b, (count, "rays"), FLAG_BYTES)?;
                (b, count as u64 * FLAG_BYTES, None)
            }
            (
                HitsKind::Fill,
                QueryOutput::List {
                    offsets,
                    list,
                    total,
                    longest,
                },
            ) => {
                check_buffer(device, "offsets", offsets, (count + 1, "offsets"), 4)?;
                check_buffer(device, "list", list, (total.max(1), "hits"), LIST_HIT_BYTES)?;
                let bytes = total.max(1) as u64 * LIST_HIT_BYTES;
                (list, bytes, Some((offsets, total, longest)))
            }
            (k, _) => {
                return Err(Error::InvalidArgument(format!(
                    "a {} query was given the wrong kind of output",
                    k.name()
                )))
            }
        };
        let traversal = if scene.is_two_level() {
            Traversal::TwoLevel
        } else if scene.is_bvh() {
            Traversal::Bvh
        } else {
            Traversal::List
        };
        if count == 0 {
            self.prepared = Some(Prepared {
                bind_group: None,
                sort: None,
                steps: Vec::new(),
                resume: None,
                scene: scene.stamp(),
                traversal,
                complete: true,
            });
            return Ok(());
        }
        if traversal == Traversal::TwoLevel && self.two_level.is_none() {
            let (m, k) = (self.opts.method, self.kind);
            let what = || format!("creating the {} two-level {} query", m.name(), k.name());
            self.two_level = Some(scoped(device, wgpu::ErrorFilter::Validation, what, || {
                Ok(query_pipeline(device, self.opts, k, Traversal::TwoLevel))
            })?);
        }
        let max_groups = device.limits().max_compute_workgroups_per_dimension;
        let (slots, mut steps, complete, resume) = if traversal == Traversal::List {
            let (slots, steps) = self.list_plan(scene, count, max_groups);
            (slots, steps, true, None)
        } else {
            let [gx, gy] = resume_ray_groups(count, max_groups);
            let at = |first_chunk| RayParams {
                ray_count: count,
                tri_count: scene.triangle_count,
                first_chunk,
                ..Default::default()
            };
            let o = &self.opts;
            // The first dispatch starts every ray at the root with the continuation's
            // budget, so it is one of the dispatches the bound counts.
            let bound = resume_dispatches(scene.walk_steps(), 0, o.bvh_budget);
            let n = if traversal == Traversal::TwoLevel {
                bound.min(o.two_level_round)
            } else {
                bound
            };
            let mut steps = vec![Step::Cast(0, gx, gy)];
            for _ in 0..n {
                steps.extend([Step::Arm, Step::Resume(1)]);
            }
            steps.push(Step::Arm);
            let head = ResumeHead {
                groups: [gx, gy, 1],
                walk_budget: o.bvh_budget,
                resume_budget: o.bvh_budget,
                rays: count,
                ..Default::default()
            };
            let two = traversal == Traversal::TwoLevel;
            let r = self.resume.prepare(device, queue, head, two);
            (vec![at(1), at(0)], steps, n == bound, Some(r))
        };
        let params = self.params.write(device, queue, &slots);
        let carry = self.carry.ensure(device, count as u64 * CARRY_BYTES);
        let mut entries = vec![
            entry(0, slot_binding::<RayParams>(&params)),
            entry(OUTPUT, prefix(out, out_bytes)),
            entry(RAYS, prefix(rays, count as u64 * RAY_BYTES)),
            entry(QUERY_CARRY, prefix(&carry, count as u64 * CARRY_BYTES)),
        ];
        if let Some((o, _, _)) = offsets {
            entries.push(entry(LIST_OFFSETS, prefix(o, (count as u64 + 1) * 4)));
            let table = scene.instance_first.as_entire_binding();
            entries.push(entry(LIST_INSTANCES, table));
        }
        entries.extend(scene.bind_entries());
        if let Some(r) = &resume {
            entries.push(resume_entry(&r.state));
        }
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("tuvcast query"),
            layout: &self.pipeline(traversal).get_bind_group_layout(0),
            entries: &entries,
        });
        let sort = match (offsets, &mut self.sort) {
            (Some((o, total, longest)), Some((pipeline, slots))) if total > 1 => {
                let at = |parity| SortParams {
                    hits: total,
                    rays: count,
                    parity,
                    _pad: 0,
                };
                let params = slots.write(device, queue, &[at(0), at(1)]);
                let [gx, gy] = resume_ray_groups(total, max_groups);
                steps.extend((0..longest).map(|k| Step::Sort(k % 2, gx, gy)));
                Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("tuvcast sort"),
                    layout: &pipeline.get_bind_group_layout(0),
                    entries: &[
                        entry(0, slot_binding::<SortParams>(&params)),
                        entry(1, prefix(out, out_bytes)),
                        entry(2, prefix(o, (count as u64 + 1) * 4)),
                    ],
                }))
            }
            _ => None,
        };
        self.prepared = Some(Prepared {
            bind_group: Some(bind_group),
            sort,
            steps,
            resume,
            scene: scene.stamp(),
            traversal,
            complete,
        });
        Ok(())
    }

    /// The list's plan: per block of rays, one dispatch per triangle chunk.
    fn list_plan(
        &self,
        scene: &GpuScene,
        count: u32,
        max_groups: u32,
    ) -> (Vec<RayParams>, Vec<Step>) {
        let o = &self.opts;
        let plan = ray_steps(
            count,
            scene.triangle_count,
            false,
            o.max_chunk,
            o.max_tests_per_dispatch,
            max_groups,
        );
        let slots = plan.iter().map(ray_params).collect();
        let steps = (0..)
            .zip(&plan)
            .map(|(i, s)| Step::Cast(i, s.groups, 1))
            .collect();
        (slots, steps)
    }

    fn pipeline(&self, traversal: Traversal) -> &wgpu::ComputePipeline {
        match (traversal, &self.two_level) {
            (Traversal::List, _) => &self.list,
            (Traversal::TwoLevel, Some(t)) => t,
            _ => &self.bvh,
        }
    }

    /// Whether [`HitQuery::encode`] alone finishes every ray: false only for a two-level
    /// scene whose worst case needs more than one round of the continuation, as
    /// [`RayBatch::is_complete`](crate::RayBatch::is_complete) says: then submit
    /// [`HitQuery::copy_pending`], and while [`HitQuery::read_pending`] says so record
    /// [`HitQuery::encode_continuation`].
    pub fn is_complete(&self) -> bool {
        self.prepared.as_ref().is_none_or(|p| p.complete)
    }

    /// Records the prepared dispatches into `encoder`, in one compute pass.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        self.encode_steps(encoder, false)
    }

    /// Records one more round of the continuation.
    pub fn encode_continuation(&self, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        self.encode_steps(encoder, true)
    }

    /// Records a copy of the continuation's state for [`HitQuery::read_pending`].
    pub fn copy_pending(&self, encoder: &mut wgpu::CommandEncoder) {
        self.resume.copy_pending(encoder);
    }

    /// Whether the work submitted up to the last [`HitQuery::copy_pending`] left a ray
    /// unfinished (waits for it).
    pub fn read_pending(&self, device: &wgpu::Device) -> Result<bool> {
        self.resume.read_pending(device)
    }

    fn encode_steps(&self, encoder: &mut wgpu::CommandEncoder, continuation: bool) -> Result<()> {
        let p = self.prepared.as_ref().ok_or_else(|| {
            Error::InvalidArgument("HitQuery::encode called before prepare".into())
        })?;
        p.scene.check("HitQuery")?;
        let Some(bind_group) = &p.bind_group else {
            return Ok(());
        };
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("tuvcast query"),
            timestamp_writes: None,
        });
        let pipeline = self.pipeline(p.traversal);
        let from = if continuation {
            (p.steps.iter().position(|s| matches!(s, Step::Resume(_)))).unwrap_or(p.steps.len())
        } else {
            0
        };
        for &step in &p.steps[from..] {
            match (step, &p.resume) {
                (Step::Cast(slot, gx, gy), _) => {
                    pass.set_pipeline(pipeline);
                    pass.set_bind_group(0, bind_group, &[offset(slot)]);
                    pass.dispatch_workgroups(gx, gy, 1);
                }
                (Step::Sort(slot, gx, gy), _) => {
                    let (Some((pipeline, _)), Some(bg)) = (&self.sort, &p.sort) else {
                        continue;
                    };
                    pass.set_pipeline(pipeline);
                    pass.set_bind_group(0, bg, &[offset(slot)]);
                    pass.dispatch_workgroups(gx, gy, 1);
                }
                (Step::Arm, Some(r)) => self.resume.arm(&mut pass, r),
                (Step::Resume(slot), Some(_)) => {
                    pass.set_pipeline(pipeline);
                    pass.set_bind_group(0, bind_group, &[offset(slot)]);
                    self.resume.resume(&mut pass);
                }
                (_, None) => {
                    return Err(Error::InvalidArgument(
                        "a continuation step in a query without a BVH".into(),
                    ))
                }
            }
        }
        Ok(())
    }
}

/// The list sort's pipeline (hits_sort.wgsl): params, the list, the offsets.
fn sort_pipeline(device: &wgpu::Device) -> wgpu::ComputePipeline {
    let entries = [
        params_entry(std::mem::size_of::<SortParams>() as u64),
        storage_entry(1, false),
        storage_entry(2, true),
    ];
    let source = shaders::hits_sort_module();
    compute_pipeline_with(device, "tuvcast sort", &source, "sort_round", &entries, &[])
}

/// `kind`'s pipeline over `traversal`: the cast layout (rays, output, BVH where walked) plus
/// the carry and, for a fill, the offsets.
fn query_pipeline(
    device: &wgpu::Device,
    opts: RayCasterOptions,
    kind: HitsKind,
    traversal: Traversal,
) -> wgpu::ComputePipeline {
    let params = std::mem::size_of::<RayParams>() as u64;
    let bvh = traversal != Traversal::List;
    let mut entries = pass_layout_entries(params, Output::HitsAndRays, bvh);
    entries.push(storage_entry(QUERY_CARRY, false));
    if kind == HitsKind::Fill {
        entries.push(storage_entry(LIST_OFFSETS, true));
        entries.push(storage_entry(LIST_INSTANCES, true));
    }
    let source = shaders::hits_module(opts.method, kind, traversal);
    let entry_point = shaders::hits_entry(traversal);
    // The watertight methods decide ties for one triangle only (watertight_common.wgsl).
    let ties: &[(&str, f64)] = match opts.method {
        Method::Watertight | Method::WatertightNoF64 => &[("ties_once", 1.0)],
        _ => &[],
    };
    compute_pipeline_with(
        device,
        "tuvcast query",
        &source,
        entry_point,
        &entries,
        ties,
    )
}
