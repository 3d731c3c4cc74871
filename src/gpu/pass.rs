//! [`RayCaster`]: tuvcast's compute pass, recorded into the caller's encoder.
//!
//! The caller owns the `Device`, `Queue`, `CommandEncoder` and the target textures. As in
//! glyphon and egui-wgpu, [`RayCaster::prepare`] uploads the per-view parameters and builds bind
//! groups, and [`RayCaster::encode`] records the dispatches. Nothing here submits or polls.
//!
//! Work is split into dispatches of one pixel tile × one triangle chunk. Chunks keep every
//! invocation under 65,535 loop iterations (Debian 12's Mesa 22.3 lavapipe silently ends an
//! invocation beyond that); tiles keep each dispatch's work bounded. The nearest hit is carried
//! between chunks in an internal storage buffer, and a final resolve dispatch per tile writes
//! the targets.

use std::ops::Range;

use crate::accel::Accel;
use crate::accel::BuildConfig;
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::gpu::scene::GpuScene;
use crate::layout::{CastParams, Hit};
use crate::shaders::{self, Method};

/// Format of the depth target: `r32float`.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;
/// Format of the barycentric target: `rg32float` (u, v).
pub const BARY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rg32Float;
/// Format of the triangle-id target: `r32uint`.
pub const IDS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;

/// What a BVH ray is counted as in [`Plan`] (for splitting submissions only).
pub const BVH_TESTS_PER_RAY: u64 = 64;

/// Dynamic-offset stride of the parameter slots.
const PARAM_STRIDE: u64 = 256;

/// Pipeline-creation options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayCasterOptions {
    pub method: Method,
    /// Most triangles one invocation tests per dispatch. Must stay below 65,535.
    pub max_chunk: u32,
    /// Most ray–triangle tests one dispatch may do (bounds each dispatch's run time).
    pub max_tests_per_dispatch: u64,
    /// The acceleration [`Renderer::upload`](crate::Renderer::upload) builds. The pass itself
    /// casts with whatever the scene holds: a BVH scene ([`GpuScene::upload_accel`]) through
    /// the `cast_bvh` entry point, a plain one through the brute-force chunks.
    pub accel: Accel,
    /// How [`Renderer::upload`](crate::Renderer::upload) builds a BVH.
    pub bvh_build: BuildConfig,
    /// Most pixels one BVH dispatch covers (square tiles, a multiple of 16 on a side).
    pub max_bvh_pixels_per_dispatch: u32,
    /// Which BVH traversal kernel casts primary rays (same answers, bit for bit).
    pub bvh_kernel: BvhKernel,
}

/// The BVH traversal kernels. All give bit-identical answers; they differ in speed. On Mesa 25
/// lavapipe the 2x2 quad is the fastest (1.3–1.7x the plain kernel per CPU second), and the
/// subgroup-shared traversal measured no faster than the plain one (docs/accel.md).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize)]
pub enum BvhKernel {
    /// One ray per invocation, its own stack (`cast_bvh`): the reference traversal.
    Plain,
    /// The lanes of a subgroup share one traversal (`cast_bvh_subgroup`); needs
    /// `Features::SUBGROUP`.
    Subgroup,
    /// A 2x2 pixel quad per invocation, the four rays sharing one traversal (`cast_bvh_quad`).
    #[default]
    Quad,
}

impl BvhKernel {
    pub const ALL: &'static [BvhKernel] = &[BvhKernel::Plain, BvhKernel::Subgroup, BvhKernel::Quad];
    pub fn name(self) -> &'static str {
        match self {
            BvhKernel::Plain => "plain",
            BvhKernel::Subgroup => "subgroup",
            BvhKernel::Quad => "quad",
        }
    }
    /// Pixels (x, y) one workgroup covers.
    fn group_pixels(self) -> [u32; 2] {
        match self {
            BvhKernel::Quad => [16, 16],
            _ => [8, 8],
        }
    }
    pub fn from_name(s: &str) -> Option<BvhKernel> {
        BvhKernel::ALL.iter().copied().find(|k| k.name() == s)
    }
}

