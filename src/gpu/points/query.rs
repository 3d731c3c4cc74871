//! [`PointQuery`]: the point query over the caller's buffers (semantics: [`super`]), in the
//! style of [`RayBatch`](crate::RayBatch): `new` makes the pipelines, `prepare` binds the
//! buffers and writes the parameters, `encode` only records dispatches.

use super::plan::point_walk_budget;
use super::scene::PointScene;
use crate::error::{Error, Result};
use crate::gpu::kit::bind::{
    bvh_layout_entries, entry, params_entry, prefix, storage_entry, OUTPUT, POSITIONS, RAYS,
    TRIANGLES, TRI_DATA,
};
use crate::gpu::kit::params::slot_binding;
use crate::gpu::kit::{compute_pipeline, create, scoped, ParamSlots};
use crate::gpu::pass::resume::{resume_entry, Resume, ResumeBinding};
use crate::gpu::pass::steps::{
    cast_steps, check_buffer, push_resume_rounds, record_steps, Step, StepBindings,
};
use crate::gpu::pass::RayCasterOptions;
use crate::gpu::plan::{ray_steps, resume_ray_groups};
use crate::gpu::scene::{GpuScene, Stamp};
use crate::layout::{PointParams, ResumeHead, POINT_IN_BYTES, POINT_OUT_BYTES};
use crate::shaders;
use crate::shaders::binding_map::{INSTANCE_WORLD, POINT_INSTANCE_TABLE, PSEUDO_NORMALS};

struct Prepared {
    bind_group: Option<wgpu::BindGroup>,
    steps: Vec<Step>,
    resume: Option<(wgpu::BindGroup, ResumeBinding)>,
    scene: Stamp,
    complete: bool,
}

/// The point-query pipelines (triangle list, BVH first pass and continuation; one and two
/// levels share them) and their parameter buffer.
///
/// [`PointQuery::prepare`] writes the parameters with the queue and binds the buffers;
/// [`PointQuery::encode`] only records dispatches into the caller's encoder.
pub struct PointQuery {
    opts: RayCasterOptions,
    list: wgpu::ComputePipeline,
    first: wgpu::ComputePipeline,
    resume_pipeline: wgpu::ComputePipeline,
    params: ParamSlots,
    resume: Resume,
    /// 16 bytes bound where a query has no pseudo-normals.
    dummy: wgpu::Buffer,
    prepared: Option<Prepared>,
}

/// The bind-group layout of a point pass: params, the scene, output, points, the point
/// bindings, and the BVH's where `bvh`.
fn layout(bvh: bool) -> Vec<wgpu::BindGroupLayoutEntry> {
    let params = std::mem::size_of::<PointParams>() as u64;
    let mut v = vec![
        params_entry(params),
        storage_entry(POSITIONS, true),
        storage_entry(TRIANGLES, true),
        storage_entry(OUTPUT, false),
        storage_entry(TRI_DATA, true),
        storage_entry(RAYS, true),
        storage_entry(PSEUDO_NORMALS, true),
        storage_entry(POINT_INSTANCE_TABLE, true),
        storage_entry(INSTANCE_WORLD, true),
    ];
    if bvh {
        v.extend(bvh_layout_entries());
    }
    v
}

impl PointQuery {
    /// Builds the pipelines. Of `opts`, the query uses `max_chunk` and
    /// `max_tests_per_dispatch` (the list's chunks), `bvh_budget` (Mesa 22.3's loop limit) and
    /// `two_level_round`; the method is not used (distances need no ray test).
    pub fn new(device: &wgpu::Device, opts: RayCasterOptions) -> Result<PointQuery> {
        opts.validate()?;
        let what = || "creating the point-query pipelines".to_string();
        let (list, first, resume_pipeline, resume) =
            scoped(device, wgpu::ErrorFilter::Validation, what, || {
                let bvh = shaders::points_bvh_module();
                let l = "tuvcast points";
                Ok((
                    compute_pipeline(
                        device,
                        l,
                        &shaders::points_module(),
                        "cast_points",
                        &layout(false),
                    ),
                    compute_pipeline(device, l, &bvh, "cast_points_bvh", &layout(true)),
                    compute_pipeline(device, l, &bvh, "resume_points", &layout(true)),
                    Resume::new(device),
                ))
            })?;
        // Zero-initialised by wgpu; never read (has_sign is 0 where it is bound).
        let dummy = create(
            device,
            "tuvcast points dummy",
            16,
            wgpu::BufferUsages::STORAGE,
        );
        Ok(PointQuery {
            opts,
            list,
            first,
            resume_pipeline,
            params: ParamSlots::new("tuvcast point params"),
            resume,
            dummy,
            prepared: None,
        })
    }

