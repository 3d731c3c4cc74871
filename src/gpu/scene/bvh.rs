//! The BVH side of a [`GpuScene`](super::GpuScene): the node, reordered-triangle and id-map
//! buffers the BVH traversal kernels read, and their upload.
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
//! | inline vertices        | 16 B    | 6        | 50,331,648 vertices (3 a triangle) |
//! | id map                 | 4 B     | 1        | 33,554,432 ids                     |
//! | wide nodes             | 64 B    | 2        | 4,194,304 wide nodes               |
//!
//! The vertices are stored inline in leaf order, one array per corner of the reordered
//! triangles ([`pack_leaf_order`]), each split over two bindings like the triangles: a leaf's
//! test loads them without following an index. That costs
//! 48 bytes per triangle where the shared vertices cost 16 per vertex (about 8 per triangle
//! on a closed mesh, 48 on a triangle soup), so on closed meshes the BVH scene's GPU bytes
//! grow by most of a half to nearly double (`tuvcast info` gives the figures).
//!
//! The 4-wide quantized nodes ([`WideBvh`], for `BvhKernel::Wide`) are uploaded beside the
//! binary ones, which the stackless continuation walks: about one wide node per three binary
//! inner nodes, 64 bytes each. A tree that cannot be collapsed ([`WideBvh::new`] gives `None`)
//! uploads one unused node and `wide_count` 0: the wide kernel then leaves every ray to the
//! continuation.
//!
//! With the default build (leaves of at most 4 triangles) a mesh has about 0.6–0.8 nodes per
//! triangle, so on lavapipe the BVH path renders scenes up to about 16M triangles; beyond what
//! fits, [`GpuScene::upload_accel`](super::GpuScene::upload_accel) fails with [`Error::DeviceLimit`] giving the sizes.

use std::mem::size_of;

use crate::accel::wide::wide_node_count;
use crate::accel::{escapes, BuildStats, Bvh, CheckedBvh, WideBvh};
use crate::error::{Error, Result};
use crate::gpu::kit::bind::{entry, BVH_FIRST, INSTANCES, MORE_POSITIONS, WIDE_NODES};
use crate::gpu::kit::buffers::binding_max;
use crate::gpu::kit::{create, scoped, upload_bytes};
use crate::layout::{BvhNode, BvhParams, GpuInstance, WideNode};
use crate::methods::Method;
use crate::scene::Geometry;

use super::pack::{pack_leaf_order, validate, TRIANGLE_BYTES, VERTEX_BYTES};

/// Bindings per split array, in the order of the table above (mirrored in cast_bvh.wgsl).
pub const NODE_BINDINGS: u64 = 3;
pub const TRIANGLE_BINDINGS: u64 = 2;
pub const VERTEX_BINDINGS: u64 = 6;
pub const WIDE_BINDINGS: u64 = 2;
/// Bytes of one wide node.
pub const WIDE_NODE_BYTES: u64 = size_of::<WideNode>() as u64;

/// What the BVH of a [`GpuScene`](super::GpuScene) is, for reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct BvhInfo {
    pub node_count: usize,
    pub depth: u32,
    pub build_ms: f64,
    pub leaf_count: usize,
    pub sah_cost: f64,
    /// Wide nodes uploaded for `BvhKernel::Wide` (0: the tree could not be collapsed, or two
    /// levels, which have none).
    pub wide_nodes: usize,
    /// Host time of the collapse into wide nodes, in ms (on top of `build_ms`).
    pub wide_ms: f64,
}

impl BvhInfo {
    pub(super) fn new(s: &BuildStats) -> Self {
        BvhInfo {
            node_count: s.node_count,
            depth: s.depth,
            build_ms: s.build_time.as_secs_f64() * 1e3,
            leaf_count: s.leaf_count,
            sah_cost: s.sah_cost,
            wide_nodes: 0,
            wide_ms: 0.0,
        }
    }
}

