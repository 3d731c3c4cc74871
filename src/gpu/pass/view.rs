//! One view's state in the image pass ([`View`]: its parameter slots, carried hits, resume
//! state and bind groups) and [`ViewPass`], the handle that records a prepared view's
//! dispatches with the caster's shared [`Pipelines`]. A [`RayCaster`](super::RayCaster) holds
//! one `View` per view it has prepared at once ([`RayCaster::prepare_views`]), so many views
//! go into one encoder and one submission with the same kernels, and so the same bits, as a
//! single view.
//!
//! [`RayCaster::prepare_views`]: super::RayCaster::prepare_views

use std::ops::Range;

use super::options::RenderOptions;
use super::pipelines::{two_level_kernel, Pipelines, TargetViews, ViewBinding};
use super::resume::Resume;
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::gpu::kit::params::offset;
use crate::gpu::kit::{scoped, ParamSlots, Scratch};
use crate::gpu::plan::{resume_dispatches, walk_budget, Kernel, Plan, RESUME_GROUP_PIXELS};
use crate::gpu::scene::{GpuScene, Stamp};
use crate::layout::{CastParams, Hit, ResumeHead};

struct Prepared {
    binding: ViewBinding,
    plan: Plan,
    /// The scene's generation the bind groups were built at.
    scene: Stamp,
    /// Whether the scene is two-level: the BVH dispatches run the two-level pipelines.
    two_level: bool,
    /// Whether the plan's continuation covers every ray's worst case (else it holds one
    /// round, `RayCasterOptions::two_level_round`, and the submitter checks for more).
    complete: bool,
}

/// One view's per-view buffers (grown as needed, reused, never shrunk) and what its last
/// prepare bound.
pub(crate) struct View {
    params: ParamSlots,
    hits: Scratch,
    resume: Resume,
    prepared: Option<Prepared>,
}

impl View {
    pub fn new(resume: Resume) -> View {
        View {
            params: ParamSlots::new("tuvcast params"),
            hits: Scratch::new("tuvcast hits", wgpu::BufferUsages::STORAGE),
            resume,
            prepared: None,
        }
    }

    /// A new view whose continuation shares `self`'s arm pipeline.
    pub fn sibling(&self, device: &wgpu::Device) -> View {
        View::new(self.resume.sibling(device))
    }

    /// Bytes of the per-view buffers (parameters, carried hits, resume state).
    pub fn scratch_bytes(&self) -> u64 {
        self.params.bytes() + self.hits.bytes() + self.resume.bytes()
    }

    /// Plans the `w × h` view of `camera` (already checked against the targets), uploads its
    /// parameters and binds `scene` and `targets`. `pipes` must have the scene's pipelines
    /// ([`Pipelines::ensure_for`]).
    #[allow(clippy::too_many_arguments)]
    pub fn prepare(
        &mut self,
        pipes: &Pipelines,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        camera: &Camera,
        targets: &TargetViews,
        opts: &RenderOptions,
    ) -> Result<&Plan> {
        let (w, h) = (camera.width(), camera.height());
        let two_level = scene.is_two_level();
        let n = scene.triangle_count;
        let o = &pipes.opts;
        let bvh_nodes = scene.bvh_info().map(|b| b.node_count as u64);
        let mut complete = true;
        let plan = if bvh_nodes.is_some() {
            let g = two_level_kernel(o.bvh_kernel, two_level).group_pixels(o.packet_side);
            let bound = resume_dispatches(scene.walk_steps(), 0, o.bvh_budget);
            let resumes = if two_level {
                bound.min(o.two_level_round)
            } else {
                bound
            };
            complete = resumes == bound;
            Plan::bvh(w, h, n, o.max_bvh_pixels_per_dispatch, g, resumes)
        } else {
            Plan::brute(w, h, n, o.max_chunk, o.max_tests_per_dispatch)
        };
        let mut base = base_params(camera, w, h, opts);
        base.instance_target = u32::from(targets.instance.is_some());
        let slots = slot_params(&plan, base);

        let hits_size = hits_bytes(w, h);
        let what = || "out of memory allocating per-view buffers".to_string();
        let head = ResumeHead {
            groups: [
                w.div_ceil(RESUME_GROUP_PIXELS[0]),
                h.div_ceil(RESUME_GROUP_PIXELS[1]),
                1,
            ],
            walk_budget: walk_budget(o.bvh_budget, device.adapter_info().subgroup_max_size),
            resume_budget: o.bvh_budget,
            rays: w * h,
            ..Default::default()
        };
        let (params, hits, resume) = scoped(device, wgpu::ErrorFilter::OutOfMemory, what, || {
            Ok((
                self.params.write(device, queue, &slots),
                self.hits.ensure(device, hits_size),
                bvh_nodes.map(|_| self.resume.prepare(device, queue, head, two_level)),
            ))
        })?;
        let binding = pipes.bind(device, scene, targets, &params, &hits, resume);
        self.prepared = Some(Prepared {
            binding,
            plan,
            scene: scene.stamp(),
            two_level,
            complete,
        });
        Ok(&self.prepared.as_ref().unwrap().plan)
    }
}

/// A prepared view of a [`RayCaster`](super::RayCaster), ready to record: from
/// [`RayCaster::view`](super::RayCaster::view). It borrows the caster.
pub struct ViewPass<'a> {
    pub(crate) pipes: &'a Pipelines,
    pub(crate) view: &'a View,
}

