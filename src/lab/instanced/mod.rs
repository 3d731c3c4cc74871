//! Procedural instanced scenes: glTF meshes held once and placed many times, for the
//! two-level acceleration's tests and benches (issue 12).
//!
//! An [`InstancedLayout`] is what a glTF file with instancing says: meshes (each a list of
//! triangle primitives, in object space), a parent transform, and groups of placements, each
//! group drawing one mesh at a list of local T·R·S transforms. From it come
//! - the [`Scene`] (via [`Scene::new`], world = parent × local composed in f64),
//!   [`InstancedLayout::scene`];
//! - a camera that frames it ([`InstancedLayout::camera`]);
//! - the same scene as a GLB in two forms ([`glb`]): one node per placement, or one
//!   EXT_mesh_gpu_instancing node per group, which the loader must read to the same scene.
//!
//! Every transform component is rounded to f32 where it is made ([`Trs::new`]), because a
//! glTF file holds f32: the in-memory scene and both files then carry the same numbers, and
//! the loader composes them with the same f64 operations as [`InstancedLayout::scene`].
//!
//! Scale-free: the recipes ([`fields`]) take a `scale`, applied to the parent transform; a
//! power of two scales every world transform entry, the bounds and the framing camera's eye
//! exactly, so the images do not change.

pub mod fields;
pub mod glb;

use glam::{DMat4, DQuat, DVec3};

use crate::bounds::Bounds;
use crate::camera::Camera;
use crate::error::Result;
use crate::scene::{Geometry, Instance, Mesh, Scene};

pub use fields::{
    bench_10k, bench_1k, nested_field, shared_meshes, sphere, sphere_field, Arrangement, FieldSpec,
};
pub use glb::{write_glb, GlbForm};

/// A glTF T·R·S transform, each component already rounded to f32 (what a file can hold).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trs {
    pub translation: [f32; 3],
    /// Unit quaternion `x, y, z, w` (unit up to its f32 rounding; [`Trs::matrix`] normalises,
    /// as the loader does).
    pub rotation: [f32; 4],
    /// Per-axis scale; a negative component (an odd number of them) mirrors.
    pub scale: [f32; 3],
}

impl Trs {
    pub const IDENTITY: Trs = Trs {
        translation: [0.0; 3],
        rotation: [0.0, 0.0, 0.0, 1.0],
        scale: [1.0; 3],
    };

    /// The transform rounded to f32 component by component.
    pub fn new(translation: DVec3, rotation: DQuat, scale: DVec3) -> Trs {
        let r = rotation.normalize();
        Trs {
            translation: translation.as_vec3().to_array(),
            rotation: [r.x as f32, r.y as f32, r.z as f32, r.w as f32],
            scale: scale.as_vec3().to_array(),
        }
    }

    /// `T·R·S` in f64, from the f32 components, with the quaternion normalised: what the
    /// loader builds from the same numbers in a file (src/gltf/nodes.rs, `trs`).
    pub fn matrix(&self) -> DMat4 {
        crate::gltf::trs(
            DVec3::from_array(self.translation.map(f64::from)),
            DQuat::from_array(self.rotation.map(f64::from)),
            DVec3::from_array(self.scale.map(f64::from)),
        )
    }

    /// `k·(T·R·S)` for a uniform `k`, which is `(k·T)·R·(k·S)`: exact for a power of two.
    pub fn scaled(&self, k: f64) -> Trs {
        let mul = |v: [f32; 3]| v.map(|c| (c as f64 * k) as f32);
        Trs {
            translation: mul(self.translation),
            rotation: self.rotation,
            scale: mul(self.scale),
        }
    }

    /// True where the transform mirrors (an odd number of negative scale components).
    pub fn mirrors(&self) -> bool {
        self.scale.iter().filter(|&&s| s < 0.0).count() % 2 == 1
    }
}

/// Placements of one mesh: the glTF mesh drawn by each of `locals`, in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    /// Index into [`InstancedLayout::meshes`].
    pub mesh: usize,
    /// Each placement's transform under the parent.
    pub locals: Vec<Trs>,
}