/// The BVH buffers of a scene. `GpuScene`'s `positions` / `triangles` hold the first binding of
/// the positions and of the *reordered* triangles; the rest is here.
pub(crate) struct BvhBuffers {
    pub params: wgpu::Buffer,
    pub ids: wgpu::Buffer,
    pub nodes: Vec<wgpu::Buffer>,
    pub triangles1: wgpu::Buffer,
    /// The inline vertices' bindings after the first: `positions1` (binding 12, the rest of
    /// the first corners), then `positions2`..`positions5` (16..=19: the second corners, the
    /// third corners, two bindings each).
    pub positions_more: Vec<wgpu::Buffer>,
    /// One escape index per node (`crate::accel::escape`), for the stackless continuation.
    pub escapes: wgpu::Buffer,
    /// Two levels: the instances by slot (binding 15); one level: a dummy no module reads.
    pub instances: wgpu::Buffer,
    /// The wide nodes' two bindings (20, 21; the second aliases the first where one holds
    /// them all).
    pub wide: Vec<wgpu::Buffer>,
    /// What `params` holds (two levels rewrite its scale with the instances).
    pub params_value: BvhParams,
    pub info: BvhInfo,
}

impl BvhBuffers {
    /// Bind-group entries 6..=13, 15..=19 and the wide nodes' (`bvh_bindings.wgsl`, `tlas_bindings.wgsl`; 14,
    /// the resume state, is the pass's).
    pub fn bind_entries(&self) -> Vec<wgpu::BindGroupEntry<'_>> {
        let bufs = [
            &self.params,
            &self.ids,
            &self.nodes[0],
            &self.nodes[1],
            &self.nodes[2],
            &self.triangles1,
            &self.positions_more[0],
            &self.escapes,
        ];
        let mut v: Vec<_> = (bufs.into_iter().zip(BVH_FIRST..))
            .map(|(b, binding)| entry(binding, b.as_entire_binding()))
            .collect();
        v.push(entry(INSTANCES, self.instances.as_entire_binding()));
        v.extend(
            (MORE_POSITIONS.iter().zip(&self.positions_more[1..]))
                .map(|(&binding, b)| entry(binding, b.as_entire_binding())),
        );
        v.extend(
            (WIDE_NODES.iter().zip(&self.wide))
                .map(|(&binding, b)| entry(binding, b.as_entire_binding())),
        );
        v
    }
}

/// GPU bytes of a BVH scene, all in: the inline vertices (three per triangle), reordered
/// triangles, nodes, their escape indices, the wide nodes and the id map (add the method's own,
/// [`Method::extra_bytes_per_triangle`]).
pub fn bvh_gpu_bytes(bvh: &Bvh) -> u64 {
    bvh.triangle_count() as u64 * (LEAF_VERTEX_BYTES + TRIANGLE_BYTES)
        + std::mem::size_of_val(bvh.nodes()) as u64
        + ESCAPE_BYTES * bvh.nodes().len() as u64
        + 4 * bvh.original_ids().len() as u64
        + WIDE_NODE_BYTES * wide_node_count(bvh.nodes()) as u64
}

/// Bytes per triangle of a BVH scene's inline vertices: three `vec4<f32>` ([`pack_leaf_order`]).
pub const LEAF_VERTEX_BYTES: u64 = 3 * VERTEX_BYTES;
/// Bytes per node of the escape indices.
pub const ESCAPE_BYTES: u64 = 4;
/// Bytes per instance of a two-level scene ([`GpuInstance`]).
pub const INSTANCE_BYTES: u64 = size_of::<GpuInstance>() as u64;