impl<'a> ViewPass<'a> {
    /// The view's plan (`None` before its prepare).
    pub fn plan(&self) -> Option<&'a Plan> {
        self.view.prepared.as_ref().map(|p| &p.plan)
    }

    /// Records every dispatch of the view into `encoder`, in one compute pass.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        let n = self.plan().map_or(0, |p| p.dispatch_count());
        self.encode_range(encoder, 0..n, None)
    }

    /// Whether [`ViewPass::encode`] alone finishes every ray of the view (see
    /// [`RayCaster::is_complete`](super::RayCaster::is_complete)).
    pub fn is_complete(&self) -> bool {
        self.view.prepared.as_ref().is_none_or(|p| p.complete)
    }

    /// Records one more round of the view's continuation and its resolves.
    pub fn encode_continuation(&self, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        let r = self.plan().map_or(0..0, |p| p.continuation());
        self.encode_range(encoder, r, None)
    }

    /// Records a copy of the view's continuation state for [`ViewPass::read_pending`].
    pub fn copy_pending(&self, encoder: &mut wgpu::CommandEncoder) {
        self.view.resume.copy_pending(encoder);
    }

    /// Whether the work submitted up to the last [`ViewPass::copy_pending`] left a ray of
    /// this view unfinished (waits for it).
    pub fn read_pending(&self, device: &wgpu::Device) -> Result<bool> {
        self.view.resume.read_pending(device)
    }

    /// Records dispatches `range` of the view's plan (see [`Plan::split`]), optionally with
    /// timestamp writes at the pass's start and end.
    pub fn encode_range(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        range: Range<usize>,
        timestamps: Option<wgpu::ComputePassTimestampWrites<'_>>,
    ) -> Result<()> {
        let (pipes, view) = (self.pipes, self.view);
        let p = view.prepared.as_ref().ok_or_else(|| {
            Error::InvalidArgument("RayCaster::encode called before prepare".into())
        })?;
        p.scene.check("RayCaster")?;
        let dispatches = p.plan.dispatches();
        if range.end > dispatches.len() {
            return Err(Error::InvalidArgument(format!(
                "dispatch range {range:?} is beyond the plan's {} dispatches",
                dispatches.len()
            )));
        }
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("tuvcast"),
            timestamp_writes: timestamps,
        });
        let no_bvh = || Error::InvalidArgument("BVH plan without a BVH pipeline".into());
        let b = &p.binding;
        let mut bound = None;
        for d in &dispatches[range] {
            let pipeline = match d.kernel {
                // Its own pipeline and bind group, set by `arm`.
                Kernel::Arm => {
                    let (_, r) = b.resume.as_ref().ok_or_else(no_bvh)?;
                    view.resume.arm(&mut pass, r);
                    bound = Some(Kernel::Arm);
                    continue;
                }
                Kernel::Brute => &pipes.brute,
                Kernel::Bvh | Kernel::Resume if p.two_level => {
                    let t = pipes.two_level.as_ref().ok_or_else(no_bvh)?;
                    if d.kernel == Kernel::Bvh {
                        &t.first
                    } else {
                        &t.resume
                    }
                }
                Kernel::Bvh => (pipes.bvh.as_ref())
                    .filter(|_| b.resume.is_some())
                    .ok_or_else(no_bvh)?,
                Kernel::Resume => &pipes.bvh_resume,
                Kernel::Resolve => &pipes.resolve,
            };
            if bound != Some(d.kernel) {
                pass.set_pipeline(pipeline);
                bound = Some(d.kernel);
            }
            let bg = match (d.kernel, &b.resume) {
                (Kernel::Resolve, _) => &b.resolve,
                (Kernel::Resume, Some((bg, _))) => bg,
                (Kernel::Resume, None) => return Err(no_bvh()),
                _ => &b.cast,
            };
            pass.set_bind_group(0, bg, &[offset(d.slot)]);
            if d.kernel == Kernel::Resume {
                view.resume.resume(&mut pass);
            } else {
                pass.dispatch_workgroups(d.groups[0], d.groups[1], 1);
            }
        }
        Ok(())
    }
}

/// Bytes of the carried-hits buffer of a `w × h` view (at least 16: no zero-sized bindings).
pub(crate) fn hits_bytes(w: u32, h: u32) -> u64 {
    (w as u64 * h as u64 * std::mem::size_of::<Hit>() as u64).max(16)
}

/// Each slot of `plan`: `base` with its tile and chunk.
fn slot_params(plan: &Plan, base: CastParams) -> Vec<CastParams> {
    plan.slots()
        .iter()
        .map(|s| CastParams {
            tile_origin: s.tile.origin,
            tile_size: s.tile.size,
            tri_first: s.chunk.first,
            tri_count: s.chunk.count,
            first_chunk: u32::from(s.first_chunk),
            ..base
        })
        .collect()
}

/// The view's parameters shared by every slot: the ray generator, the image size, the t range
/// and the depth kind (tiles and chunks are filled in per slot).
fn base_params(camera: &Camera, w: u32, h: u32, opts: &RenderOptions) -> CastParams {
    let rg = camera.ray_gen();
    let v4 = |v: glam::Vec3| [v.x, v.y, v.z, 0.0];
    CastParams {
        o0: v4(rg.o0),
        o_dx: v4(rg.o_dx),
        o_dy: v4(rg.o_dy),
        d0: v4(rg.d0),
        d_dx: v4(rg.d_dx),
        d_dy: v4(rg.d_dy),
        forward: v4(rg.forward),
        image_size: [w, h],
        t_min: opts.t_min,
        t_max: opts.t_max,
        depth_kind: opts.depth.code(),
        shared_origin: u32::from(rg.o_dx == glam::Vec3::ZERO && rg.o_dy == glam::Vec3::ZERO),
        ..Default::default()
    }
}
