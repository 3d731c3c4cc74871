//! The BVH side of [`GpuScene`]: which acceleration a scene uses ([`Accel`]), and the node,
//! reordered-triangle and id-map buffers the `cast_bvh` entry point reads.
//!
//! # Splitting over bindings
//!
//! One storage binding may hold at most `min(max_storage_buffer_binding_size, max_buffer_size)`
//! bytes (lavapipe: 128 MiB). The BVH path therefore splits its arrays by index range over
//! several bindings, each at most that size: element `i` lives in binding `i / split` at
//! `i % split`, with `split = limit / element size`. The shader picks the binding with one
//! compare per load, which for scenes that fit one binding always takes the first branch.
//!
//! | array                  | element | bindings | max elements (128 MiB per binding) |
//! |------------------------|--------:|---------:|-----------------------------------:|
//! | nodes                  | 32 B    | 3        | 12,582,912 nodes                   |
//! | reordered triangles    | 16 B    | 2        | 16,777,216 triangles               |
//! | positions              | 16 B    | 2        | 16,777,216 vertices                |
//! | id map                 | 4 B     | 1        | 33,554,432 ids                     |
//!
//! With the default build (leaves of at most 4 triangles) a mesh has about 0.6–0.8 nodes per
//! triangle, so on lavapipe the BVH path renders scenes up to about 16M triangles; beyond what
//! fits, [`GpuScene::upload_accel`] fails with [`Error::DeviceLimit`] giving the sizes.

use std::mem::size_of;

use crate::accel::{Accel, BuildConfig, BuildStats, Bvh, MAX_STACK};
use crate::error::{Error, Result};
use crate::gpu::scene::{GpuScene, TRIANGLE_BYTES, VERTEX_BYTES};
use crate::layout::BvhParams;
use crate::methods::Method;
use crate::scene::Geometry;

/// Bindings per split array, in the order of the table above (mirrored in cast_bvh.wgsl).
pub const NODE_BINDINGS: u64 = 3;
pub const TRIANGLE_BINDINGS: u64 = 2;
pub const VERTEX_BINDINGS: u64 = 2;

/// What the BVH of a [`GpuScene`] is, for reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct BvhInfo {
    pub node_count: usize,
    pub depth: u32,
    pub build_ms: f64,
    pub leaf_count: usize,
    pub sah_cost: f64,
}

impl BvhInfo {
    fn new(s: &BuildStats) -> Self {
        BvhInfo {
            node_count: s.node_count,
            depth: s.depth,
            build_ms: s.build_time.as_secs_f64() * 1e3,
            leaf_count: s.leaf_count,
            sah_cost: s.sah_cost,
        }
    }
}

/// The BVH buffers of a scene. `GpuScene::positions` / `triangles` hold the first binding of
/// the positions and of the *reordered* triangles; the rest is here.
pub(crate) struct BvhBuffers {
    pub params: wgpu::Buffer,
    pub ids: wgpu::Buffer,
    pub nodes: Vec<wgpu::Buffer>,
    pub triangles1: wgpu::Buffer,
    pub positions1: wgpu::Buffer,
    pub info: BvhInfo,
}

impl BvhBuffers {
    /// Bind-group entries 6..=12 (`bvh_traverse.wgsl`).
    pub fn bind_entries(&self) -> Vec<wgpu::BindGroupEntry<'_>> {
        let bufs = [
            &self.params,
            &self.ids,
            &self.nodes[0],
            &self.nodes[1],
            &self.nodes[2],
            &self.triangles1,
            &self.positions1,
        ];
        bufs.into_iter()
            .zip(6u32..)
            .map(|(b, binding)| wgpu::BindGroupEntry {
                binding,
                resource: b.as_entire_binding(),
            })
            .collect()
    }
}

/// Layout entries 6..=12 of `bvh_traverse.wgsl`: the `BvhParams` uniform, then read-only
/// storage (id map, 3 node bindings, second triangle and position bindings).
pub fn bvh_layout_entries() -> Vec<wgpu::BindGroupLayoutEntry> {
    let mut v = vec![wgpu::BindGroupLayoutEntry {
        binding: 6,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(size_of::<BvhParams>() as u64),
        },
        count: None,
    }];
    v.extend((7..=12).map(|binding| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: true },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }));
    v
}

/// GPU bytes of a BVH scene, all in: positions, reordered triangles, nodes and the id map
/// (add the method's own, [`Method::extra_bytes_per_triangle`]).
pub fn bvh_gpu_bytes(vertices: usize, bvh: &Bvh) -> u64 {
    vertices as u64 * VERTEX_BYTES
        + bvh.triangle_count() as u64 * TRIANGLE_BYTES
        + std::mem::size_of_val(bvh.nodes()) as u64
        + 4 * bvh.original_ids().len() as u64
}

