//! [`RayCaster`]: tuvcast's compute pass, recorded into the caller's encoder.
//!
//! The caller owns the `Device`, `Queue`, `CommandEncoder` and the target textures. As in
//! glyphon and egui-wgpu, [`RayCaster::prepare`] uploads the per-view parameters and builds bind
//! groups, and [`RayCaster::encode`] records the dispatches. Nothing here submits or polls.
//!
//! Work is split into dispatches of one pixel tile × one triangle chunk ([`Plan`]). The
//! nearest hit is carried between chunks in an internal storage buffer, and a final resolve
//! dispatch per tile writes the targets. A BVH view's walks are budgeted, and the rays they
//! leave unfinished are finished by indirect continuation dispatches ([`crate::gpu::plan`],
//! the budget) before the resolves.

use std::ops::Range;

use super::options::{BvhKernel, RayCasterOptions, RenderOptions};
use super::resume::{resume_entry, Resume, ResumeBinding};
use super::targets::{create_instance_target, Targets, FORMATS, INSTANCE_FORMAT};
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::gpu::kit::bind::{entry, OUTPUT};
use crate::gpu::kit::params::{offset, slot_binding};
use crate::gpu::kit::{
    compute_pipeline, compute_pipeline_with, pass_layout_entries, resolve_layout_entries, scoped,
    Output, ParamSlots, Scratch,
};
use crate::gpu::plan::{resume_dispatches, walk_budget, Kernel, Plan, RESUME_GROUP_PIXELS};
use crate::gpu::scene::{GpuScene, Stamp};
use crate::layout::{CastParams, Hit, ResumeHead};
use crate::shaders::{self, Intersector};

struct Prepared {
    cast_bg: wgpu::BindGroup,
    resolve_bg: wgpu::BindGroup,
    /// A BVH view's continuation: its bind group (the cast's, with the continuation
    /// pipeline's layout) and the resume state.
    resume: Option<(wgpu::BindGroup, ResumeBinding)>,
    plan: Plan,
    /// The scene's generation the bind groups were built at.
    scene: Stamp,
    /// Whether the scene is two-level: the BVH dispatches run [`TwoLevelPipelines`].
    two_level: bool,
    /// Whether the plan's continuation covers every ray's worst case (else it holds one
    /// round, `RayCasterOptions::two_level_round`, and the submitter checks for more).
    complete: bool,
}

/// The two-level first pass and continuation (`shaders::tlas_module`,
/// `shaders::tlas_resume_module`), made by the first `prepare` with a two-level scene: not in
/// `new`, because each pipeline costs a shader compile and most casters never see one.
pub(crate) struct TwoLevelPipelines {
    pub first: wgpu::ComputePipeline,
    pub resume: wgpu::ComputePipeline,
}

/// Tuvcast's compute pipelines plus per-view scratch buffers (grown as needed, reused).
pub struct RayCaster {
    opts: RayCasterOptions,
    brute: wgpu::ComputePipeline,
    /// The configured BVH kernel; `None` where it needs a feature the device lacks
    /// ([`BvhKernel::Subgroup`] without `SUBGROUP`): plain scenes still render, and
    /// [`RayCaster::prepare`] refuses a BVH scene with [`Error::DeviceLimit`].
    bvh: Option<wgpu::ComputePipeline>,
    /// The BVH continuation (`resume_bvh`), the same for every kernel.
    bvh_resume: wgpu::ComputePipeline,
    resolve: wgpu::ComputePipeline,
    /// Made on first use (see [`TwoLevelPipelines`]).
    two_level: Option<TwoLevelPipelines>,
    /// What the resolve binds as the instance target where the caller gives none (1x1, never
    /// written: the parameters say so).
    no_instance_target: wgpu::Texture,
    /// The intersector the pipelines run (for the two-level ones made later).
    intersector: Intersector,
    params: ParamSlots,
    hits: Scratch,
    resume: Resume,
    prepared: Option<Prepared>,
}

const PARAMS_BYTES: u64 = std::mem::size_of::<CastParams>() as u64;