impl RayCasterOptions {
    /// Checks the options every pipeline that takes them relies on: chunks must stay below
    /// Mesa 22.3's 65,535 loop iterations per invocation, and BVH tiles must not be tiny.
    pub fn validate(&self) -> Result<()> {
        if self.max_chunk == 0 || self.max_chunk >= 65_535 {
            return Err(Error::InvalidArgument(format!(
                "max_chunk must be in 1..65535, got {}",
                self.max_chunk
            )));
        }
        if self.max_bvh_pixels_per_dispatch < 256 {
            return Err(Error::InvalidArgument(format!(
                "max_bvh_pixels_per_dispatch must be at least 256, got {}",
                self.max_bvh_pixels_per_dispatch
            )));
        }
        Ok(())
    }
}

impl Default for RayCasterOptions {
    fn default() -> Self {
        RayCasterOptions {
            method: Method::Mt97,
            max_chunk: 32_768,
            max_tests_per_dispatch: 1 << 28,
            accel: Accel::Auto,
            bvh_build: BuildConfig::default(),
            max_bvh_pixels_per_dispatch: 1 << 18,
            bvh_kernel: BvhKernel::Quad,
        }
    }
}

/// Which depth the depth target receives.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub enum DepthKind {
    /// Distance along the unit ray direction.
    #[default]
    RayT,
    /// Camera-space depth along the optical axis.
    CameraZ,
}

/// Per-view options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Hits need `t > t_min` (keeps a ray that starts on a surface from hitting it).
    pub t_min: f32,
    /// Hits need `t < t_max`.
    pub t_max: f32,
    pub depth: DepthKind,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            t_min: 0.0,
            t_max: f32::INFINITY,
            depth: DepthKind::RayT,
        }
    }
}

/// The caller's output textures. All three must have the same size (any size up to the
/// device's `max_texture_dimension_2d`), be 2-D with one mip level and one sample, include
/// `TextureUsages::STORAGE_BINDING`, and have the formats [`DEPTH_FORMAT`] (`r32float`),
/// [`BARY_FORMAT`] (`rg32float`) and [`IDS_FORMAT`] (`r32uint`). Add `TEXTURE_BINDING` to
/// sample them in your own passes and `COPY_SRC` to read them back.
pub struct Targets<'a> {
    pub depth: &'a wgpu::Texture,
    pub bary: &'a wgpu::Texture,
    pub ids: &'a wgpu::Texture,
}

impl Targets<'_> {
    /// Checks formats, usages and sizes; returns (width, height).
    pub fn validate(&self) -> Result<(u32, u32)> {
        let mut size = None;
        for (name, tex, fmt) in [
            ("depth", self.depth, DEPTH_FORMAT),
            ("bary", self.bary, BARY_FORMAT),
            ("ids", self.ids, IDS_FORMAT),
        ] {
            if tex.format() != fmt {
                return Err(Error::InvalidArgument(format!(
                    "{name} target has format {:?}; it must be {fmt:?}",
                    tex.format()
                )));
            }
            if !tex.usage().contains(wgpu::TextureUsages::STORAGE_BINDING) {
                return Err(Error::InvalidArgument(format!(
                    "{name} target lacks TextureUsages::STORAGE_BINDING (has {:?})",
                    tex.usage()
                )));
            }
            if tex.dimension() != wgpu::TextureDimension::D2
                || tex.depth_or_array_layers() != 1
                || tex.sample_count() != 1
            {
                return Err(Error::InvalidArgument(format!(
                    "{name} target must be a single-sampled 2-D texture with one layer"
                )));
            }
            let s = (tex.width(), tex.height());
            match size {
                None => size = Some(s),
                Some(o) if o != s => {
                    return Err(Error::InvalidArgument(format!(
                        "target sizes differ: {}x{} and {}x{}",
                        o.0, o.1, s.0, s.1
                    )))
                }
                _ => {}
            }
        }
        Ok(size.unwrap())
    }
}

/// Creates three textures that satisfy [`Targets`], with `extra` usages added.
pub fn create_targets(
    device: &wgpu::Device,
    width: u32,
    height: u32,
    extra: wgpu::TextureUsages,
) -> [wgpu::Texture; 3] {
    [
        ("tuvcast depth", DEPTH_FORMAT),
        ("tuvcast bary", BARY_FORMAT),
        ("tuvcast ids", IDS_FORMAT),
    ]
    .map(|(label, format)| {
        device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::STORAGE_BINDING | extra,
            view_formats: &[],
        })
    })
}