/// Largest bytes one storage binding may hold on `device`, rounded down to 256.
fn binding_limit(device: &wgpu::Device) -> u64 {
    let l = device.limits();
    l.max_storage_buffer_binding_size.min(l.max_buffer_size) / 256 * 256
}

/// Elements per binding and bindings needed for `n` elements of `elem` bytes; fails beyond
/// `max_bindings`.
fn split(what: &str, n: u64, elem: u64, max_bindings: u64, limit: u64) -> Result<(u64, u64)> {
    let per = limit / elem;
    let need = n.max(1).div_ceil(per);
    if need > max_bindings {
        return Err(Error::DeviceLimit(format!(
            "the BVH's {what} need {} bytes ({n} × {elem} B), but {max_bindings} storage bindings of \
             at most {limit} bytes each hold only {} bytes on this device",
            n * elem,
            max_bindings * per * elem
        )));
    }
    Ok((per.min(u32::MAX as u64), need))
}

impl GpuScene {
    /// Uploads `geometry` for `accel` (resolved by triangle count when [`Accel::Auto`]).
    /// With a BVH, builds it on the host (`config`, rayon) and uploads positions, reordered
    /// triangles, nodes and the id map, split over bindings where one is too small; the plain
    /// triangle list is then not uploaded.
    pub fn upload_accel(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        geometry: &Geometry,
        accel: Accel,
        config: &BuildConfig,
        method: Method,
    ) -> Result<GpuScene> {
        match accel.resolve(geometry.triangle_count()) {
            Accel::Bvh => {
                let bvh = Bvh::build(geometry, config)?;
                Self::upload_bvh_for(device, queue, geometry, &bvh, method)
            }
            _ => Self::upload_for(device, queue, geometry, method),
        }
    }

    /// [`GpuScene::upload_bvh_for`] for the default method ([`Method::Mt97`]).
    pub fn upload_bvh(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        geometry: &Geometry,
        bvh: &Bvh,
    ) -> Result<GpuScene> {
        Self::upload_bvh_for(device, queue, geometry, bvh, Method::default())
    }

