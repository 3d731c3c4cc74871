//! Arbitrary ray batches: [`RayBatch`] (recorded into the caller's encoder, rays and hits in the
//! caller's buffers) and [`Renderer::cast_rays`](crate::Renderer::cast_rays) (from a slice).
//!
//! # Per-ray semantics, next to Open3D
//!
//! | tuvcast [`RayHit`]     | Open3D `RaycastingScene.cast_rays` | on a miss            |
//! | ---------------------- | ---------------------------------- | -------------------- |
//! | `t`                    | `t_hit`                            | `+inf` (both)        |
//! | —  (one geometry)      | `geometry_ids`                     | Open3D: `INVALID_ID` |
//! | `id` (triangle index)  | `primitive_ids`                    | `u32::MAX` (both)    |
//! | `u`, `v`               | `primitive_uvs`                    | `(0, 0)` (both)      |
//! | `normal`               | `primitive_normals`                | `(0, 0, 0)` (both)   |
//! | `flags` bit 0          | —                                  | invalid ray          |
//!
//! * `t` is in **units of the given direction**, as in Open3D: the hit point is
//!   `origin + t · dir` whatever `|dir|` is. `t_min` and `t_max` are in the same units; a hit
//!   needs `t_min < t < t_max`. (Internally the direction is normalised, so the intersection
//!   method sees the same unit-length rays as the image path, and `t` is divided by `|dir|`.)
//! * `(u, v)`: `P = (1−u−v)·A + u·B + v·C` in the triangle's index order (Open3D uses the same
//!   barycentric convention for `primitive_uvs`).
//! * `normal`: the unit geometric normal `normalize(cross(B − A, C − A))` in the index order of
//!   [`Geometry`](crate::Geometry) (the file's vertex order), *not* flipped to face the ray.
//!   Open3D's `primitive_normals` is the same cross product.
//! * `id` indexes [`Scene::geometry`](crate::Scene::geometry)'s triangles; map it back to glTF
//!   nodes with [`Scene::triangle_source`](crate::Scene::triangle_source). tuvcast has one
//!   geometry, so there is no `geometry_ids`.
//! * Ties: the smaller `t` wins, an exact tie goes to the smaller triangle id (as in the image
//!   path).
//! * **Invalid rays** — a direction that is `(0, 0, 0)` or has a non-finite component, a
//!   non-finite origin, or a NaN `t_min`/`t_max` — give a miss with `flags & 1 == 1`, and are
//!   counted ([`RayResults::invalid_rays`]); they never propagate NaN. `t_min > t_max` is a
//!   valid, empty range (a plain miss).
//! * Directions are used in f32; `|dir|` must stay below ~1e38 (it is normalised without
//!   overflow, by its largest component first).
//!
//! # Buffer layouts (for [`RayBatch`])
//!
//! * rays: `count` × 32 bytes, [`RayDesc`]: `origin.xyz, t_min, dir.xyz, t_max` as `f32`
//!   (WGSL `struct { origin: vec4<f32>, dir: vec4<f32> }`). Usage: `STORAGE` (plus however you
//!   fill it, e.g. `COPY_DST`).
//! * hits: `count` × 32 bytes, [`RayHit`]: `t, u, v: f32, id: u32, normal: [f32; 3], flags: u32`
//!   (WGSL `struct { t: f32, u: f32, v: f32, id: u32, n: vec3<f32>, flags: u32 }`). Usage:
//!   `STORAGE` (plus `COPY_SRC` to read it back). The pass writes every element `0..count`.
//!
//! # Dispatches
//!
//! Triangles are tested in chunks of at most [`RayCasterOptions::max_chunk`] (≤ 32,768 by
//! default: Mesa 22.3 lavapipe ends an invocation after 65,535 loop iterations) and rays in
//! blocks sized so that rays × chunk ≤ [`RayCasterOptions::max_tests_per_dispatch`], and at most
//! `max_compute_workgroups_per_dimension` × 64 rays. The nearest hit is carried between chunks in
//! the hits buffer itself, so a batch needs no scratch memory beyond its parameters.
//!
//! # Acceleration
//!
//! A plain scene is searched brute force: every ray against every triangle, in chunks. A scene
//! uploaded with a BVH ([`GpuScene::upload_accel`]) is traversed instead: the module is
//! [`shaders::rays_bvh_module`] (the triangle loop replaced by `bvh_trace`), and the plan has
//! one "chunk" covering the whole scene, since the traversal bounds its own loop iterations.
//! Answers are bit-identical to the plain list (same method, same acceptance rule); `id` is
//! the original triangle id.

use crate::error::{Error, Result};
use crate::gpu::pass::RayCasterOptions;
use crate::gpu::scene::GpuScene;
use crate::layout::RayParams;
pub use crate::layout::{RayDesc, RayHit, HIT_BYTES, RAY_BYTES, RAY_INVALID};
use crate::shaders;

