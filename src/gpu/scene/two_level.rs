//! The two-level side of a [`GpuScene`]: a [`TwoLevel`] packed into the BVH bindings (the
//! combined node array: the top level first, then every mesh's BVH; see
//! shaders/tlas_bindings.wgsl) and the instances (binding 15), and the in-place update of the
//! top level ([`GpuScene::set_instance_transforms`]).

use super::bvh::{upload_arrays, BvhInfo, WalkArrays};
use super::generation::Generation;
use super::pack::{pack_leaf_order, validate};
use super::{GpuScene, SceneAccel};
use crate::accel::two_level::mesh_escapes;
use crate::accel::{BuildConfig, BvhNode, CheckedBvh, TwoLevel};
use crate::error::{Error, Result};
use crate::layout::BvhParams;
use crate::methods::Method;
use crate::scene::Geometry;

/// What a two-level scene holds on the GPU, by part, next to the flattened form's bytes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct TwoLevelBytes {
    /// Unique triangles (reordered, 16 B), their id map (4 B) and the method's data.
    pub triangles: u64,
    /// Their vertices, inline in leaf order (three of 16 B per unique triangle, object space).
    pub vertices: u64,
    /// Every node (32 B) and its escape index (4 B): the top level and each mesh's BVH.
    pub nodes: u64,
    /// The instances (64 B each).
    pub instances: u64,
}

impl TwoLevelBytes {
    /// What `two` takes on the GPU with `method`'s per-triangle data (what
    /// [`GpuScene::upload_two_level`] allocates, without buffer slack): no device needed.
    pub fn of(two: &TwoLevel, method: Method) -> TwoLevelBytes {
        let tris = two.held_triangles() as u64;
        let nodes = (two.top().len() + two.mesh_nodes()) as u64;
        TwoLevelBytes {
            triangles: tris
                * (super::TRIANGLE_BYTES + 4 + method.extra_bytes_per_triangle() as u64),
            vertices: tris * super::LEAF_VERTEX_BYTES,
            nodes: nodes * (32 + super::bvh::ESCAPE_BYTES),
            instances: two.instances().len() as u64 * super::bvh::INSTANCE_BYTES,
        }
    }

    pub fn total(&self) -> u64 {
        self.triangles + self.vertices + self.nodes + self.instances
    }
}

/// The first node and triangle of each mesh in the combined arrays (its inline vertices start
/// at three times its first triangle).
fn offsets(two: &TwoLevel) -> Vec<(u32, u32)> {
    let mut node = two.top().len() as u32;
    let mut tri = 0u32;
    (two.meshes().iter())
        .map(|m| {
            let at = (node, tri);
            node += m.bvh.nodes().len() as u32;
            tri += m.bvh.triangle_count() as u32;
            at
        })
        .collect()
}

/// `two` packed for upload with `method`'s data of each mesh's reordered triangles.
fn arrays(two: &TwoLevel, method: Method) -> Result<WalkArrays> {
    let offs = offsets(two);
    let mut a = WalkArrays {
        corners: Default::default(),
        triangles: Vec::new(),
        nodes: two.top().to_vec(),
        ids: Vec::new(),
        escapes: two.top_escapes(),
        method_data: Vec::new(),
        instances: two.gpu_instances(&offs.iter().map(|o| o.0).collect::<Vec<_>>()),
        scene_scale: two.top_scale(),
        tlas_nodes: two.top().len() as u32,
        // No wide kernel over two levels (the caster runs the quad's there).
        wide: Vec::new(),
        info: BvhInfo::default(),
    };
    for (m, &(node0, tri0)) in two.meshes().iter().zip(&offs) {
        validate(&m.geometry)?;
        // The build made both, but the shaders run unchecked: the flat upload's check, per
        // mesh (every index, leaf range and child in range, the depth recomputed).
        let checked = CheckedBvh::new(&m.bvh, &m.geometry)?;
        let bvh = &m.bvh;
        a.nodes.extend(bvh.nodes().iter().map(|n| {
            let mut n = *n;
            n.index += if n.is_leaf() { tri0 } else { node0 };
            n
        }));
        a.escapes.extend(mesh_escapes(bvh.nodes(), node0));
        let unflagged = vec![false; bvh.triangle_count()];
        let (verts, tris) = pack_leaf_order(&checked, &unflagged, tri0);
        for (all, mesh) in a.corners.iter_mut().zip(verts) {
            all.extend(mesh);
        }
        a.triangles.extend(tris);
        a.ids.extend_from_slice(bvh.original_ids());
        if method.vec4s_per_triangle() > 0 {
            let reordered = Geometry::new(m.geometry.positions.clone(), bvh.triangles().to_vec());
            a.method_data.extend(method.precompute(&reordered));
        }
    }
    let depth = two.top_depth()
        + 1
        + (two.meshes().iter())
            .map(|m| m.bvh.depth())
            .max()
            .unwrap_or(0);
    let build_ms = (two.meshes().iter())
        .map(|m| m.bvh.stats().build_time.as_secs_f64() * 1e3)
        .sum();
    a.info = BvhInfo {
        node_count: a.nodes.len(),
        depth,
        build_ms,
        leaf_count: a.nodes.iter().filter(|n| n.is_leaf()).count(),
        sah_cost: 0.0,
        ..BvhInfo::default()
    };
    Ok(a)
}

