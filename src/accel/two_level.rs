//! Two-level acceleration: each mesh once, in object space, with its own BVH, and a top-level
//! BVH over the instances that place them (`Accel::TwoLevel`). What it holds is what the scene
//! holds: unique triangles, one BVH per mesh, 64 bytes per instance and 2 × instances − 1 top
//! nodes, against every drawn triangle in world space for the flattened form.
//!
//! - **Meshes.** An instance (one [`Instance::id`](crate::scene::Instance::id)) draws the
//!   consecutive scene primitives that share its id; instances that draw the same primitive
//!   list share one [`TlMesh`]: its primitives concatenated in order, so the id of a triangle
//!   within the mesh plus the instance's first flattened id is its flattened id.
//! - **Top level.** One leaf per instance (the build's `max_leaf` 1), so it always has
//!   2n − 1 nodes: [`TwoLevel::set_transforms`] rebuilds it in place, the buffers keep their
//!   sizes and the GPU's bind groups stay valid. Its boxes are the mesh root boxes' corners
//!   moved to world space in f64, widened for the object-space transform's rounding (see
//!   [`instance_box`]) and rounded outward to f32.
//! - **Depth.** The build keeps every tree within [`MAX_STACK`] (src/accel/build.rs), so the
//!   two-level walk's stack never holds more than twice that (`TL_MAX_STACK` in
//!   shaders/tlas_walk.wgsl).

use glam::{DMat4, DVec3, Vec3};
use rayon::prelude::*;

use super::build::build_boxes;
use super::{escapes, BuildConfig, Bvh, BvhNode, ESCAPE_DONE, MAX_STACK};
use crate::error::{Error, Result};
use crate::layout::{GpuInstance, INSTANCE_MIRRORED};
use crate::scene::{Geometry, Scene};

/// One mesh of a two-level scene: the scene primitives it concatenates, their triangles in
/// object space, and its BVH.
#[derive(Clone, Debug)]
pub struct TlMesh {
    /// Indices into [`Scene::meshes`], in the order their triangles are concatenated.
    pub parts: Vec<usize>,
    pub geometry: Geometry,
    pub bvh: Bvh,
}

/// One instance: its mesh, its world-from-object transform and its first flattened id.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TlInstance {
    /// Index into [`TwoLevel::meshes`].
    pub mesh: usize,
    pub world: DMat4,
    /// The flattened scene's id of the instance's first triangle.
    pub first_id: u32,
}

/// A scene's two levels (see the module docs). Made only by [`TwoLevel::build`], and changed
/// only by [`TwoLevel::set_transforms`], which rebuilds the top: every tree is one the build
/// made, so the GPU upload needs no separate validation of it.
#[derive(Clone, Debug)]
pub struct TwoLevel {
    meshes: Vec<TlMesh>,
    instances: Vec<TlInstance>,
    top: Vec<BvhNode>,
    /// Instance id of each top-level leaf position (the GPU's instance slots).
    order: Vec<u32>,
    top_scale: f32,
    top_depth: u32,
    config: BuildConfig,
}