/// Dynamic-offset stride of the parameter slots.
const PARAM_STRIDE: u64 = 256;
/// Workgroup size of `cast_rays` (x).
const WORKGROUP: u32 = 64;

/// What [`Renderer::cast_rays`](crate::Renderer::cast_rays) returns.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RayResults {
    /// One per input ray, in order.
    pub hits: Vec<RayHit>,
    /// Rays that were invalid (reported as misses with [`RAY_INVALID`] set).
    pub invalid_rays: usize,
}

struct PreparedBatch {
    bind_group: Option<wgpu::BindGroup>,
    /// (param slot, workgroups) per dispatch.
    steps: Vec<(u32, u32)>,
    bvh: bool,
}

/// The ray-batch pipeline plus its parameter buffer (grown as needed, reused).
///
/// Like [`RayCaster`](crate::RayCaster): [`RayBatch::prepare`] writes the per-batch
/// parameters with the queue and binds the buffers; [`RayBatch::encode`] only records
/// dispatches into the caller's encoder (it never submits or polls).
pub struct RayBatch {
    opts: RayCasterOptions,
    pipeline: wgpu::ComputePipeline,
    /// For BVH scenes; created on the first one.
    bvh_pipeline: Option<wgpu::ComputePipeline>,
    params: Option<wgpu::Buffer>,
    prepared: Option<PreparedBatch>,
}

