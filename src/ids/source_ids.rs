//! [`SourceIds`]: per element of a triangle-id array (an image's pixels, a batch's rays), the
//! instance id, glTF mesh, primitive and triangle within the primitive it hit.

use rayon::prelude::*;

use crate::frame::MISS_ID;
use crate::scene::{Scene, TriangleSource};

/// Elements per rayon task: one binary search each is cheap, so small images stay on the
/// calling thread (a 64×48 image is one task) and big ones spread over the pool.
const CHUNK: usize = 1 << 14;

/// The glTF sources of an array of flattened triangle ids, one entry per element in the
/// array's order (struct of arrays, as the `.npy` files hold them). Each is [`MISS_ID`]
/// (`u32::MAX`) where the triangle id is a miss, or is not a triangle of the scene.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SourceIds {
    /// The instance id ([`Instance::id`](crate::Instance::id)): scene nodes depth-first,
    /// then each node's EXT_mesh_gpu_instancing instances in order.
    pub instance: Vec<u32>,
    /// Index of the glTF mesh (`meshes[i]` in the file).
    pub mesh: Vec<u32>,
    /// Index of the primitive within that glTF mesh.
    pub primitive: Vec<u32>,
    /// Index of the triangle within that primitive, after strips and fans are unrolled.
    pub primitive_triangle: Vec<u32>,
}

/// A [`TriangleSource`] as the four ids. Mesh and primitive indices are `usize` in the scene
/// model; a file cannot name 2^32 meshes or primitives within the loader's limits (each costs
/// JSON tokens), and a hand-built scene that did would see [`MISS_ID`], never a wrapped id.
fn ids_of(s: TriangleSource) -> [u32; 4] {
    let narrow = |v: usize| u32::try_from(v).unwrap_or(MISS_ID);
    [
        s.instance_id,
        narrow(s.mesh),
        narrow(s.primitive),
        s.triangle,
    ]
}

impl SourceIds {
    /// The sources of `triangle_ids` in `scene`, by [`Scene::triangle_source`] (a binary
    /// search over the instances per element), in parallel over chunks of the array.
    pub fn of(scene: &Scene, triangle_ids: &[u32]) -> SourceIds {
        let n = triangle_ids.len();
        let mut out = SourceIds {
            instance: vec![MISS_ID; n],
            mesh: vec![MISS_ID; n],
            primitive: vec![MISS_ID; n],
            primitive_triangle: vec![MISS_ID; n],
        };
        (
            triangle_ids.par_chunks(CHUNK),
            out.instance.par_chunks_mut(CHUNK),
            out.mesh.par_chunks_mut(CHUNK),
            out.primitive.par_chunks_mut(CHUNK),
            out.primitive_triangle.par_chunks_mut(CHUNK),
        )
            .into_par_iter()
            .for_each(|(ids, inst, mesh, prim, tri)| {
                for (k, &id) in ids.iter().enumerate() {
                    // `triangle_source` is `None` for MISS_ID and for ids past the scene.
                    if let Some(s) = scene.triangle_source(id) {
                        [inst[k], mesh[k], prim[k], tri[k]] = ids_of(s);
                    }
                }
            });
        out
    }

    /// Elements in each array.
    pub fn len(&self) -> usize {
        self.instance.len()
    }

    /// True for the sources of an empty id array.
    pub fn is_empty(&self) -> bool {
        self.instance.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Instance, Mesh};
    use glam::{DMat4, DVec3, Vec3};

    /// `n` triangles over 3 positions: only the count matters to the ids.
    fn mesh(gltf_mesh: usize, primitive: usize, n: usize) -> Mesh {
        Mesh {
            gltf_mesh,
            primitive,
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            triangles: vec![[0, 1, 2]; n],
        }
    }

    fn placed(id: u32, node: usize, instance: Option<usize>, mesh: usize, x: f64) -> Instance {
        Instance {
            id,
            node,
            instance,
            mesh,
            world: DMat4::from_translation(DVec3::new(x, 0.0, 0.0)),
        }
    }

    /// glTF mesh 3 has primitives 0 (2 triangles) and 1 (3 triangles); glTF mesh 5 has
    /// primitive 0 (1 triangle). Instance 0: node 1 draws mesh 3 (both primitives);
    /// instances 1, 2: node 4's EXT instances 0 and 1 draw mesh 5; instance 3: node 6 draws
    /// mesh 3 again. Flattened triangle ids, worked out by hand:
    ///   0..2  instance 0, mesh 3, primitive 0, triangles 0, 1
    ///   2..5  instance 0, mesh 3, primitive 1, triangles 0, 1, 2
    ///   5     instance 1, mesh 5, primitive 0, triangle 0
    ///   6     instance 2, mesh 5, primitive 0, triangle 0
    ///   7..9  instance 3, mesh 3, primitive 0, triangles 0, 1
    ///   9..12 instance 3, mesh 3, primitive 1, triangles 0, 1, 2
    fn scene() -> Scene {
        let meshes = vec![mesh(3, 0, 2), mesh(3, 1, 3), mesh(5, 0, 1)];
        let instances = vec![
            placed(0, 1, None, 0, 0.0),
            placed(0, 1, None, 1, 0.0),
            placed(1, 4, Some(0), 2, 1.0),
            placed(2, 4, Some(1), 2, 2.0),
            placed(3, 6, None, 0, 3.0),
            placed(3, 6, None, 1, 3.0),
        ];
        Scene::new(meshes, instances, Vec::new()).unwrap()
    }

    #[test]
    fn ids_map_to_instance_mesh_primitive_and_triangle() {
        let s = scene();
        assert_eq!(s.triangle_count(), 12);
        let m = MISS_ID;
        // Every triangle, then a miss, an id one past the scene and the largest non-miss id.
        let ids: Vec<u32> = (0..12).chain([m, 12, m - 1]).collect();
        let got = SourceIds::of(&s, &ids);
        let want = SourceIds {
            instance: vec![0, 0, 0, 0, 0, 1, 2, 3, 3, 3, 3, 3, m, m, m],
            mesh: vec![3, 3, 3, 3, 3, 5, 5, 3, 3, 3, 3, 3, m, m, m],
            primitive: vec![0, 0, 1, 1, 1, 0, 0, 0, 0, 1, 1, 1, m, m, m],
            primitive_triangle: vec![0, 1, 0, 1, 2, 0, 0, 0, 1, 0, 1, 2, m, m, m],
        };
        assert_eq!(got, want);
        assert_eq!(got.len(), ids.len());
    }

    #[test]
    fn big_arrays_split_over_tasks_give_the_same_ids() {
        // Several chunks, the last one partial: each element keeps its own position.
        let s = scene();
        let ids: Vec<u32> = (0..3 * CHUNK as u32 + 17).map(|i| i % 14).collect();
        let got = SourceIds::of(&s, &ids);
        for (k, &id) in ids.iter().enumerate() {
            let want = s.triangle_source(id).map_or([MISS_ID; 4], ids_of);
            let have = [
                got.instance[k],
                got.mesh[k],
                got.primitive[k],
                got.primitive_triangle[k],
            ];
            assert_eq!(have, want, "element {k}, id {id}");
        }
        assert!(SourceIds::of(&s, &[]).is_empty());
    }
}