impl TwoLevel {
    /// Builds the meshes' BVHs (in parallel over meshes) and the top level over `scene`'s
    /// instances, with `config` for every tree (the top forces one instance per leaf).
    /// Fails where a transform is singular or not finite, or ids would pass `u32`.
    pub fn build(scene: &Scene, config: &BuildConfig) -> Result<TwoLevel> {
        config.validate()?;
        let total = scene.first_triangle(scene.instances().len());
        if total >= u32::MAX as u64 {
            return Err(Error::InvalidArgument(format!(
                "the scene draws {total} triangles; triangle ids are 32-bit"
            )));
        }
        let mut lists: Vec<Vec<usize>> = Vec::new();
        let mut by_list = std::collections::HashMap::new();
        let mut instances = Vec::with_capacity(scene.instance_count());
        for range in scene.instance_ranges() {
            let first = &scene.instances()[range.start];
            let parts: Vec<usize> = scene.instances()[range.clone()]
                .iter()
                .map(|i| i.mesh)
                .collect();
            let mesh = *by_list.entry(parts.clone()).or_insert_with(|| {
                lists.push(parts);
                lists.len() - 1
            });
            instances.push(TlInstance {
                mesh,
                world: first.world,
                first_id: scene.first_triangle(range.start) as u32,
            });
        }
        let meshes = lists
            .into_par_iter()
            .map(|parts| {
                let geometry = concat(scene, &parts);
                let bvh = Bvh::build(&geometry, config)?;
                Ok(TlMesh {
                    parts,
                    geometry,
                    bvh,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let mut two = TwoLevel {
            meshes,
            instances,
            top: Vec::new(),
            order: Vec::new(),
            top_scale: 0.0,
            top_depth: 0,
            config: *config,
        };
        two.build_top()?;
        Ok(two)
    }

    /// Replaces every instance's world transform (in instance id order) and rebuilds the top
    /// level only: the meshes and their BVHs are untouched. On an error nothing changes.
    pub fn set_transforms(&mut self, worlds: &[DMat4]) -> Result<()> {
        if worlds.len() != self.instances.len() {
            return Err(Error::InvalidArgument(format!(
                "{} transforms for {} instances",
                worlds.len(),
                self.instances.len()
            )));
        }
        let old: Vec<DMat4> = self.instances.iter().map(|i| i.world).collect();
        for (i, w) in self.instances.iter_mut().zip(worlds) {
            i.world = *w;
        }
        if let Err(e) = self.build_top() {
            for (i, w) in self.instances.iter_mut().zip(old) {
                i.world = w;
            }
            self.build_top()?;
            return Err(e);
        }
        Ok(())
    }

    fn build_top(&mut self) -> Result<()> {
        let boxes = (self.instances.iter().enumerate())
            .map(|(k, inst)| {
                let root = &self.meshes[inst.mesh].bvh.nodes()[0];
                instance_box(k, &inst.world, root)
            })
            .collect::<Result<Vec<_>>>()?;
        let cfg = self.config.with_max_leaf(1);
        let built = build_boxes(boxes.len(), |i| boxes[i], &cfg);
        debug_assert!(built.stats.depth as usize <= MAX_STACK);
        self.top = built.nodes;
        self.order = built.order;
        self.top_scale = built.scale;
        self.top_depth = built.stats.depth;
        Ok(())
    }

    pub fn meshes(&self) -> &[TlMesh] {
        &self.meshes
    }
    /// By instance id.
    pub fn instances(&self) -> &[TlInstance] {
        &self.instances
    }
    /// The top level's nodes: leaves hold one instance slot each (`index`, `count` 1).
    pub fn top(&self) -> &[BvhNode] {
        &self.top
    }
    /// The instance id in each slot (top-level leaf position).
    pub fn order(&self) -> &[u32] {
        &self.order
    }
    /// The top level's largest world coordinate magnitude (its slab test's widening).
    pub fn top_scale(&self) -> f32 {
        self.top_scale
    }
    pub fn top_depth(&self) -> u32 {
        self.top_depth
    }
    /// Triangles held (each mesh once).
    pub fn held_triangles(&self) -> usize {
        self.meshes.iter().map(|m| m.bvh.triangle_count()).sum()
    }
    /// Nodes of every mesh's BVH.
    pub fn mesh_nodes(&self) -> usize {
        self.meshes.iter().map(|m| m.bvh.nodes().len()).sum()
    }
    /// The most steps one ray's stackless walk can take (the continuation's bound,
    /// src/gpu/budget.rs): each top node once, and each instance entered at most once, its
    /// mesh's nodes and triangles each once, plus the step that leaves it.
    pub fn walk_bound(&self) -> u64 {
        let per_mesh: Vec<u64> = (self.meshes.iter())
            .map(|m| (m.bvh.nodes().len() + m.bvh.triangle_count() + 1) as u64)
            .collect();
        let inside: u64 = self.instances.iter().map(|i| per_mesh[i.mesh]).sum();
        self.top.len() as u64 + inside
    }

    /// The GPU's instance records, by slot, given each mesh's first node in the combined array.
    pub fn gpu_instances(&self, mesh_root: &[u32]) -> Vec<GpuInstance> {
        (self.order.iter())
            .map(|&id| {
                let inst = &self.instances[id as usize];
                let inv = inst.world.inverse();
                let row = |r: usize| {
                    let m = inv.transpose();
                    m.col(r).as_vec4().to_array()
                };
                let mesh = &self.meshes[inst.mesh];
                GpuInstance {
                    row0: row(0),
                    row1: row(1),
                    row2: row(2),
                    root: mesh_root[inst.mesh],
                    first_id: inst.first_id,
                    flags: if inst.world.determinant() < 0.0 {
                        INSTANCE_MIRRORED
                    } else {
                        0
                    },
                    scale: mesh.bvh.scene_scale(),
                }
            })
            .collect()
    }

    /// The top level's escape indices (the stackless continuation's, src/accel/escape.rs).
    pub fn top_escapes(&self) -> Vec<u32> {
        escapes(&self.top)
    }
}

/// Mesh escapes offset to the combined array, keeping [`ESCAPE_DONE`] (the walk leaves the
/// instance there).
pub fn mesh_escapes(nodes: &[BvhNode], first_node: u32) -> Vec<u32> {
    (escapes(nodes).into_iter())
        .map(|e| if e == ESCAPE_DONE { e } else { e + first_node })
        .collect()
}

/// The scene primitives `parts` concatenated into one object-space geometry.
fn concat(scene: &Scene, parts: &[usize]) -> Geometry {
    let mut g = Geometry::default();
    for &p in parts {
        let m = &scene.meshes()[p];
        let base = g.positions.len() as u32;
        g.positions.extend_from_slice(&m.positions);
        g.triangles
            .extend(m.triangles.iter().map(|t| t.map(|i| i + base)));
    }
    g.mirrored = vec![false; g.triangles.len()];
    g
}

/// Instance `k`'s world box: the corners of its mesh's root box (`root`) moved by `world` in
/// f64, widened and rounded outward to f32.
///
/// Why widened: the walk tests triangles against the object-space ray, which the GPU computes
/// in f32 from the world ray; the world point of an object-space hit differs from the world
/// ray's point at that t by about 3 ulps × κ × the magnitudes involved, κ = ‖L‖‖L⁻¹‖ the linear
/// part's condition number. The slab test already widens every box by 2^-14 of the ray's and
/// the scene's magnitude (src/accel/ray_box.rs), which covers κ up to about 2^8; the box is
/// widened by κ × 2^-20 of its own magnitude on top, so strongly non-uniform scales stay
/// covered, and the margin scales with the scene.
pub fn instance_box(k: usize, world: &DMat4, root: &BvhNode) -> Result<(Vec3, Vec3)> {
    let det = world.determinant();
    if !world.is_finite() || det == 0.0 || !det.is_finite() {
        return Err(Error::InvalidArgument(format!(
            "instance {k}: the transform is singular or not finite"
        )));
    }
    let (lo, hi) = (root.min().as_dvec3(), root.max().as_dvec3());
    if root.count == 0 && root.is_leaf() {
        // An empty mesh: a point box no ray's slab test can miss-handle.
        let p = world.transform_point3(DVec3::ZERO).as_vec3();
        return Ok((p, p));
    }
    let mut min = DVec3::INFINITY;
    let mut max = DVec3::NEG_INFINITY;
    for c in 0..8 {
        let p = DVec3::new(
            if c & 1 == 0 { lo.x } else { hi.x },
            if c & 2 == 0 { lo.y } else { hi.y },
            if c & 4 == 0 { lo.z } else { hi.z },
        );
        let w = world.transform_point3(p);
        min = min.min(w);
        max = max.max(w);
    }
    let lin = glam::DMat3::from_mat4(*world);
    let kappa = lin
        .to_cols_array()
        .iter()
        .map(|x| x.abs())
        .fold(0.0, f64::max)
        * lin
            .inverse()
            .to_cols_array()
            .iter()
            .map(|x| x.abs())
            .fold(0.0, f64::max)
        * 3.0;
    let pad = kappa * 2f64.powi(-20) * min.abs().max(max.abs()).max_element();
    // No separate outward rounding: pad >= 3 × 2^-20 × |c| for every coordinate c, more
    // than the 2^-24 × (|c| + pad) that rounding min - pad (or max + pad) to f32 can move it.
    let a = (min - DVec3::splat(pad)).as_vec3();
    let b = (max + DVec3::splat(pad)).as_vec3();
    if !(a.is_finite() && b.is_finite()) {
        return Err(Error::InvalidArgument(format!(
            "instance {k}: its world box is not finite in f32"
        )));
    }
    Ok((a, b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::procedural::{icosphere, SplitMix64};
    use crate::scene::{Instance, Mesh};
    use glam::DQuat;

    /// `n` placements: even ones draw primitives [0, 1] (one glTF mesh of two primitives),
    /// odd ones primitive [2]; seeded rotations, non-uniform scales up to 1000:1, every third
    /// mirrored.
    fn scene(n: usize) -> Scene {
        let prim = |s: u32, k: usize| {
            let g = icosphere(s);
            Mesh {
                gltf_mesh: k,
                primitive: 0,
                positions: g.positions,
                triangles: g.triangles,
            }
        };
        let meshes = vec![prim(1, 0), prim(0, 0), prim(2, 1)];
        let mut rng = SplitMix64(5);
        let mut u = || rng.next_f32() as f64;
        let mut instances = Vec::new();
        for id in 0..n as u32 {
            let axis = DVec3::new(u() - 0.5, u() - 0.5, u() + 0.1).normalize();
            let s = DVec3::new(1.0 + 999.0 * u(), 0.5 + u(), 0.001 + u());
            let s = if id % 3 == 0 {
                s * DVec3::new(-1.0, 1.0, 1.0)
            } else {
                s
            };
            let t = DVec3::new(10.0 * id as f64, 3.0 * u(), -2.0 * u());
            let world = DMat4::from_scale_rotation_translation(
                s,
                DQuat::from_axis_angle(axis, 6.0 * u()),
                t,
            );
            let parts: &[usize] = if id % 2 == 0 { &[0, 1] } else { &[2] };
            for &mesh in parts {
                instances.push(Instance {
                    id,
                    node: id as usize,
                    instance: None,
                    mesh,
                    world,
                });
            }
        }
        Scene::new(meshes, instances, Vec::new()).unwrap()
    }

    #[test]
    fn instances_sharing_a_primitive_list_share_one_mesh_and_keep_flat_ids() {
        let s = scene(7);
        let two = TwoLevel::build(&s, &BuildConfig::default()).unwrap();
        assert_eq!(two.meshes().len(), 2);
        assert_eq!(two.meshes()[0].parts, vec![0, 1]);
        assert_eq!(two.instances().len(), 7);
        for (id, r) in s.instance_ranges().into_iter().enumerate() {
            let inst = &two.instances()[id];
            assert_eq!(inst.first_id as u64, s.first_triangle(r.start));
            assert_eq!(inst.mesh, id % 2);
            // The mesh's local id k plus first_id is the flat id of the same triangle.
            let m = &two.meshes()[inst.mesh];
            let k = m.geometry.triangle_count() - 1;
            let src = s.triangle_source(inst.first_id + k as u32).unwrap();
            assert_eq!(src.instance_id, id as u32);
        }
        let held: usize = (s.meshes().iter()).map(|m| m.triangles.len()).sum();
        assert_eq!(two.held_triangles(), held);
    }

    #[test]
    fn the_top_has_one_instance_per_leaf_and_keeps_its_size_when_moved() {
        for n in [0usize, 1, 2, 7, 100] {
            let s = scene(n);
            let mut two = TwoLevel::build(&s, &BuildConfig::default()).unwrap();
            let want = (2 * n).max(2) - 1;
            assert_eq!(two.top().len(), want, "{n} instances");
            let mut slots: Vec<u32> = (two.top().iter())
                .filter(|t| t.is_leaf() && t.count == 1)
                .map(|t| two.order()[t.index as usize])
                .collect();
            slots.sort();
            assert_eq!(slots, (0..n as u32).collect::<Vec<_>>());
            assert!(two.top_depth() as usize <= MAX_STACK);
            let moved: Vec<DMat4> = (two.instances().iter())
                .map(|i| DMat4::from_translation(DVec3::new(0.0, 5.0, 0.0)) * i.world)
                .collect();
            two.set_transforms(&moved).unwrap();
            assert_eq!(two.top().len(), want, "{n} instances, moved");
        }
    }

    /// Every vertex of every instance, moved to world space in f64, lies in its top-level
    /// leaf's box (the box the walk prunes with), for transforms up to 1000:1 non-uniform.
    #[test]
    fn instance_boxes_hold_their_world_space_vertices() {
        let s = scene(30);
        let two = TwoLevel::build(&s, &BuildConfig::default()).unwrap();
        for (slot, &id) in two.order().iter().enumerate() {
            let leaf = two
                .top()
                .iter()
                .find(|t| t.is_leaf() && t.index as usize == slot)
                .unwrap();
            let inst = &two.instances()[id as usize];
            for p in &two.meshes()[inst.mesh].geometry.positions {
                let w = inst.world.transform_point3(p.as_dvec3());
                let (lo, hi) = (leaf.min().as_dvec3(), leaf.max().as_dvec3());
                assert!(
                    w.cmpge(lo).all() && w.cmple(hi).all(),
                    "instance {id}: {w} not in {lo}..{hi}"
                );
            }
        }
    }

    #[test]
    fn bad_transforms_are_refused_and_change_nothing() {
        let s = scene(4);
        let mut two = TwoLevel::build(&s, &BuildConfig::default()).unwrap();
        let before = two.top().to_vec();
        let mut w: Vec<DMat4> = two.instances().iter().map(|i| i.world).collect();
        w[2] = DMat4::from_scale(DVec3::new(1.0, 0.0, 1.0));
        let e = two.set_transforms(&w).unwrap_err().to_string();
        assert!(e.contains("instance 2") && e.contains("singular"), "{e}");
        assert!(two.set_transforms(&w[..3]).is_err());
        assert_eq!(two.top(), &before[..]);
        // The walk bound counts the top once and each instance's mesh whole, plus its exit.
        let per: Vec<u64> = (two.meshes().iter())
            .map(|m| (m.bvh.nodes().len() + m.bvh.triangle_count() + 1) as u64)
            .collect();
        let want = two.top().len() as u64 + [0, 1, 0, 1].iter().map(|&m| per[m]).sum::<u64>();
        assert_eq!(two.walk_bound(), want);
    }
}