impl RayBatch {
    /// Builds the `cast_rays` pipeline for `opts.method`.
    pub fn new(device: &wgpu::Device, opts: RayCasterOptions) -> Result<RayBatch> {
        opts.validate()?;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let pipeline = rays_pipeline(device, opts, false);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu(format!(
                "creating the {} ray-batch pipeline: {e}",
                opts.method.name()
            )));
        }
        Ok(RayBatch {
            opts,
            pipeline,
            bvh_pipeline: None,
            params: None,
            prepared: None,
        })
    }

    pub fn options(&self) -> &RayCasterOptions {
        &self.opts
    }

    /// Bytes of internal buffers this batch holds (its parameter buffer), for leak checks.
    pub fn scratch_bytes(&self) -> u64 {
        self.params.as_ref().map_or(0, |b| b.size())
    }

    /// Number of dispatches the last [`RayBatch::prepare`] planned.
    pub fn dispatch_count(&self) -> usize {
        self.prepared.as_ref().map_or(0, |p| p.steps.len())
    }

    /// Binds `scene`, the caller's `rays` buffer (`count` [`RayDesc`]s from offset 0, usage
    /// `STORAGE`) and `hits` buffer (room for `count` [`RayHit`]s, usage `STORAGE`), and
    /// writes the dispatch parameters with `queue`. Call again when any of them changes.
    /// `count == 0` is allowed (nothing is recorded).
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        rays: &wgpu::Buffer,
        count: u32,
        hits: &wgpu::Buffer,
    ) -> Result<()> {
        if !scene.serves(self.opts.method) {
            return Err(Error::InvalidArgument(format!(
                "the scene was uploaded for the {} method, but this batch runs {}: upload with \
                 GpuScene::upload_for(.., Method::{:?})",
                scene.method().name(),
                self.opts.method.name(),
                self.opts.method
            )));
        }
        for (name, buf, per) in [("rays", rays, RAY_BYTES), ("hits", hits, HIT_BYTES)] {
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
        }

        if count == 0 {
            self.prepared = Some(PreparedBatch {
                bind_group: None,
                steps: Vec::new(),
                bvh: false,
            });
            return Ok(());
        }
        // Triangle chunks × ray blocks. A BVH scene is one chunk: the traversal bounds itself.
        let n = scene.triangle_count;
        let bvh = scene.bvh.is_some();
        let chunk = if bvh {
            crate::gpu::pass::BVH_TESTS_PER_RAY as u32
        } else {
            n.clamp(1, self.opts.max_chunk)
        };
        let chunks: Vec<(u32, u32)> = if n == 0 || bvh {
            vec![(0, n)]
        } else {
            (0..n.div_ceil(chunk))
                .map(|c| (c * chunk, chunk.min(n - c * chunk)))
                .collect()
        };
        let max_groups = device.limits().max_compute_workgroups_per_dimension.max(1);
        let by_tests = (self.opts.max_tests_per_dispatch / chunk as u64).max(WORKGROUP as u64);
        let block = (by_tests.min(max_groups as u64 * WORKGROUP as u64) as u32 / WORKGROUP
            * WORKGROUP)
            .max(WORKGROUP);
        let mut slots = Vec::new();
        let mut steps = Vec::new();
        let mut first = 0u32;
        while first < count {
            let size = block.min(count - first);
            for (ci, &(tri_first, tri_count)) in chunks.iter().enumerate() {
                slots.push(RayParams {
                    ray_first: first,
                    ray_count: size,
                    tri_first,
                    tri_count,
                    first_chunk: u32::from(ci == 0),
                    last_chunk: u32::from(ci + 1 == chunks.len()),
                    _pad: [0; 2],
                });
                steps.push((slots.len() as u32 - 1, size.div_ceil(WORKGROUP)));
            }
            first += size;
        }

        let params_size = (slots.len().max(1) as u64) * PARAM_STRIDE;
        let params = match &self.params {
            Some(b) if b.size() >= params_size => b.clone(),
            old => {
                let cap = old
                    .as_ref()
                    .map_or(params_size, |b| params_size.max(b.size() + b.size() / 2));
                let b = device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("tuvcast ray params"),
                    size: cap,
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                self.params = Some(b.clone());
                b
            }
        };
        let mut bytes = vec![0u8; slots.len() * PARAM_STRIDE as usize];
        for (i, s) in slots.iter().enumerate() {
            let at = i * PARAM_STRIDE as usize;
            bytes[at..at + std::mem::size_of::<RayParams>()].copy_from_slice(bytemuck::bytes_of(s));
        }
        if !bytes.is_empty() {
            queue.write_buffer(&params, 0, &bytes);
        }
        fn binding(b: &wgpu::Buffer, bytes: u64) -> wgpu::BindingResource<'_> {
            wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer: b,
                offset: 0,
                size: wgpu::BufferSize::new(bytes),
            })
        }
        if bvh && self.bvh_pipeline.is_none() {
            let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
            let p = rays_pipeline(device, self.opts, true);
            if let Some(e) = pollster::block_on(scope.pop()) {
                return Err(Error::Gpu(format!(
                    "creating the {} BVH ray-batch pipeline: {e}",
                    self.opts.method.name()
                )));
            }
            self.bvh_pipeline = Some(p);
        }
        let pipeline = if bvh {
            self.bvh_pipeline.as_ref().unwrap()
        } else {
            &self.pipeline
        };
        let mut entries = vec![
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &params,
                    offset: 0,
                    size: wgpu::BufferSize::new(std::mem::size_of::<RayParams>() as u64),
                }),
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
                resource: binding(hits, count as u64 * HIT_BYTES),
            },
            wgpu::BindGroupEntry {
                binding: 4,
                resource: scene.method_data.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 5,
                resource: binding(rays, count as u64 * RAY_BYTES),
            },
        ];
        if let Some(b) = &scene.bvh {
            entries.extend(b.bind_entries());
        }
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("tuvcast rays"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        self.prepared = Some(PreparedBatch {
            bind_group: Some(bind_group),
            steps,
            bvh,
        });
        Ok(())
    }

    /// Records the prepared batch's dispatches into `encoder`, in one compute pass.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        let p = self.prepared.as_ref().ok_or_else(|| {
            Error::InvalidArgument("RayBatch::encode called before prepare".into())
        })?;
        let Some(bind_group) = &p.bind_group else {
            return Ok(());
        };
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("tuvcast rays"),
            timestamp_writes: None,
        });
        let pipeline = match (p.bvh, &self.bvh_pipeline) {
            (true, Some(b)) => b,
            _ => &self.pipeline,
        };
        pass.set_pipeline(pipeline);
        for &(slot, groups) in &p.steps {
            pass.set_bind_group(0, bind_group, &[slot * PARAM_STRIDE as u32]);
            pass.dispatch_workgroups(groups, 1, 1);
        }
        Ok(())
    }
}

fn rays_pipeline(
    device: &wgpu::Device,
    opts: RayCasterOptions,
    bvh: bool,
) -> wgpu::ComputePipeline {
    let source = if bvh {
        shaders::rays_bvh_module(opts.method)
    } else {
        shaders::rays_module(opts.method)
    };
    let desc = wgpu::ShaderModuleDescriptor {
        label: Some("tuvcast cast_rays"),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    };
    // SAFETY: as in `gpu::pass`: every index the shader reads is validated on the host. Ray
    // indices are below `count`, and `prepare` checks that both buffers hold `count` elements;
    // triangle indices are checked by `GpuScene`; loops run over counts from the uniform
    // parameters.
    let module = unsafe {
        device.create_shader_module_trusted(desc, wgpu::ShaderRuntimeChecks::unchecked())
    };
    let storage = |binding: u32, read_only: bool| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    };
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("tuvcast rays"),
        entries:
            &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: true,
                        min_binding_size: wgpu::BufferSize::new(
                            std::mem::size_of::<RayParams>() as u64
                        ),
                    },
                    count: None,
                },
                storage(1, true),
                storage(2, true),
                storage(3, false),
                storage(4, true),
                storage(5, true),
            ]
            .into_iter()
            .chain(
                bvh.then(crate::gpu::bvh_scene::bvh_layout_entries)
                    .into_iter()
                    .flatten(),
            )
            .collect::<Vec<_>>(),
    });
    let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("tuvcast rays"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("tuvcast rays"),
        layout: Some(&pl),
        module: &module,
        entry_point: Some("cast_rays"),
        compilation_options: Default::default(),
        cache: None,
    })
}