impl RayCaster {
    /// Builds the pipelines for `opts.method`: brute force, the configured BVH kernel, its
    /// continuation and the resolve pass.
    pub fn new(device: &wgpu::Device, opts: RayCasterOptions) -> Result<RayCaster> {
        Self::with_intersector(device, opts, opts.method.into())
    }

    /// [`RayCaster::new`] with `m` in `intersect()` instead of `opts.method`: how the lab runs
    /// its candidates (`lab::candidates`) through the product's passes. `opts.method` must be
    /// the method whose scene data `m` reads ([`Intersector::data_method`]).
    pub fn with_intersector(
        device: &wgpu::Device,
        opts: RayCasterOptions,
        m: Intersector,
    ) -> Result<RayCaster> {
        opts.validate()?;
        opts.method.check(device)?;
        if m.data_method() != opts.method {
            return Err(Error::InvalidArgument(format!(
                "{} reads the scene data of {}, but the options name {}",
                m.name(),
                m.data_method().name(),
                opts.method.name()
            )));
        }
        let what = || format!("creating the {} pipelines", m.name());
        let (brute, bvh, bvh_resume, resolve, resume) =
            scoped(device, wgpu::ErrorFilter::Validation, what, || {
                let brute = compute_pipeline(
                    device,
                    "tuvcast cast",
                    &shaders::cast_module(m),
                    "cast_primary",
                    &pass_layout_entries(PARAMS_BYTES, Output::Hits, false),
                );
                let resolve = compute_pipeline(
                    device,
                    "tuvcast resolve",
                    &shaders::resolve_module(),
                    "resolve",
                    &resolve_layout_entries(PARAMS_BYTES, FORMATS, INSTANCE_FORMAT),
                );
                let bvh_resume = compute_pipeline(
                    device,
                    "tuvcast cast bvh resume",
                    &shaders::bvh_resume_module(m),
                    "resume_bvh",
                    &pass_layout_entries(PARAMS_BYTES, Output::Hits, true),
                );
                let bvh = bvh_pipeline(device, &opts, m);
                Ok((brute, bvh, bvh_resume, resolve, Resume::new(device)))
            })?;
        Ok(RayCaster {
            opts,
            brute,
            bvh,
            bvh_resume,
            resolve,
            two_level: None,
            no_instance_target: create_instance_target(device, 1, 1, wgpu::TextureUsages::empty()),
            intersector: m,
            params: ParamSlots::new("tuvcast params"),
            hits: Scratch::new("tuvcast hits", wgpu::BufferUsages::STORAGE),
            resume,
            prepared: None,
        })
    }

    pub fn options(&self) -> &RayCasterOptions {
        &self.opts
    }