/// What an instanced glTF file says: meshes held once, a parent transform, and groups of
/// placements. Instance ids run over the groups in order, then each group's placements.
#[derive(Clone, Debug, PartialEq)]
pub struct InstancedLayout {
    /// The glTF meshes, each a list of triangle primitives in object space (only
    /// `positions` and `triangles` of each [`Geometry`] are used).
    pub meshes: Vec<Vec<Geometry>>,
    /// The transform every placement sits under (the file's root node).
    pub parent: Trs,
    pub groups: Vec<Group>,
}

impl InstancedLayout {
    /// Placements, over all groups: the instance count.
    pub fn instance_count(&self) -> usize {
        self.groups.iter().map(|g| g.locals.len()).sum()
    }

    /// Triangles held: each primitive of each mesh once.
    pub fn held_triangles(&self) -> usize {
        self.meshes
            .iter()
            .flatten()
            .map(|p| p.triangles.len())
            .sum()
    }

    /// Triangles drawn: each placement counts its mesh's primitives.
    pub fn drawn_triangles(&self) -> u64 {
        let per_mesh: Vec<u64> = (self.meshes.iter())
            .map(|m| m.iter().map(|p| p.triangles.len() as u64).sum())
            .collect();
        (self.groups.iter())
            .map(|g| per_mesh[g.mesh] * g.locals.len() as u64)
            .sum()
    }

    /// Each placement's world transform (parent × local, in f64), in instance-id order.
    pub fn worlds(&self) -> impl Iterator<Item = (usize, DMat4)> + '_ {
        let parent = self.parent.matrix();
        (self.groups.iter())
            .flat_map(move |g| g.locals.iter().map(move |l| (g.mesh, parent * l.matrix())))
    }

    /// The scene the file forms of [`glb`] load to. Its instances carry the node-per-placement
    /// form's node numbers (node 0 is the parent; placement `k` is node `1 + k`, named
    /// `instance k`). Scene meshes are numbered as the loader numbers them: by first use, each
    /// glTF mesh's primitives in order.
    pub fn scene(&self) -> Result<Scene> {
        let mut meshes = Vec::new();
        let mut first_prim: Vec<Option<usize>> = vec![None; self.meshes.len()];
        let mut instances = Vec::with_capacity(self.instance_count());
        for (k, (mi, world)) in self.worlds().enumerate() {
            let first = *first_prim[mi].get_or_insert_with(|| {
                let at = meshes.len();
                meshes.extend(self.meshes[mi].iter().enumerate().map(|(pi, p)| Mesh {
                    gltf_mesh: mi,
                    primitive: pi,
                    positions: p.positions.clone(),
                    triangles: p.triangles.clone(),
                }));
                at
            });
            for pi in 0..self.meshes[mi].len() {
                instances.push(Instance {
                    id: k as u32,
                    node: 1 + k,
                    instance: None,
                    mesh: first + pi,
                    world,
                });
            }
        }
        let names = std::iter::once(Some("parent".to_string()))
            .chain((0..self.instance_count()).map(|k| Some(format!("instance {k}"))))
            .collect();
        Ok(Scene::new(meshes, instances, Vec::new())?.with_node_names(names))
    }

    /// World bounds, from each placement's transformed object-space box (8 corners): they
    /// contain every vertex (an affine map keeps points in the hull of the box's image) and
    /// cost O(instances), not O(drawn vertices), which a 10,000-instance scene needs.
    pub fn bounds(&self) -> Bounds {
        let boxes: Vec<Bounds> = (self.meshes.iter())
            .map(|m| {
                let mut b = Bounds::EMPTY;
                for p in m.iter().flat_map(|p| &p.positions) {
                    b.grow(p.as_dvec3());
                }
                b
            })
            .collect();
        let mut out = Bounds::EMPTY;
        for (mi, world) in self.worlds() {
            let b = boxes[mi];
            if b.is_empty() {
                continue;
            }
            for c in 0..8 {
                let pick = |bit: usize, lo: f64, hi: f64| if c & bit == 0 { lo } else { hi };
                let p = DVec3::new(
                    pick(1, b.min.x, b.max.x),
                    pick(2, b.min.y, b.max.y),
                    pick(4, b.min.z, b.max.z),
                );
                out.grow(world.transform_point3(p));
            }
        }
        out
    }

    /// A camera framing the whole layout ([`Camera::framing`] of [`InstancedLayout::bounds`]):
    /// it scales with the scene.
    pub fn camera(&self, width: u32, height: u32) -> Result<Camera> {
        Camera::framing(&self.bounds(), width, height)
    }
}