/// Host-side state of [`Renderer::cast_rays`](crate::Renderer::cast_rays): the batch pipeline
/// and the upload / hits / readback buffers, reused while large enough.
pub(crate) struct SliceCaster {
    batch: RayBatch,
    rays: Option<wgpu::Buffer>,
    hits: Option<wgpu::Buffer>,
    readback: Option<wgpu::Buffer>,
}

impl SliceCaster {
    pub(crate) fn new(device: &wgpu::Device, opts: RayCasterOptions) -> Result<SliceCaster> {
        Ok(SliceCaster {
            batch: RayBatch::new(device, opts)?,
            rays: None,
            hits: None,
            readback: None,
        })
    }

    pub(crate) fn scratch_bytes(&self) -> u64 {
        self.batch.scratch_bytes()
            + [&self.rays, &self.hits, &self.readback]
                .iter()
                .map(|b| b.as_ref().map_or(0, |b| b.size()))
                .sum::<u64>()
    }

    /// Casts `rays` in host batches that fit one storage binding, submitting and waiting per
    /// batch, with at most `tests_per_submit` ray–triangle tests per submission.
    pub(crate) fn cast(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        rays: &[RayDesc],
        tests_per_submit: u64,
    ) -> Result<RayResults> {
        let max_binding = device.limits().max_storage_buffer_binding_size;
        // Rays per host batch: one binding's worth, and at most 1 Mi rays (32 MiB per buffer).
        let per_batch = (max_binding / RAY_BYTES).clamp(1, 1 << 20) as usize;
        let tris = if scene.bvh.is_some() {
            crate::gpu::pass::BVH_TESTS_PER_RAY
        } else {
            (scene.triangle_count as u64).max(1)
        };
        let per_submit = (tests_per_submit / tris).clamp(WORKGROUP as u64, 1 << 20) as usize;
        let per_batch = per_batch.min(per_submit);
        let mut hits = Vec::with_capacity(rays.len());
        let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
        for part in rays.chunks(per_batch) {
            let bytes = part.len() as u64 * RAY_BYTES;
            let rb = ensure(
                device,
                &mut self.rays,
                "tuvcast rays",
                bytes,
                wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            );
            let hb = ensure(
                device,
                &mut self.hits,
                "tuvcast ray hits",
                bytes,
                wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            );
            let back = ensure(
                device,
                &mut self.readback,
                "tuvcast ray readback",
                bytes,
                wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            );
            queue.write_buffer(&rb, 0, bytemuck::cast_slice(part));
            self.batch
                .prepare(device, queue, scene, &rb, part.len() as u32, &hb)?;
            let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("tuvcast rays"),
            });
            self.batch.encode(&mut enc)?;
            enc.copy_buffer_to_buffer(&hb, 0, &back, 0, bytes);
            queue.submit([enc.finish()]);
            hits.extend(read_hits(device, &back, part.len())?);
        }
        if let Some(e) = pollster::block_on(validation.pop()) {
            return Err(Error::Gpu(e.to_string()));
        }
        let invalid_rays = hits.iter().filter(|h| h.is_invalid()).count();
        Ok(RayResults { hits, invalid_rays })
    }
}

fn ensure(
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
    let b = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size.max(HIT_BYTES),
        usage,
        mapped_at_creation: false,
    });
    *slot = Some(b.clone());
    b
}

/// Maps `buf` and reads its first `n` hits.
pub fn read_hits(device: &wgpu::Device, buf: &wgpu::Buffer, n: usize) -> Result<Vec<RayHit>> {
    if n == 0 {
        return Ok(Vec::new());
    }
    let slice = buf.slice(..n as u64 * HIT_BYTES);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| Error::Gpu(format!("waiting for the GPU: {e}")))?;
    rx.recv()
        .map_err(|_| Error::Gpu("readback callback dropped".into()))?
        .map_err(|e| Error::Gpu(format!("mapping the hits buffer: {e}")))?;
    let out = {
        let data = slice
            .get_mapped_range()
            .map_err(|e| Error::Gpu(format!("reading the hits buffer: {e:?}")))?;
        bytemuck::pod_collect_to_vec(&data)
    };
    buf.unmap();
    Ok(out)
}