/// Each instance id's first flattened triangle id, then the total (`GpuScene::instance_first`).
fn instance_table(device: &wgpu::Device, queue: &wgpu::Queue, two: &TwoLevel) -> wgpu::Buffer {
    let mut v: Vec<u32> = two.instances().iter().map(|i| i.first_id).collect();
    let last = two.instances().last();
    v.push(last.map_or(0, |i| {
        i.first_id + two.meshes()[i.mesh].bvh.triangle_count() as u32
    }));
    crate::gpu::kit::upload_bytes(
        device,
        queue,
        "tuvcast instance table",
        bytemuck::cast_slice(&v),
    )
}

impl GpuScene {
    /// Uploads a two-level scene built on the host ([`TwoLevel::build`]) with `method`'s data.
    /// Fails with [`Error::DeviceLimit`] where an array does not fit the device.
    pub fn upload_two_level(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        two: TwoLevel,
        method: Method,
    ) -> Result<GpuScene> {
        let a = arrays(&two, method)?;
        let up = upload_arrays(device, queue, &a, method)?;
        Ok(GpuScene {
            positions: up.positions,
            triangles: up.triangles,
            method_data: up.method_data,
            method,
            vertex_count: 3 * a.triangles.len() as u32,
            triangle_count: a.triangles.len() as u32,
            accel: SceneAccel::Bvh(Box::new(up.buffers)),
            generation: Generation::default(),
            bvh_build: BuildConfig::default(),
            instance_first: instance_table(device, queue, &two),
            two_level: Some(Box::new(two)),
        })
    }

    /// The host copy of a two-level scene's structure, where it is one.
    pub fn two_level(&self) -> Option<&TwoLevel> {
        self.two_level.as_deref()
    }

    /// GPU bytes of a two-level scene by part, where it is one ([`TwoLevelBytes::of`]).
    pub fn two_level_bytes(&self) -> Option<TwoLevelBytes> {
        Some(TwoLevelBytes::of(self.two_level.as_deref()?, self.method))
    }

    /// Moves the instances of a two-level scene: `worlds` holds each instance's new
    /// world-from-object transform, by instance id. Rebuilds the top level on the host (the
    /// meshes' BVHs and triangles stay as they are, nothing else is uploaded) and rewrites it
    /// in place: the buffers keep their sizes, so passes prepared with this scene stay valid
    /// and need no new `prepare` (the generation is not bumped). The write is ordered before
    /// the next `queue.submit`, like any `write_buffer`.
    ///
    /// Fails with [`Error::InvalidArgument`] on a scene that is not two-level, a count that is
    /// not the instance count, or a singular or non-finite transform; nothing changes then.
    pub fn set_instance_transforms(
        &mut self,
        queue: &wgpu::Queue,
        worlds: &[glam::DMat4],
    ) -> Result<()> {
        let (Some(two), SceneAccel::Bvh(b)) = (self.two_level.as_deref_mut(), &mut self.accel)
        else {
            return Err(Error::InvalidArgument(
                "set_instance_transforms needs a two-level scene (Accel::TwoLevel)".into(),
            ));
        };
        two.set_transforms(worlds)?;
        let roots: Vec<u32> = offsets(two).iter().map(|o| o.0).collect();
        let top: &[BvhNode] = two.top();
        queue.write_buffer(&b.nodes[0], 0, bytemuck::cast_slice(top));
        queue.write_buffer(&b.escapes, 0, bytemuck::cast_slice(&two.top_escapes()));
        let inst = two.gpu_instances(&roots);
        if !inst.is_empty() {
            queue.write_buffer(&b.instances, 0, bytemuck::cast_slice(&inst));
        }
        b.params_value = BvhParams {
            scene_scale: two.top_scale(),
            ..b.params_value
        };
        queue.write_buffer(&b.params, 0, bytemuck::bytes_of(&b.params_value));
        Ok(())
    }
}