/// Largest bytes one storage binding may hold on `device`, rounded down to 256.
fn binding_limit(device: &wgpu::Device) -> u64 {
    binding_max(&device.limits()) / 256 * 256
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

/// What [`upload`] made: the first bindings of the positions and reordered triangles, the
/// method data of the reordered triangles, and the rest of the BVH.
pub(super) struct Uploaded {
    pub positions: wgpu::Buffer,
    pub triangles: wgpu::Buffer,
    pub method_data: wgpu::Buffer,
    pub buffers: BvhBuffers,
}

/// What a BVH-walking pass reads, for one BVH or two levels (src/gpu/scene/two_level.rs),
/// packed for upload: the inline vertices in leaf order, reordered triangles with their flags, nodes, their ids and
/// escapes, the method's data of the reordered triangles, and the instances (empty for one
/// level: a dummy is bound).
pub(super) struct WalkArrays {
    /// The inline vertices: corner j of every reordered triangle, for j = 0, 1, 2.
    pub corners: [Vec<[f32; 4]>; 3],
    pub triangles: Vec<[u32; 4]>,
    pub nodes: Vec<BvhNode>,
    pub ids: Vec<u32>,
    pub escapes: Vec<u32>,
    pub method_data: Vec<[f32; 4]>,
    pub instances: Vec<GpuInstance>,
    /// The wide nodes (empty: none, one unused node is bound and `wide_count` is 0).
    pub wide: Vec<WideNode>,
    pub scene_scale: f32,
    pub tlas_nodes: u32,
    pub info: BvhInfo,
}

/// Uploads a BVH checked against its geometry ([`CheckedBvh`]: every index, leaf range and
/// child in range, the depth recomputed), and `method`'s per-triangle data computed from the
/// REORDERED triangles (the shader's `intersect` gets the reordered index as `tri`), split
/// over bindings where one is too small.
pub(super) fn upload(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    checked: &CheckedBvh<'_>,
    method: Method,
) -> Result<Uploaded> {
    let (bvh, geometry) = (checked.bvh(), checked.geometry());
    // Finite positions (the indices are the checked BVH's).
    validate(geometry)?;
    let mirrored: Vec<bool> = (bvh.original_ids().iter())
        .map(|&id| geometry.is_mirrored(id as usize))
        .collect();
    let method_data = if method.vec4s_per_triangle() > 0 {
        let reordered = Geometry {
            positions: geometry.positions.clone(),
            triangles: bvh.triangles().to_vec(),
            mirrored: mirrored.clone(),
        };
        method.precompute(&reordered)
    } else {
        Vec::new()
    };
    let (corners, triangles) = pack_leaf_order(checked, &mirrored, 0);
    let started = std::time::Instant::now();
    let wide = WideBvh::new(checked).map_or_else(Vec::new, |w| w.nodes().to_vec());
    let mut info = BvhInfo::new(bvh.stats());
    info.wide_ms = started.elapsed().as_secs_f64() * 1e3;
    info.wide_nodes = wide.len();
    let arrays = WalkArrays {
        corners,
        triangles,
        nodes: bvh.nodes().to_vec(),
        ids: bvh.original_ids().to_vec(),
        escapes: escapes(bvh.nodes()),
        method_data,
        instances: Vec::new(),
        wide,
        scene_scale: bvh.scene_scale(),
        tlas_nodes: 0,
        info,
    };
    upload_arrays(device, queue, &arrays, method)
}

/// Uploads `a` for `method`, each array split over bindings where one is too small; fails
/// with [`Error::DeviceLimit`] naming the sizes where even the bindings together are.
pub(super) fn upload_arrays(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    a: &WalkArrays,
    method: Method,
) -> Result<Uploaded> {
    let nt = a.triangles.len() as u64;
    let nv = 3 * nt;
    let nn = a.nodes.len() as u64;
    if nv > u32::MAX as u64 || nt >= u32::MAX as u64 || nn >= u32::MAX as u64 {
        return Err(Error::DeviceLimit(format!(
            "{nv} vertices / {nt} triangles / {nn} nodes: indices are 32-bit"
        )));
    }
    let limit = binding_limit(device);
    let (node_split, _) = split("nodes", nn, 32, NODE_BINDINGS, limit)?;
    let (tri_split, _) = split("triangles", nt, TRIANGLE_BYTES, TRIANGLE_BINDINGS, limit)?;
    // Each corner's array over a third of the vertex bindings.
    let (vert_split, _) = split("corners", nt, VERTEX_BYTES, VERTEX_BINDINGS / 3, limit)?;
    let (_, _) = split("id map", nt, 4, 1, limit)?;
    let nw = a.wide.len() as u64;
    let (wide_split, _) = split("wide nodes", nw, WIDE_NODE_BYTES, WIDE_BINDINGS, limit)?;
    let ni = a.instances.len() as u64;
    let (_, _) = split("instances", ni, INSTANCE_BYTES, 1, limit)?;
    // The top level is rewritten in place (`set_instance_transforms`): it must lie in the
    // first node binding.
    if a.tlas_nodes as u64 > node_split {
        return Err(Error::DeviceLimit(format!(
            "the top level's {} nodes do not fit one storage binding ({node_split} nodes)",
            a.tlas_nodes
        )));
    }
    // Methods that index per-triangle data (or the flags, `triangles[tri].w`) read one
    // binding: only scenes whose triangles fit one binding can use them.
    let indexes_triangles = method.vec4s_per_triangle() > 0 || method == Method::Mt97Cull;
    if indexes_triangles && nt > tri_split {
        return Err(Error::DeviceLimit(format!(
            "the {} method reads per-triangle data from one storage binding, which holds {tri_split} \
             triangles on this device; this scene has {nt} (use mt, mt97, watertight or mt-f64, whose \
             data is split over bindings)",
            method.name()
        )));
    }
    let (_, _) = split("method data", a.method_data.len() as u64, 16, 1, limit)?;

    let total = nv * VERTEX_BYTES
        + nt * (TRIANGLE_BYTES + 4)
        + nn * (32 + ESCAPE_BYTES)
        + ni * INSTANCE_BYTES
        + nw * WIDE_NODE_BYTES;
    let what = || format!("out of memory allocating {total} bytes of BVH scene buffers");
    scoped(device, wgpu::ErrorFilter::OutOfMemory, what, || {
        let corner = |j: usize| {
            let bytes: &[u8] = bytemuck::cast_slice(&a.corners[j]);
            (
                "tuvcast bvh corners",
                bytes,
                vert_split * VERTEX_BYTES,
                VERTEX_BINDINGS / 3,
            )
        };
        let split_arrays: [(&str, &[u8], u64, u64); 5] = [
            corner(0),
            corner(1),
            corner(2),
            (
                "tuvcast bvh triangles",
                bytemuck::cast_slice(&a.triangles),
                tri_split * TRIANGLE_BYTES,
                TRIANGLE_BINDINGS,
            ),
            (
                "tuvcast bvh nodes",
                bytemuck::cast_slice(&a.nodes),
                node_split * 32,
                NODE_BINDINGS,
            ),
        ];
        let [mut positions_more, c1, c2, mut triangles1, nodes] =
            split_arrays.map(|(label, bytes, per, n)| {
                parts(device, queue, label, bytes, per as usize, n as usize)
            });
        let positions = positions_more.remove(0);
        positions_more.extend(c1.into_iter().chain(c2));
        let triangles = triangles1.remove(0);
        let triangles1 = triangles1.remove(0);
        let upload = |label, bytes: &[u8]| upload_bytes(device, queue, label, bytes);
        let ids = upload("tuvcast bvh ids", bytemuck::cast_slice(&a.ids));
        let escapes = upload("tuvcast bvh escapes", bytemuck::cast_slice(&a.escapes));
        let method_data = upload("tuvcast method data", bytemuck::cast_slice(&a.method_data));
        // One level binds a dummy: a binding holds at least one element of what it declares.
        let dummy = [GpuInstance::default()];
        let inst: &[GpuInstance] = if a.instances.is_empty() {
            &dummy
        } else {
            &a.instances
        };
        let instances = upload("tuvcast instances", bytemuck::cast_slice(inst));
        let no_wide = [WideNode::default()];
        let wide_nodes: &[WideNode] = if a.wide.is_empty() { &no_wide } else { &a.wide };
        let wide = parts(
            device,
            queue,
            "tuvcast bvh wide nodes",
            bytemuck::cast_slice(wide_nodes),
            (wide_split * WIDE_NODE_BYTES) as usize,
            WIDE_BINDINGS as usize,
        );
        let params = BvhParams {
            scene_scale: a.scene_scale,
            node_count: nn as u32,
            node_split: node_split as u32,
            tri_split: tri_split as u32,
            vert_split: vert_split as u32,
            tlas_nodes: a.tlas_nodes,
            instance_count: ni as u32,
            wide_count: nw as u32,
            wide_split: wide_split as u32,
            ..BvhParams::default()
        };
        let params_buf = create(
            device,
            "tuvcast bvh params",
            size_of::<BvhParams>() as u64,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        queue.write_buffer(&params_buf, 0, bytemuck::bytes_of(&params));
        Ok(Uploaded {
            positions,
            triangles,
            method_data,
            buffers: BvhBuffers {
                params: params_buf,
                params_value: params,
                ids,
                nodes,
                triangles1,
                positions_more,
                escapes,
                instances,
                wide,
                info: a.info,
            },
        })
    })
}

/// Uploads `data` in `n` buffers of at most `per` bytes each, by index range; where fewer hold
/// it, the rest alias the first (a binding the shader never reads past its split).
fn parts(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    data: &[u8],
    per: usize,
    n: usize,
) -> Vec<wgpu::Buffer> {
    let mut v: Vec<wgpu::Buffer> = (data.chunks(per.max(1)).take(n))
        .map(|c| upload_bytes(device, queue, label, c))
        .collect();
    if v.is_empty() {
        v.push(upload_bytes(device, queue, label, data));
    }
    while v.len() < n {
        v.push(v[0].clone());
    }
    v
}