#[derive(Clone, Copy, Debug)]
enum Step {
    Cast { slot: u32, groups: [u32; 2] },
    CastBvh { slot: u32, groups: [u32; 2] },
    Resolve { slot: u32, groups: [u32; 2] },
}

/// What one prepared view costs: dispatches, and ray–triangle tests per dispatch.
#[derive(Clone, Debug, Default)]
pub struct Plan {
    steps: Vec<Step>,
    tests: Vec<u64>,
}

impl Plan {
    pub fn dispatch_count(&self) -> usize {
        self.steps.len()
    }
    /// Ray–triangle tests of the whole view (pixels × triangles). For a BVH scene this is an
    /// estimate used to split submissions: [`BVH_TESTS_PER_RAY`] per pixel.
    pub fn total_tests(&self) -> u64 {
        self.tests.iter().sum()
    }
    /// Splits the dispatches into consecutive ranges of at most `budget` tests each (at least
    /// one dispatch per range), so a caller can bound each submission's run time.
    pub fn split(&self, budget: u64) -> Vec<Range<usize>> {
        let mut out = Vec::new();
        let (mut start, mut acc) = (0, 0u64);
        for (i, &t) in self.tests.iter().enumerate() {
            if i > start && acc + t > budget {
                out.push(start..i);
                start = i;
                acc = 0;
            }
            acc += t;
        }
        if start < self.tests.len() {
            out.push(start..self.tests.len());
        }
        out
    }
}

struct Prepared {
    cast_bg: wgpu::BindGroup,
    resolve_bg: wgpu::BindGroup,
    plan: Plan,
}

/// Tuvcast's compute pipelines plus per-view scratch buffers (grown as needed, reused).
pub struct RayCaster {
    opts: RayCasterOptions,
    cast_pipeline: wgpu::ComputePipeline,
    resolve_pipeline: wgpu::ComputePipeline,
    /// Created on the first BVH scene.
    bvh_pipeline: Option<wgpu::ComputePipeline>,
    params: Option<wgpu::Buffer>,
    hits: Option<wgpu::Buffer>,
    prepared: Option<Prepared>,
}