    /// Uploads `geometry` with a BVH already built over it (by [`Bvh::build`] on this
    /// geometry), and `method`'s per-triangle data computed from the REORDERED triangles (the
    /// shader's `intersect` gets the reordered index as `tri`).
    pub fn upload_bvh_for(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        geometry: &Geometry,
        bvh: &Bvh,
        method: Method,
    ) -> Result<GpuScene> {
        validate(geometry)?;
        if bvh.triangle_count() != geometry.triangle_count() {
            return Err(Error::InvalidArgument(format!(
                "the BVH has {} triangles but the geometry {}",
                bvh.triangle_count(),
                geometry.triangle_count()
            )));
        }
        if bvh.depth() as usize > MAX_STACK {
            return Err(Error::InvalidArgument(format!(
                "BVH depth {} exceeds the shader's stack of {MAX_STACK}",
                bvh.depth()
            )));
        }
        let nv = geometry.positions.len() as u64;
        let nt = geometry.triangle_count() as u64;
        let nn = bvh.nodes().len() as u64;
        if nv > u32::MAX as u64 || nt >= u32::MAX as u64 || nn >= u32::MAX as u64 {
            return Err(Error::DeviceLimit(format!(
                "{nv} vertices / {nt} triangles / {nn} nodes: indices are 32-bit"
            )));
        }
        let limit = binding_limit(device);
        let (node_split, node_bindings) = split("nodes", nn, 32, NODE_BINDINGS, limit)?;
        let (tri_split, _) = split("triangles", nt, TRIANGLE_BYTES, TRIANGLE_BINDINGS, limit)?;
        let (vert_split, _) = split("vertices", nv, VERTEX_BYTES, VERTEX_BINDINGS, limit)?;
        let (_, _) = split("id map", nt, 4, 1, limit)?;
        // Methods that index per-triangle data (or the flags, `triangles[tri].w`) read one
        // binding: only scenes whose triangles fit one binding can use them.
        let indexes_triangles = method.vec4s_per_triangle() > 0 || method == Method::Mt97Cull;
        if indexes_triangles && nt > tri_split {
            return Err(Error::DeviceLimit(format!(
                "the {} method reads per-triangle data from one storage binding, which holds {tri_split} \
                 triangles on this device; this scene has {nt} (use mt97, watertight or mt-f64, whose \
                 data is split over bindings)",
                method.name()
            )));
        }
        let method_data = if method.vec4s_per_triangle() > 0 {
            let reordered = Geometry {
                positions: geometry.positions.clone(),
                triangles: bvh.triangles().to_vec(),
                mirrored: bvh.reorder(&geometry.mirrored),
            };
            method.precompute(&reordered)
        } else {
            Vec::new()
        };
        let (_, _) = split("method data", method_data.len() as u64, 16, 1, limit)?;

        let scope = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let pos: Vec<[f32; 4]> = geometry
            .positions
            .iter()
            .map(|p| [p.x, p.y, p.z, 1.0])
            .collect();
        let mirrored = bvh.reorder(&geometry.mirrored);
        let tris: Vec<[u32; 4]> = bvh
            .triangles()
            .iter()
            .zip(mirrored.iter().chain(std::iter::repeat(&false)))
            .map(|(t, &m)| [t[0], t[1], t[2], u32::from(m)])
            .collect();
        let [positions, positions1] = two_parts(
            device,
            queue,
            "tuvcast positions",
            bytemuck::cast_slice(&pos),
            vert_split * VERTEX_BYTES,
        );
        let [triangles, triangles1] = two_parts(
            device,
            queue,
            "tuvcast bvh triangles",
            bytemuck::cast_slice(&tris),
            tri_split * TRIANGLE_BYTES,
        );
        let node_bytes: &[u8] = bytemuck::cast_slice(bvh.nodes());
        let per = (node_split * 32) as usize;
        let mut nodes: Vec<wgpu::Buffer> = (0..node_bindings as usize)
            .map(|i| {
                upload_bytes(
                    device,
                    queue,
                    "tuvcast bvh nodes",
                    &node_bytes[i * per..((i + 1) * per).min(node_bytes.len())],
                )
            })
            .collect();
        while nodes.len() < NODE_BINDINGS as usize {
            nodes.push(nodes[0].clone());
        }
        let ids = upload_bytes(
            device,
            queue,
            "tuvcast bvh ids",
            bytemuck::cast_slice(bvh.original_ids()),
        );
        let method_data = upload_bytes(
            device,
            queue,
            "tuvcast method data",
            bytemuck::cast_slice(&method_data),
        );
        let params = BvhParams {
            scene_scale: bvh.scene_scale(),
            node_count: nn as u32,
            node_split: node_split as u32,
            tri_split: tri_split as u32,
            vert_split: vert_split as u32,
            _pad: [0; 3],
        };
        let params_buf = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("tuvcast bvh params"),
            size: size_of::<BvhParams>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        queue.write_buffer(&params_buf, 0, bytemuck::bytes_of(&params));
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu(format!(
                "out of memory allocating {} bytes of BVH scene buffers: {e}",
                bvh_gpu_bytes(geometry.positions.len(), bvh)
            )));
        }
        Ok(GpuScene {
            positions,
            triangles,
            method_data,
            method,
            vertex_count: nv as u32,
            triangle_count: nt as u32,
            generation: super::scene::next_generation(),
            bvh: Some(BvhBuffers {
                params: params_buf,
                ids,
                nodes,
                triangles1,
                positions1,
                info: BvhInfo::new(bvh.stats()),
            }),
        })
    }

    /// The scene's acceleration: [`Accel::Bvh`] or [`Accel::None`].
    pub fn accel(&self) -> Accel {
        if self.bvh.is_some() {
            Accel::Bvh
        } else {
            Accel::None
        }
    }

    /// The BVH's node count, depth and build time, where the scene has one.
    pub fn bvh_info(&self) -> Option<BvhInfo> {
        self.bvh.as_ref().map(|b| b.info)
    }
}

/// The shaders run without naga's bounds checks, so every index is checked here, and
/// non-finite positions (which would give NaN hits) are refused.
fn validate(g: &Geometry) -> Result<()> {
    let n = g.positions.len() as u64;
    if let Some((i, t)) = g
        .triangles
        .iter()
        .enumerate()
        .find(|(_, t)| t.iter().any(|&k| k as u64 >= n))
    {
        return Err(Error::InvalidArgument(format!(
            "triangle {i} has indices {t:?}, but there are only {n} vertices"
        )));
    }
    if let Some((i, p)) = g.positions.iter().enumerate().find(|(_, p)| !p.is_finite()) {
        return Err(Error::InvalidArgument(format!(
            "vertex {i} is not finite: {p}"
        )));
    }
    Ok(())
}

/// Uploads `data` into one buffer if it fits `per` bytes, else into two (the second holding
/// the rest); the second aliases the first when not needed.
fn two_parts(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    data: &[u8],
    per: u64,
) -> [wgpu::Buffer; 2] {
    let per = per as usize;
    if data.len() <= per {
        let b = upload_bytes(device, queue, label, data);
        [b.clone(), b]
    } else {
        [
            upload_bytes(device, queue, label, &data[..per]),
            upload_bytes(device, queue, label, &data[per..]),
        ]
    }
}

/// A `STORAGE | COPY_DST` buffer holding `data` (at least 16 bytes: no zero-sized bindings).
fn upload_bytes(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    data: &[u8],
) -> wgpu::Buffer {
    let b = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: (data.len() as u64).max(16).div_ceil(4) * 4,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    if !data.is_empty() {
        queue.write_buffer(&b, 0, data);
    }
    b
}