    pub fn options(&self) -> &RayCasterOptions {
        &self.opts
    }

    /// Bytes of internal buffers held (parameters and resume state), for leak checks.
    pub fn scratch_bytes(&self) -> u64 {
        self.params.bytes() + self.resume.bytes()
    }

    /// Number of dispatches the last [`PointQuery::prepare`] planned.
    pub fn dispatch_count(&self) -> usize {
        self.prepared.as_ref().map_or(0, |p| p.steps.len())
    }

    /// Binds `scene` with its point side `points_scene` (made for this generation of it), the
    /// caller's `points` buffer (`count` [`PointIn`](crate::layout::PointIn)s of 16 bytes from
    /// offset 0, usage `STORAGE`) and `out` buffer (room for `count`
    /// [`PointOut`](crate::layout::PointOut)s of 48 bytes, usage `STORAGE`), and writes the
    /// dispatch parameters with `queue`. Signed distances are written where `points_scene`
    /// has pseudo-normals, else NaN. `count == 0` is allowed (nothing is recorded).
    #[allow(clippy::too_many_arguments)]
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        points_scene: &PointScene,
        points: &wgpu::Buffer,
        count: u32,
        out: &wgpu::Buffer,
    ) -> Result<()> {
        points_scene
            .stamp
            .check("PointScene (made before the scene changed)")?;
        if !points_scene.stamp.same_as(&scene.stamp())
            || points_scene.triangles != scene.triangle_count()
        {
            return Err(Error::InvalidArgument(
                "the PointScene was made for another GpuScene".into(),
            ));
        }
        for (name, buf, per) in [
            ("points", points, POINT_IN_BYTES),
            ("out", out, POINT_OUT_BYTES),
        ] {
            check_buffer(device, name, buf, (count, "points"), per)?;
        }
        let stamp = scene.stamp();
        if count == 0 {
            self.prepared = Some(Prepared {
                bind_group: None,
                steps: Vec::new(),
                resume: None,
                scene: stamp,
                complete: true,
            });
            return Ok(());
        }
        let two_level = scene.is_two_level();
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
        let base = PointParams {
            has_sign: u32::from(points_scene.is_signed()),
            two_level: u32::from(two_level),
            inv_scale: points_scene.inv_scale,
            coord_scale: points_scene.coord_scale,
            ..Default::default()
        };
        let mut slots: Vec<PointParams> = (plan.iter())
            .map(|s| PointParams {
                point_first: s.ray_first,
                point_count: s.ray_count,
                tri_first: s.chunk.first,
                tri_count: s.chunk.count,
                first_chunk: u32::from(s.first_chunk),
                last_chunk: u32::from(s.last_chunk),
                ..base
            })
            .collect();
        let mut steps = cast_steps(plan.iter().map(|s| s.groups));
        let mut complete = true;
        let resume = if bvh {
            let slot = slots.len() as u32;
            slots.push(PointParams {
                point_count: count,
                tri_count: scene.triangle_count,
                first_chunk: 0,
                last_chunk: 1,
                ..base
            });
            let round = two_level.then_some(o.two_level_round);
            complete =
                push_resume_rounds(&mut steps, slot, scene.walk_steps(), o.bvh_budget, round);
            let [gx, gy] = resume_ray_groups(count, max_groups);
            let lanes = device.adapter_info().subgroup_max_size;
            let head = ResumeHead {
                groups: [gx, gy, 1],
                walk_budget: point_walk_budget(o.bvh_budget, lanes),
                resume_budget: o.bvh_budget,
                rays: count,
                ..Default::default()
            };
            Some(self.resume.prepare(device, queue, head, two_level))
        } else {
            None
        };
        let params = self.params.write(device, queue, &slots);
        let normals = points_scene.normals.as_ref().unwrap_or(&self.dummy);
        let mut entries = vec![
            entry(0, slot_binding::<PointParams>(&params)),
            entry(OUTPUT, prefix(out, count as u64 * POINT_OUT_BYTES)),
            entry(RAYS, prefix(points, count as u64 * POINT_IN_BYTES)),
            entry(PSEUDO_NORMALS, normals.as_entire_binding()),
            entry(
                POINT_INSTANCE_TABLE,
                scene.instance_first.as_entire_binding(),
            ),
            entry(INSTANCE_WORLD, points_scene.instances.as_entire_binding()),
        ];
        entries.extend(scene.bind_entries());
        let state = resume.as_ref().map(|r| r.state.clone());
        entries.extend(state.as_ref().map(resume_entry));
        let group = |pipeline: &wgpu::ComputePipeline| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("tuvcast points"),
                layout: &pipeline.get_bind_group_layout(0),
                entries: &entries,
            })
        };
        let bind_group = group(if bvh { &self.first } else { &self.list });
        let resume = resume.map(|r| (group(&self.resume_pipeline), r));
        self.prepared = Some(Prepared {
            bind_group: Some(bind_group),
            steps,
            resume,
            scene: stamp,
            complete,
        });
        Ok(())
    }

    /// Whether [`PointQuery::encode`] alone finishes every point: false only for a two-level
    /// scene whose worst case needs more than one round of the continuation; then, as for
    /// [`RayBatch`](crate::RayBatch), submit [`PointQuery::copy_pending`], check
    /// [`PointQuery::read_pending`] and record [`PointQuery::encode_continuation`] while it
    /// is set ([`super::query_points`] does).
    pub fn is_complete(&self) -> bool {
        self.prepared.as_ref().is_none_or(|p| p.complete)
    }

    /// Records the prepared query's dispatches into `encoder`, in one compute pass.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        self.encode_steps(encoder, false, None)
    }

    /// As [`PointQuery::encode`], with GPU timestamps at the start and end of the pass (for
    /// `tuvcast bench points`; needs `Features::TIMESTAMP_QUERY`).
    pub fn encode_timed(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        timestamps: wgpu::ComputePassTimestampWrites,
    ) -> Result<()> {
        self.encode_steps(encoder, false, Some(timestamps))
    }

    /// Records one more round of the continuation.
    pub fn encode_continuation(&self, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        self.encode_steps(encoder, true, None)
    }

    /// Records a copy of the continuation's state for [`PointQuery::read_pending`].
    pub fn copy_pending(&self, encoder: &mut wgpu::CommandEncoder) {
        self.resume.copy_pending(encoder);
    }

    /// Whether the work submitted up to the last [`PointQuery::copy_pending`] left a point
    /// unfinished (waits for it).
    pub fn read_pending(&self, device: &wgpu::Device) -> Result<bool> {
        self.resume.read_pending(device)
    }

    fn encode_steps(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        continuation: bool,
        timestamp_writes: Option<wgpu::ComputePassTimestampWrites>,
    ) -> Result<()> {
        let p = self.prepared.as_ref().ok_or_else(|| {
            Error::InvalidArgument("PointQuery::encode called before prepare".into())
        })?;
        p.scene.check("PointQuery")?;
        let Some(bind_group) = &p.bind_group else {
            return Ok(());
        };
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("tuvcast points"),
            timestamp_writes,
        });
        let cast = if p.resume.is_some() {
            &self.first
        } else {
            &self.list
        };
        let bindings = StepBindings {
            cast,
            bind_group,
            resume: (p.resume.as_ref()).map(|(bg, r)| (&self.resume_pipeline, bg, r)),
        };
        record_steps(
            &mut pass,
            &p.steps,
            continuation,
            &bindings,
            &self.resume,
            "point query",
        )
    }
}