impl RayCaster {
    /// Builds the pipelines for `opts.method`.
    pub fn new(device: &wgpu::Device, opts: RayCasterOptions) -> Result<RayCaster> {
        opts.validate()?;
        opts.method.check(device)?;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let cast_pipeline = compute_pipeline(
            device,
            "tuvcast cast",
            &shaders::cast_module(opts.method),
            "cast_primary",
        );
        let resolve_pipeline = compute_pipeline(
            device,
            "tuvcast resolve",
            &shaders::resolve_module(),
            "resolve",
        );
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu(format!(
                "creating the {} pipelines: {e}",
                opts.method.name()
            )));
        }
        Ok(RayCaster {
            opts,
            cast_pipeline,
            resolve_pipeline,
            bvh_pipeline: None,
            params: None,
            hits: None,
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
        let (w, h) = targets.validate()?;
        if !scene.serves(self.opts.method) {
            return Err(Error::InvalidArgument(format!(
                "the scene was uploaded for the {} method, but this caster runs {}, which needs its own \
                 per-triangle data: upload with GpuScene::upload_for(.., Method::{:?})",
                scene.method().name(),
                self.opts.method.name(),
                self.opts.method
            )));
        }
        if (w, h) != (camera.width, camera.height) {
            return Err(Error::InvalidArgument(format!(
                "camera is {}x{} but the targets are {w}x{h}",
                camera.width, camera.height
            )));
        }
        let max_dim = device.limits().max_texture_dimension_2d;
        if w > max_dim || h > max_dim {
            return Err(Error::DeviceLimit(format!(
                "image {w}x{h} exceeds the device's max_texture_dimension_2d of {max_dim}"
            )));
        }
        if !(opts.t_min.is_finite() || opts.t_min == f32::NEG_INFINITY)
            || opts.t_max.is_nan()
            || opts.t_min.is_nan()
        {
            return Err(Error::InvalidArgument(format!(
                "t_min ({}) and t_max ({}) must not be NaN",
                opts.t_min, opts.t_max
            )));
        }

        let rg = camera.ray_gen();
        let v4 = |v: glam::Vec3| [v.x, v.y, v.z, 0.0];
        let base = CastParams {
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
            depth_kind: match opts.depth {
                DepthKind::RayT => 0,
                DepthKind::CameraZ => 1,
            },
            shared_origin: u32::from(rg.o_dx == glam::Vec3::ZERO && rg.o_dy == glam::Vec3::ZERO),
            ..Default::default()
        };

        let mut slots: Vec<CastParams> = Vec::new();
        let mut plan = Plan::default();
        if scene.bvh.is_some() {
            // No triangle chunks: each ray's loop is bounded by the node count. Tiles bound the
            // pixels per dispatch.
            let side = (self.opts.max_bvh_pixels_per_dispatch as f64).sqrt() as u32 / 16 * 16;
            let (tw, th) = (side.min(w), side.min(h));
            let n = scene.triangle_count;
            for ty in (0..h).step_by(th as usize) {
                for tx in (0..w).step_by(tw as usize) {
                    let size = [tw.min(w - tx), th.min(h - ty)];
                    slots.push(CastParams {
                        tile_origin: [tx, ty],
                        tile_size: size,
                        tri_first: 0,
                        tri_count: n,
                        first_chunk: 1,
                        ..base
                    });
                    let slot = slots.len() as u32 - 1;
                    let g = self.opts.bvh_kernel.group_pixels();
                    plan.steps.push(Step::CastBvh {
                        slot,
                        groups: [size[0].div_ceil(g[0]), size[1].div_ceil(g[1])],
                    });
                    plan.tests
                        .push(size[0] as u64 * size[1] as u64 * BVH_TESTS_PER_RAY);
                    plan.steps.push(Step::Resolve {
                        slot,
                        groups: [size[0].div_ceil(8), size[1].div_ceil(8)],
                    });
                    plan.tests.push(0);
                }
            }
            if self.bvh_pipeline.is_none() {
                let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
                let p = match self.opts.bvh_kernel {
                    BvhKernel::Subgroup => {
                        if !device.features().contains(wgpu::Features::SUBGROUP) {
                            return Err(Error::DeviceLimit(
                                "BvhKernel::Subgroup needs wgpu::Features::SUBGROUP, which this device lacks".into(),
                            ));
                        }
                        compute_pipeline(
                            device,
                            "tuvcast cast bvh subgroup",
                            &shaders::bvh_subgroup_module(self.opts.method),
                            "cast_bvh_subgroup",
                        )
                    }
                    BvhKernel::Quad => compute_pipeline(
                        device,
                        "tuvcast cast bvh quad",
                        &shaders::bvh_quad_module(self.opts.method),
                        "cast_bvh_quad",
                    ),
                    BvhKernel::Plain => compute_pipeline(
                        device,
                        "tuvcast cast bvh",
                        &shaders::bvh_module(self.opts.method),
                        "cast_bvh",
                    ),
                };
                if let Some(e) = pollster::block_on(scope.pop()) {
                    return Err(Error::Gpu(format!(
                        "creating the {} BVH pipeline: {e}",
                        self.opts.method.name()
                    )));
                }
                self.bvh_pipeline = Some(p);
            }
        } else {
            // Chunks of triangles, and square tiles sized so tile pixels × chunk stays in budget.
            let n = scene.triangle_count;
            let chunk = n.clamp(1, self.opts.max_chunk);
            let chunks: Vec<(u32, u32)> = if n == 0 {
                vec![(0, 0)]
            } else {
                (0..n.div_ceil(chunk))
                    .map(|c| (c * chunk, chunk.min(n - c * chunk)))
                    .collect()
            };
            let side = ((self.opts.max_tests_per_dispatch / chunk as u64) as f64).sqrt() as u32;
            let side = (side / 16 * 16).clamp(16, 16 * 2048);
            let (tw, th) = (side.min(w), side.min(h));
            for ty in (0..h).step_by(th as usize) {
                for tx in (0..w).step_by(tw as usize) {
                    let size = [tw.min(w - tx), th.min(h - ty)];
                    // The cast covers a 4x2 pixel block per invocation, the resolve one pixel.
                    let groups = [size[0].div_ceil(32), size[1].div_ceil(16)];
                    let rgroups = [size[0].div_ceil(8), size[1].div_ceil(8)];
                    let first_slot = slots.len() as u32;
                    for (ci, &(first, count)) in chunks.iter().enumerate() {
                        slots.push(CastParams {
                            tile_origin: [tx, ty],
                            tile_size: size,
                            tri_first: first,
                            tri_count: count,
                            first_chunk: u32::from(ci == 0),
                            ..base
                        });
                        plan.steps.push(Step::Cast {
                            slot: slots.len() as u32 - 1,
                            groups,
                        });
                        plan.tests
                            .push(size[0] as u64 * size[1] as u64 * count as u64);
                    }
                    plan.steps.push(Step::Resolve {
                        slot: first_slot,
                        groups: rgroups,
                    });
                    plan.tests.push(0);
                }
            }
        }

        let scope = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let params_size = slots.len() as u64 * PARAM_STRIDE;
        let params = grow(
            device,
            &mut self.params,
            "tuvcast params",
            params_size,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        let hits_size = (w as u64 * h as u64 * std::mem::size_of::<Hit>() as u64).max(16);
        if hits_size > device.limits().max_storage_buffer_binding_size {
            return Err(Error::DeviceLimit(format!(
                "image {w}x{h} needs a {hits_size}-byte hit buffer, above the device's max_storage_buffer_binding_size of {}",
                device.limits().max_storage_buffer_binding_size
            )));
        }
        let hits = grow(
            device,
            &mut self.hits,
            "tuvcast hits",
            hits_size,
            wgpu::BufferUsages::STORAGE,
        );
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu(format!(
                "out of memory allocating per-view buffers: {e}"
            )));
        }
        let mut bytes = vec![0u8; params_size as usize];
        for (i, s) in slots.iter().enumerate() {
            let at = i * PARAM_STRIDE as usize;
            bytes[at..at + std::mem::size_of::<CastParams>()]
                .copy_from_slice(bytemuck::bytes_of(s));
        }
        queue.write_buffer(&params, 0, &bytes);

        let param_binding = wgpu::BindingResource::Buffer(wgpu::BufferBinding {
            buffer: &params,
            offset: 0,
            size: wgpu::BufferSize::new(std::mem::size_of::<CastParams>() as u64),
        });
        let base_entries = [
            wgpu::BindGroupEntry {
                binding: 0,
                resource: param_binding.clone(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: scene.positions.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: scene.triangles.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: hits.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 4,
                resource: scene.method_data.as_entire_binding(),
            },
        ];
        let cast_bg = match (&scene.bvh, &self.bvh_pipeline) {
            (Some(b), Some(pipeline)) => {
                let mut entries = base_entries.to_vec();
                entries.extend(b.bind_entries());
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("tuvcast cast bvh"),
                    layout: &pipeline.get_bind_group_layout(0),
                    entries: &entries,
                })
            }
            _ => device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("tuvcast cast"),
                layout: &self.cast_pipeline.get_bind_group_layout(0),
                entries: &base_entries,
            }),
        };
        let view = |t: &wgpu::Texture| t.create_view(&wgpu::TextureViewDescriptor::default());
        let (dv, bv, iv) = (view(targets.depth), view(targets.bary), view(targets.ids));
        let resolve_bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("tuvcast resolve"),
            layout: &self.resolve_pipeline.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: param_binding,
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: hits.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(&dv),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(&bv),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::TextureView(&iv),
                },
            ],
        });
        self.prepared = Some(Prepared {
            cast_bg,
            resolve_bg,
            plan,
        });
        Ok(&self.prepared.as_ref().unwrap().plan)
    }

    /// Bytes of internal per-view buffers (parameters and carried hits) this caster holds.
    /// They are grown when a view needs more and reused otherwise, never shrunk: repeated
    /// `prepare` calls at one size, or a smaller size after a larger one, keep this constant.
    pub fn scratch_bytes(&self) -> u64 {
        [&self.params, &self.hits]
            .iter()
            .map(|b| b.as_ref().map_or(0, |b| b.size()))
            .sum()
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
        if range.end > p.plan.steps.len() {
            return Err(Error::InvalidArgument(format!(
                "dispatch range {range:?} is beyond the plan's {} dispatches",
                p.plan.steps.len()
            )));
        }
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("tuvcast"),
            timestamp_writes: timestamps,
        });
        let mut bound = None;
        for step in &p.plan.steps[range] {
            // 0: brute-force cast, 1: BVH cast, 2: resolve.
            let (kind, slot, groups) = match *step {
                Step::Cast { slot, groups } => (0, slot, groups),
                Step::CastBvh { slot, groups } => (1, slot, groups),
                Step::Resolve { slot, groups } => (2, slot, groups),
            };
            let is_cast = kind != 2;
            if bound != Some(kind) {
                let pipeline = match kind {
                    0 => &self.cast_pipeline,
                    1 => self.bvh_pipeline.as_ref().ok_or_else(|| {
                        Error::InvalidArgument("BVH plan without a BVH pipeline".into())
                    })?,
                    _ => &self.resolve_pipeline,
                };
                pass.set_pipeline(pipeline);
                bound = Some(kind);
            }
            let bg = if is_cast { &p.cast_bg } else { &p.resolve_bg };
            pass.set_bind_group(0, bg, &[slot * PARAM_STRIDE as u32]);
            pass.dispatch_workgroups(groups[0], groups[1], 1);
        }
        Ok(())
    }
}

