//! [`Pipelines`]: the image pass's compute pipelines (brute force, the configured BVH kernel,
//! its continuation, the resolve, and the two-level pair made on first use), built once per
//! [`RayCaster`](super::RayCaster) and shared by every view it prepares, so that many views
//! cost one shader compile, not one each. Also the bind groups a view binds them with.

use super::options::{BvhKernel, RayCasterOptions};
use super::resume::{resume_entry, Resume, ResumeBinding};
use super::targets::{create_instance_target, FORMATS, INSTANCE_FORMAT};
use crate::error::{Error, Result};
use crate::gpu::kit::bind::{entry, OUTPUT};
use crate::gpu::kit::params::slot_binding;
use crate::gpu::kit::{
    compute_pipeline, compute_pipeline_with, pass_layout_entries, resolve_layout_entries, scoped,
    Output,
};
use crate::gpu::scene::GpuScene;
use crate::layout::CastParams;
use crate::shaders::{self, Intersector};

pub(crate) const PARAMS_BYTES: u64 = std::mem::size_of::<CastParams>() as u64;

/// The two-level first pass and continuation (`shaders::tlas_module`,
/// `shaders::tlas_resume_module`), made by the first `prepare` with a two-level scene: not in
/// `new`, because each pipeline costs a shader compile and most casters never see one.
pub(crate) struct TwoLevelPipelines {
    pub first: wgpu::ComputePipeline,
    pub resume: wgpu::ComputePipeline,
}

/// The texture views a view's resolve writes: depth, bary, ids and the instance target.
pub(crate) struct TargetViews {
    pub views: [wgpu::TextureView; 3],
    /// The caller's instance target, or `None` for the 1x1 stand-in.
    pub instance: Option<wgpu::TextureView>,
}

/// What one prepared view binds: the cast's bind group, the resolve's, and for a BVH scene
/// the continuation's (the cast's entries with the continuation pipeline's layout) with the
/// resume state.
pub(crate) struct ViewBinding {
    pub cast: wgpu::BindGroup,
    pub resolve: wgpu::BindGroup,
    pub resume: Option<(wgpu::BindGroup, ResumeBinding)>,
}

/// Tuvcast's image-pass pipelines for one method and kernel.
pub(crate) struct Pipelines {
    pub opts: RayCasterOptions,
    pub brute: wgpu::ComputePipeline,
    /// The configured BVH kernel; `None` where it needs a feature the device lacks
    /// ([`BvhKernel::Subgroup`] without `SUBGROUP`): plain scenes still render, and
    /// `prepare` refuses a BVH scene with [`Error::DeviceLimit`].
    pub bvh: Option<wgpu::ComputePipeline>,
    /// The BVH continuation (`resume_bvh`), the same for every kernel.
    pub bvh_resume: wgpu::ComputePipeline,
    pub resolve: wgpu::ComputePipeline,
    /// Made on first use (see [`TwoLevelPipelines`]).
    pub two_level: Option<TwoLevelPipelines>,
    /// What the resolve binds as the instance target where the caller gives none (1x1, never
    /// written: the parameters say so).
    no_instance_target: wgpu::Texture,
    /// The intersector the pipelines run (for the two-level ones made later).
    intersector: Intersector,
}

impl Pipelines {
    /// The pipelines of `m` for `opts`, and the first view's continuation state (whose arm
    /// pipeline later views share: [`Resume::sibling`]).
    pub fn new(
        device: &wgpu::Device,
        opts: RayCasterOptions,
        m: Intersector,
    ) -> Result<(Pipelines, Resume)> {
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
        let pipelines = Pipelines {
            opts,
            brute,
            bvh,
            bvh_resume,
            resolve,
            two_level: None,
            no_instance_target: create_instance_target(device, 1, 1, wgpu::TextureUsages::empty()),
            intersector: m,
        };
        Ok((pipelines, resume))
    }

    /// Makes the two-level pipelines if `scene` is two-level and they are not made yet.
    pub fn ensure_for(&mut self, device: &wgpu::Device, scene: &GpuScene) -> Result<()> {
        if scene.is_two_level() && self.two_level.is_none() {
            self.two_level = Some(two_level_pipelines(device, self.intersector, &self.opts)?);
        }
        Ok(())
    }

    /// Whether these pipelines can cast `scene` (its method's data, and a BVH kernel the
    /// device runs).
    pub fn check_scene(&self, scene: &GpuScene) -> Result<()> {
        scene.check_serves(self.opts.method, "caster")?;
        if scene.is_bvh() && !scene.is_two_level() && self.bvh.is_none() {
            return Err(Error::DeviceLimit(
                "BvhKernel::Subgroup needs wgpu::Features::SUBGROUP, which this device lacks"
                    .into(),
            ));
        }
        Ok(())
    }

    /// The bind groups of a view: the cast's (params, the scene, the carried hits, and for a
    /// BVH the resume state), the continuation's (the same) and the resolve's (params, hits,
    /// the targets).
    pub fn bind(
        &self,
        device: &wgpu::Device,
        scene: &GpuScene,
        targets: &TargetViews,
        params: &wgpu::Buffer,
        hits: &wgpu::Buffer,
        resume: Option<ResumeBinding>,
    ) -> ViewBinding {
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
        let cast = group(label, pipeline);
        let resume = resume.map(|r| (group("tuvcast cast bvh resume", resume_pipeline), r));
        let stand_in;
        let instance_view = match &targets.instance {
            Some(v) => v,
            None => {
                stand_in =
                    (self.no_instance_target).create_view(&wgpu::TextureViewDescriptor::default());
                &stand_in
            }
        };
        let mut entries = vec![entry(0, params_binding), entry(1, hits.as_entire_binding())];
        entries.extend(
            (2..)
                .zip(&targets.views)
                .map(|(b, v)| entry(b, wgpu::BindingResource::TextureView(v))),
        );
        entries.push(entry(5, scene.instance_first.as_entire_binding()));
        entries.push(entry(6, wgpu::BindingResource::TextureView(instance_view)));
        let resolve = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("tuvcast resolve"),
            layout: &self.resolve.get_bind_group_layout(0),
            entries: &entries,
        });
        ViewBinding {
            cast,
            resolve,
            resume,
        }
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
/// the packet where configured, the quad for the wide kernels (two levels have no wide nodes)
/// and else the one-ray kernel (there is no two-level subgroup kernel).
pub(crate) fn two_level_kernel(k: BvhKernel, two_level: bool) -> BvhKernel {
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