    /// Uploads the view's parameters and binds `scene` and `targets`. The camera's size must
    /// equal the targets' size. Call again whenever the camera, scene or targets change.
    ///
    /// Why a separate `prepare`: the per-view parameters (ray generator, tiles, chunks) go
    /// into a uniform buffer with `queue.write_buffer`, which needs the queue, and
    /// [`RayCaster::encode`] never touches the queue: it only records into the caller's
    /// encoder, so the caller decides when (and with what else) to submit. `queue.write_buffer`
    /// is ordered before any later `queue.submit`, so `prepare` → `encode` → `submit` is safe.
    /// Targets are validated here ([`Targets::validate`]): a wrong format, a missing
    /// `STORAGE_BINDING` or unequal sizes give [`Error::InvalidArgument`], not a panic.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        camera: &Camera,
        targets: &Targets,
        opts: &RenderOptions,
    ) -> Result<&Plan> {
        let (w, h) = self.validate(device, scene, camera, targets, opts)?;
        let two_level = scene.is_two_level();
        if two_level && self.two_level.is_none() {
            self.two_level = Some(two_level_pipelines(device, self.intersector, &self.opts)?);
        }
        let n = scene.triangle_count;
        let o = &self.opts;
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

        let (cast_bg, resolve_bg, resume) =
            self.bind(device, scene, targets, &params, &hits, resume);
        self.prepared = Some(Prepared {
            cast_bg,
            resolve_bg,
            resume,
            plan,
            scene: scene.stamp(),
            two_level,
            complete,
        });
        Ok(&self.prepared.as_ref().unwrap().plan)
    }

    /// The bind groups of a view: the cast's (params, the scene, the carried hits, and for a
    /// BVH the resume state), the continuation's (the same) and the resolve's (params, hits,
    /// the targets).
    #[allow(clippy::type_complexity)]
    fn bind(
        &self,
        device: &wgpu::Device,
        scene: &GpuScene,
        targets: &Targets,
        params: &wgpu::Buffer,
        hits: &wgpu::Buffer,
        resume: Option<ResumeBinding>,
    ) -> (
        wgpu::BindGroup,
        wgpu::BindGroup,
        Option<(wgpu::BindGroup, ResumeBinding)>,
    ) {
        let params_binding = slot_binding::<CastParams>(params);
        let mut entries = vec![
            entry(0, params_binding.clone()),
            entry(OUTPUT, hits.as_entire_binding()),
        ];
        entries.extend(scene.bind_entries());
        let state = resume.as_ref().map(|r| r.state.clone());
        entries.extend(state.as_ref().map(resume_entry));
        let (label, pipeline, resume_pipeline) = match (&self.two_level, &self.bvh) {
            (Some(t), _) if scene.is_two_level() => ("tuvcast cast tlas", &t.first, &t.resume),
            (_, Some(p)) if scene.is_bvh() => ("tuvcast cast bvh", p, &self.bvh_resume),
            _ => ("tuvcast cast", &self.brute, &self.bvh_resume),
        };
        let group = |label: &str, pipeline: &wgpu::ComputePipeline| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(label),
                layout: &pipeline.get_bind_group_layout(0),
                entries: &entries,
            })
        };
        let cast_bg = group(label, pipeline);
        let resume = resume.map(|r| (group("tuvcast cast bvh resume", resume_pipeline), r));
        let instance = targets.instance.unwrap_or(&self.no_instance_target);
        let views = [targets.depth, targets.bary, targets.ids]
            .map(|t| t.create_view(&wgpu::TextureViewDescriptor::default()));
        let instance_view = instance.create_view(&wgpu::TextureViewDescriptor::default());
        let mut entries = vec![entry(0, params_binding), entry(1, hits.as_entire_binding())];
        entries.extend(
            (2..)
                .zip(&views)
                .map(|(b, v)| entry(b, wgpu::BindingResource::TextureView(v))),
        );
        entries.push(entry(5, scene.instance_first.as_entire_binding()));
        entries.push(entry(6, wgpu::BindingResource::TextureView(&instance_view)));
        let resolve_bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("tuvcast resolve"),
            layout: &self.resolve.get_bind_group_layout(0),
            entries: &entries,
        });
        (cast_bg, resolve_bg, resume)
    }

    /// The checks of [`RayCaster::prepare`]; returns the targets' size.
    fn validate(
        &self,
        device: &wgpu::Device,
        scene: &GpuScene,
        camera: &Camera,
        targets: &Targets,
        opts: &RenderOptions,
    ) -> Result<(u32, u32)> {
        let (w, h) = targets.validate()?;
        scene.check_serves(self.opts.method, "caster")?;
        if (w, h) != (camera.width(), camera.height()) {
            return Err(Error::InvalidArgument(format!(
                "camera is {}x{} but the targets are {w}x{h}",
                camera.width(),
                camera.height()
            )));
        }
        let max_dim = device.limits().max_texture_dimension_2d;
        if w > max_dim || h > max_dim {
            return Err(Error::DeviceLimit(format!(
                "image {w}x{h} exceeds the device's max_texture_dimension_2d of {max_dim}"
            )));
        }
        opts.validate()?;
        let (need, max) = (
            hits_bytes(w, h),
            device.limits().max_storage_buffer_binding_size,
        );
        if need > max {
            return Err(Error::DeviceLimit(format!(
                "image {w}x{h} needs a {need}-byte hit buffer, above the device's max_storage_buffer_binding_size of {max}"
            )));
        }
        if scene.is_bvh() && !scene.is_two_level() && self.bvh.is_none() {
            return Err(Error::DeviceLimit(
                "BvhKernel::Subgroup needs wgpu::Features::SUBGROUP, which this device lacks"
                    .into(),
            ));
        }
        Ok((w, h))
    }

    /// Bytes of internal per-view buffers (parameters and carried hits) this caster holds.
    /// They are grown when a view needs more and reused otherwise, never shrunk: repeated
    /// `prepare` calls at one size, or a smaller size after a larger one, keep this constant.
    pub fn scratch_bytes(&self) -> u64 {
        self.params.bytes() + self.hits.bytes() + self.resume.bytes()
    }

    /// The plan of the last [`RayCaster::prepare`].
    pub fn plan(&self) -> Option<&Plan> {
        self.prepared.as_ref().map(|p| &p.plan)
    }

    /// Records every dispatch of the prepared view into `encoder`, in one compute pass.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        let n = self.plan().map_or(0, |p| p.dispatch_count());
        self.encode_range(encoder, 0..n, None)
    }

    /// Whether [`RayCaster::encode`] alone finishes every ray of the prepared view. False only
    /// for a two-level scene whose worst-case walk needs more continuation dispatches than one
    /// round ([`TWO_LEVEL_ROUND`](crate::gpu::budget::TWO_LEVEL_ROUND)): then, after
    /// submitting, record [`RayCaster::copy_pending`], submit, and while
    /// [`RayCaster::read_pending`] says so, record [`RayCaster::encode_continuation`] and check
    /// again. (`Renderer::render` does this.) Each round rewrites the targets.
    pub fn is_complete(&self) -> bool {
        self.prepared.as_ref().is_none_or(|p| p.complete)
    }

    /// Records one more round of the prepared view's continuation and its resolves.
    pub fn encode_continuation(&self, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        let r = self.plan().map_or(0..0, |p| p.continuation());
        self.encode_range(encoder, r, None)
    }

    /// Records a copy of the continuation's state for [`RayCaster::read_pending`].
    pub fn copy_pending(&self, encoder: &mut wgpu::CommandEncoder) {
        self.resume.copy_pending(encoder);
    }

    /// Whether the work submitted up to the last [`RayCaster::copy_pending`] left a ray
    /// unfinished (waits for it).
    pub fn read_pending(&self, device: &wgpu::Device) -> Result<bool> {
        self.resume.read_pending(device)
    }

    /// Records dispatches `range` of the prepared plan (see [`Plan::split`]), optionally with
    /// timestamp writes at the pass's start and end.
    pub fn encode_range(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        range: Range<usize>,
        timestamps: Option<wgpu::ComputePassTimestampWrites<'_>>,
    ) -> Result<()> {
        let p = self.prepared.as_ref().ok_or_else(|| {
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
        let mut bound = None;
        for d in &dispatches[range] {
            let pipeline = match d.kernel {
                // Its own pipeline and bind group, set by `arm`.
                Kernel::Arm => {
                    let (_, r) = p.resume.as_ref().ok_or_else(no_bvh)?;
                    self.resume.arm(&mut pass, r);
                    bound = Some(Kernel::Arm);
                    continue;
                }
                Kernel::Brute => &self.brute,
                Kernel::Bvh | Kernel::Resume if p.two_level => {
                    let t = self.two_level.as_ref().ok_or_else(no_bvh)?;
                    if d.kernel == Kernel::Bvh {
                        &t.first
                    } else {
                        &t.resume
                    }
                }
                Kernel::Bvh => self
                    .bvh
                    .as_ref()
                    .filter(|_| p.resume.is_some())
                    .ok_or_else(no_bvh)?,
                Kernel::Resume => &self.bvh_resume,
                Kernel::Resolve => &self.resolve,
            };
            if bound != Some(d.kernel) {
                pass.set_pipeline(pipeline);
                bound = Some(d.kernel);
            }
            let bg = match (d.kernel, &p.resume) {
                (Kernel::Resolve, _) => &p.resolve_bg,
                (Kernel::Resume, Some((bg, _))) => bg,
                (Kernel::Resume, None) => return Err(no_bvh()),
                _ => &p.cast_bg,
            };
            pass.set_bind_group(0, bg, &[offset(d.slot)]);
            if d.kernel == Kernel::Resume {
                self.resume.resume(&mut pass);
            } else {
                pass.dispatch_workgroups(d.groups[0], d.groups[1], 1);
            }
        }
        Ok(())
    }
}

/// The configured BVH kernel's pipeline, or `None` where the device lacks its feature.
fn bvh_pipeline(
    device: &wgpu::Device,
    opts: &RayCasterOptions,
    m: Intersector,
) -> Option<wgpu::ComputePipeline> {
    let (label, source, entry) = match opts.bvh_kernel {
        BvhKernel::Subgroup => {
            if !device.features().contains(wgpu::Features::SUBGROUP) {
                return None;
            }
            (
                "tuvcast cast bvh subgroup",
                shaders::bvh_subgroup_module(m),
                "cast_bvh_subgroup",
            )
        }
        BvhKernel::Quad => (
            "tuvcast cast bvh quad",
            shaders::bvh_quad_module(m),
            "cast_bvh_quad",
        ),
        BvhKernel::Packet => (
            "tuvcast cast bvh packet",
            shaders::bvh_packet_module(m),
            "cast_bvh_packet",
        ),
        BvhKernel::Plain => ("tuvcast cast bvh", shaders::bvh_module(m), "cast_bvh"),
        BvhKernel::Wide => (
            "tuvcast cast bvh wide",
            shaders::bvh_wide_module(m),
            "cast_bvh",
        ),
        BvhKernel::WideQuad => (
            "tuvcast cast bvh wide quad",
            shaders::bvh_wide_quad_module(m),
            "cast_bvh_quad",
        ),
    };
    let entries = pass_layout_entries(PARAMS_BYTES, Output::Hits, true);
    let c = packet_constants(opts);
    Some(compute_pipeline_with(
        device, label, &source, entry, &entries, &c,
    ))
}

/// The `override` constants of the BVH cast modules: the packet kernel's block side (the
/// other kernels declare none, and get none).
fn packet_constants(opts: &RayCasterOptions) -> Vec<(&'static str, f64)> {
    match opts.bvh_kernel {
        BvhKernel::Packet => vec![("PACKET_SIDE", opts.packet_side as f64)],
        _ => Vec::new(),
    }
}

/// The kernel a scene's first pass runs: the configured one, or for two levels the quad or
/// the packet where configured, the quad for the wide kernel (two levels have no wide nodes)
/// and else the one-ray kernel (there is no two-level subgroup kernel).
fn two_level_kernel(k: BvhKernel, two_level: bool) -> BvhKernel {
    match k {
        BvhKernel::Subgroup if two_level => BvhKernel::Plain,
        BvhKernel::Wide | BvhKernel::WideQuad if two_level => BvhKernel::Quad,
        k => k,
    }
}

/// The two-level pipelines of `m` for the configured kernel (see [`TwoLevelPipelines`]).
fn two_level_pipelines(
    device: &wgpu::Device,
    m: Intersector,
    opts: &RayCasterOptions,
) -> Result<TwoLevelPipelines> {
    let what = || format!("creating the {} two-level pipelines", m.name());
    scoped(device, wgpu::ErrorFilter::Validation, what, || {
        let entries = pass_layout_entries(PARAMS_BYTES, Output::Hits, true);
        let (source, entry) = match two_level_kernel(opts.bvh_kernel, true) {
            BvhKernel::Quad => (shaders::tlas_quad_module(m), "cast_bvh_quad"),
            BvhKernel::Packet => (shaders::tlas_packet_module(m), "cast_bvh_packet"),
            _ => (shaders::tlas_module(m), "cast_bvh"),
        };
        let c = packet_constants(opts);
        Ok(TwoLevelPipelines {
            first: compute_pipeline_with(device, "tuvcast cast tlas", &source, entry, &entries, &c),
            resume: compute_pipeline(
                device,
                "tuvcast cast tlas resume",
                &shaders::tlas_resume_module(m),
                "resume_bvh",
                &entries,
            ),
        })
    })
}

/// Bytes of the carried-hits buffer of a `w × h` view (at least 16: no zero-sized bindings).
fn hits_bytes(w: u32, h: u32) -> u64 {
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