fn compute_pipeline(
    device: &wgpu::Device,
    label: &str,
    source: &str,
    entry: &str,
) -> wgpu::ComputePipeline {
    let desc = wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    };
    // SAFETY: naga's runtime checks are (1) clamped buffer indices and (2) a counter that
    // bounds every loop. (1) is unneeded because every index the shaders read is validated on
    // the host before upload (`GpuScene` refuses triangles whose indices are not below the
    // vertex count; pixel and triangle ranges come from the host's plan, and buffers are sized
    // for them). (2) is unneeded because every loop runs over a count from the uniform
    // parameters. Together they cost about 2.5x in the brute-force loop on lavapipe.
    let module = unsafe {
        device.create_shader_module_trusted(desc, wgpu::ShaderRuntimeChecks::unchecked())
    };
    let layout = match entry {
        "cast_primary" => cast_layout(device),
        "cast_bvh" | "cast_bvh_subgroup" | "cast_bvh_quad" => bvh_layout(device),
        _ => resolve_layout(device),
    };
    let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(label),
        layout: Some(&pl),
        module: &module,
        entry_point: Some(entry),
        compilation_options: Default::default(),
        cache: None,
    })
}

pub(crate) fn params_entry() -> wgpu::BindGroupLayoutEntry {
    params_entry_sized(std::mem::size_of::<CastParams>() as u64)
}

/// A dynamic-offset uniform at binding 0 of `size` bytes.
pub(crate) fn params_entry_sized(size: u64) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding: 0,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: true,
            min_binding_size: wgpu::BufferSize::new(size),
        },
        count: None,
    }
}

pub(crate) fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn texture_entry(binding: u32, format: wgpu::TextureFormat) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::StorageTexture {
            access: wgpu::StorageTextureAccess::WriteOnly,
            format,
            view_dimension: wgpu::TextureViewDimension::D2,
        },
        count: None,
    }
}

fn cast_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("tuvcast cast"),
        entries: &[
            params_entry(),
            storage_entry(1, true),
            storage_entry(2, true),
            storage_entry(3, false),
            storage_entry(4, true),
        ],
    })
}

fn bvh_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let mut entries = vec![
        params_entry(),
        storage_entry(1, true),
        storage_entry(2, true),
        storage_entry(3, false),
        storage_entry(4, true),
    ];
    entries.extend(crate::gpu::bvh_scene::bvh_layout_entries());
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("tuvcast cast bvh"),
        entries: &entries,
    })
}

fn resolve_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("tuvcast resolve"),
        entries: &[
            params_entry(),
            storage_entry(1, true),
            texture_entry(2, DEPTH_FORMAT),
            texture_entry(3, BARY_FORMAT),
            texture_entry(4, IDS_FORMAT),
        ],
    })
}

/// Returns a buffer of at least `size` bytes, reusing `slot`'s when it is big enough.
fn grow(
    device: &wgpu::Device,
    slot: &mut Option<wgpu::Buffer>,
    label: &str,
    size: u64,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    if let Some(b) = slot {
        if b.size() >= size {
            return b.clone();
        }
    }
    // Grow by half again, but never past what one binding may hold.
    let max = device
        .limits()
        .max_storage_buffer_binding_size
        .min(device.limits().max_buffer_size);
    let cap = slot
        .as_ref()
        .map_or(size, |b| size.max((b.size() + b.size() / 2).min(max)));
    let b = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: cap,
        usage,
        mapped_at_creation: false,
    });
    *slot = Some(b.clone());
    b
}
