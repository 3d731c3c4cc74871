//! The scene model: what the chosen glTF scene draws, and nothing more.
//!
//! A [`Scene`] holds each drawn primitive's positions and triangle indices once, in its local
//! space ([`Mesh`]), and one [`Instance`] per node that draws it. [`Scene::geometry`] flattens
//! that into one world-space triangle list ([`Geometry`]), which is what acceleration and the
//! GPU consume. Triangle ids are indices into that flattened list: instance order, then the
//! primitive's own triangle order. [`Scene::triangle_source`] maps an id back to glTF.

use glam::{DMat4, Vec3};

// Re-exported so that `scene::Bounds`, its home before it moved out, still names it.
pub use crate::bounds::Bounds;
use crate::camera::Projection;
use crate::error::{Error, Result};

/// Triangle geometry of one glTF primitive, in the primitive's local space.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Index of the glTF mesh.
    pub gltf_mesh: usize,
    /// Index of the primitive within that mesh.
    pub primitive: usize,
    /// Vertex positions (dequantised to f32 where the file uses KHR_mesh_quantization).
    pub positions: Vec<Vec3>,
    /// Triangles as index triples into `positions`, in glTF winding (strips and fans are
    /// unrolled as the glTF spec says). Every index is `< positions.len()`.
    pub triangles: Vec<[u32; 3]>,
}

/// One placement of a [`Mesh`] (one triangle primitive) by a node of the scene.
///
/// A node that draws a glTF mesh of several triangle primitives places each of them: one
/// `Instance` per primitive, consecutive in [`Scene::instances`], sharing `id`, `node`,
/// `instance` and `world`. That group is what the outputs call an *instance*.
#[derive(Clone, Debug, PartialEq)]
pub struct Instance {
    /// The instance id, what `instance_ids.npy` reports: the index of this placement's
    /// (node, EXT_mesh_gpu_instancing instance) pair, scene nodes depth-first, then each
    /// node's instances in order, counting only pairs that draw triangles.
    pub id: u32,
    /// Index of the glTF node.
    pub node: usize,
    /// The node's EXT_mesh_gpu_instancing instance (an index into its attribute accessors);
    /// `None` for a node without the extension.
    pub instance: Option<usize>,
    /// Index into [`Scene::meshes`].
    pub mesh: usize,
    /// Node-to-world transform (the product of the node path's matrices, times the instance's
    /// own transform for an instanced node).
    pub world: DMat4,
}

impl Instance {
    /// True where the transform mirrors (negative determinant). glTF then reverses the front
    /// face; tuvcast keeps the file's vertex order, so (u, v) always refer to the file's
    /// vertices, and culling methods flip their test instead.
    pub fn mirrored(&self) -> bool {
        self.world.determinant() < 0.0
    }
}

/// A camera found in the file, placed by its node.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneCamera {
    /// Index of the glTF camera.
    pub camera: usize,
    /// Index of the node that places it.
    pub node: usize,
    /// The camera's name, or the node's where the camera has none.
    pub name: Option<String>,
    /// Camera-to-world, glTF convention (+X right, +Y up, looking down −Z), with scale removed.
    pub cam_to_world: DMat4,
    /// The projection as the file gives it.
    pub projection: GltfProjection,
}

/// A glTF camera's projection, before it is fitted to an image size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GltfProjection {
    /// Vertical field of view (radians) and the file's aspect ratio, if it gives one.
    Perspective {
        yfov: f64,
        aspect_ratio: Option<f64>,
    },
    /// Half-width and half-height of the view, in scene units.
    Orthographic { xmag: f64, ymag: f64 },
}

impl GltfProjection {
    /// The projection for an image of `width`×`height` pixels. A perspective camera keeps its
    /// vertical fov and square pixels; an orthographic one keeps both magnifications.
    pub fn fit(&self, width: u32, height: u32) -> Projection {
        match *self {
            GltfProjection::Perspective { yfov, .. } => Projection::from_vfov(width, height, yfov),
            GltfProjection::Orthographic { xmag, ymag } => Projection::Orthographic {
                width: 2.0 * xmag,
                height: 2.0 * ymag,
            },
        }
    }
}

/// Where a triangle id came from in the glTF file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct TriangleSource {
    pub node: usize,
    /// The node's EXT_mesh_gpu_instancing instance; `None` (and left out of JSON) for a node
    /// without the extension.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub instance: Option<usize>,
    pub mesh: usize,
    pub primitive: usize,
    /// Index of the triangle within the primitive, after strips and fans are unrolled.
    pub triangle: u32,
    /// The instance id ([`Instance::id`]).
    pub instance_id: u32,
}

/// What a glTF scene draws: local geometry, its placements, and the cameras.
///
/// Its references hold by construction: the fields are private, and [`Scene::new`] (which
/// the loader uses too) checks that every instance names one of the meshes and every
/// mesh's triangles index its own positions. To edit a scene, take it apart with
/// [`Scene::into_parts`] and build it again.
#[derive(Clone, Debug)]
pub struct Scene {
    meshes: Vec<Mesh>,
    instances: Vec<Instance>,
    cameras: Vec<SceneCamera>,
    /// Per glTF node, its name (empty where the scene was built without names).
    node_names: Vec<Option<String>>,
    /// Per entry of `instances`, the first triangle id it draws, and the total at the end:
    /// `triangle_source` searches it.
    first_triangle: Vec<u64>,
    /// The file the scene was loaded from, for error messages.
    source: Option<std::path::PathBuf>,
}

/// The empty scene. Written out because a derived one would leave `first_triangle` without
/// its closing total (every scene has one entry more than it has instances).
impl Default for Scene {
    fn default() -> Scene {
        Scene {
            meshes: Vec::new(),
            instances: Vec::new(),
            cameras: Vec::new(),
            node_names: Vec::new(),
            first_triangle: vec![0],
            source: None,
        }
    }
}

/// The flattened, world-space triangle list that acceleration and the GPU consume.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Geometry {
    /// World-space positions, transformed in f64 and rounded once to f32.
    pub positions: Vec<Vec3>,
    /// Index triples into `positions`. Triangle id `i` is `triangles[i]`.
    pub triangles: Vec<[u32; 3]>,
    /// Per triangle: true where its instance mirrors (see [`Instance::mirrored`]).
    pub mirrored: Vec<bool>,
}

impl Geometry {
    /// A geometry from world-space data, none of it mirrored (for tests and generated scenes).
    pub fn new(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Self {
        let mirrored = vec![false; triangles.len()];
        Geometry {
            positions,
            triangles,
            mirrored,
        }
    }
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }
    /// Whether triangle `id` is mirrored: `mirrored[id]`, false where a hand-built geometry's
    /// `mirrored` is shorter than its triangle list.
    pub fn is_mirrored(&self, id: usize) -> bool {
        self.mirrored.get(id).copied().unwrap_or(false)
    }
    /// The three vertices of triangle `id`, in index order (A, B, C).
    pub fn triangle(&self, id: usize) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[id];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }
    pub fn bounds(&self) -> Bounds {
        let mut b = Bounds::EMPTY;
        for p in &self.positions {
            b.grow(p.as_dvec3());
        }
        b
    }
}

impl Scene {
    /// A scene from its parts. Fails with [`Error::InvalidArgument`] where an instance's `mesh`
    /// is not an index into `meshes`, or a mesh's triangle indexes past its positions.
    pub fn new(
        meshes: Vec<Mesh>,
        instances: Vec<Instance>,
        cameras: Vec<SceneCamera>,
    ) -> Result<Scene> {
        if let Some((k, i)) = (instances.iter().enumerate()).find(|(_, i)| i.mesh >= meshes.len()) {
            return Err(Error::InvalidArgument(format!(
                "instance {k} (node {}) draws mesh {}, but the scene has {} meshes",
                i.node,
                i.mesh,
                meshes.len()
            )));
        }
        for (k, w) in instances.windows(2).enumerate() {
            let (a, b) = (&w[0], &w[1]);
            let same = (a.node, a.instance, a.world) == (b.node, b.instance, b.world);
            if !(b.id == a.id && same || b.id == a.id.wrapping_add(1)) {
                return Err(Error::InvalidArgument(format!(
                    "instance {} has id {}, after id {}: ids start at 0 and rise by one, and \
                     entries that share an id share node, EXT instance and transform",
                    k + 1,
                    b.id,
                    a.id
                )));
            }
        }
        if let Some(i) = instances.first().filter(|i| i.id != 0) {
            return Err(Error::InvalidArgument(format!(
                "the first instance has id {}, not 0",
                i.id
            )));
        }
        for (k, m) in meshes.iter().enumerate() {
            let n = m.positions.len();
            if let Some(t) = m
                .triangles
                .iter()
                .find(|t| t.iter().any(|&i| i as usize >= n))
            {
                return Err(Error::InvalidArgument(format!(
                    "mesh {k} has triangle {t:?}, but only {n} positions"
                )));
            }
        }
        let mut first_triangle = Vec::with_capacity(instances.len() + 1);
        let mut total = 0u64;
        for i in &instances {
            first_triangle.push(total);
            total += meshes[i.mesh].triangles.len() as u64;
        }
        first_triangle.push(total);
        Ok(Scene {
            meshes,
            instances,
            cameras,
            node_names: Vec::new(),
            first_triangle,
            source: None,
        })
    }
    /// The scene with the glTF nodes' names (indexed by node), for the outputs' instance map.
    pub fn with_node_names(mut self, names: Vec<Option<String>>) -> Scene {
        self.node_names = names;
        self
    }
    /// The scene with the file it came from (the loader sets it), named in errors.
    pub fn with_source(mut self, path: impl Into<std::path::PathBuf>) -> Scene {
        self.source = Some(path.into());
        self
    }
    /// The file the scene was loaded from, where known.
    pub fn source(&self) -> Option<&std::path::Path> {
        self.source.as_deref()
    }
    /// Node `node`'s name, where the file gives one.
    pub fn node_name(&self, node: usize) -> Option<&str> {
        self.node_names.get(node).and_then(|n| n.as_deref())
    }
    /// Instances (placements of a glTF mesh by a node or an EXT_mesh_gpu_instancing instance
    /// that draw triangles): one more than the last [`Instance::id`].
    pub fn instance_count(&self) -> usize {
        self.instances.last().map_or(0, |i| i.id as usize + 1)
    }
    /// Each instance id's entries of [`Scene::instances`]: consecutive ranges, in id order.
    pub fn instance_ranges(&self) -> Vec<std::ops::Range<usize>> {
        let mut out: Vec<std::ops::Range<usize>> = Vec::with_capacity(self.instance_count());
        for (k, i) in self.instances.iter().enumerate() {
            match out.get_mut(i.id as usize) {
                Some(r) => r.end = k + 1,
                None => out.push(k..k + 1),
            }
        }
        out
    }
    /// The first triangle id that entry `k` of [`Scene::instances`] draws (`k` may be the
    /// length: the total).
    pub fn first_triangle(&self, k: usize) -> u64 {
        self.first_triangle[k]
    }
    /// The parts [`Scene::new`] took, to edit and build again.
    pub fn into_parts(self) -> (Vec<Mesh>, Vec<Instance>, Vec<SceneCamera>) {
        (self.meshes, self.instances, self.cameras)
    }
    /// The decoded primitives, each once however many instances draw it.
    pub fn meshes(&self) -> &[Mesh] {
        &self.meshes
    }
    /// One placement of a mesh per drawing node (and EXT_mesh_gpu_instancing instance), in
    /// triangle-id order.
    pub fn instances(&self) -> &[Instance] {
        &self.instances
    }
    /// The cameras the scene's nodes place.
    pub fn cameras(&self) -> &[SceneCamera] {
        &self.cameras
    }

    /// Each instance with its mesh, in instance order ([`Scene::new`] checked every index).
    fn placed(&self) -> impl Iterator<Item = (&Instance, &Mesh)> {
        self.instances.iter().map(|i| (i, &self.meshes[i.mesh]))
    }
    /// Triangles drawn, counting each instance.
    pub fn triangle_count(&self) -> usize {
        self.placed().map(|(_, m)| m.triangles.len()).sum()
    }
    /// Vertices held, counting each instance (as the flattened geometry does).
    pub fn vertex_count(&self) -> usize {
        self.placed().map(|(_, m)| m.positions.len()).sum()
    }
    /// World-space bounds of what is drawn.
    pub fn bounds(&self) -> Bounds {
        let mut b = Bounds::EMPTY;
        for (inst, mesh) in self.placed() {
            for p in &mesh.positions {
                b.grow(inst.world.transform_point3(p.as_dvec3()));
            }
        }
        b
    }

    /// [`Scene::geometry`] where it holds at most `max_triangles` triangles and `max_vertices`
    /// vertices (the [`Limits`](crate::Limits) figures): else [`Error::LimitExceeded`], before
    /// anything is allocated, naming the scene's file ([`Scene::source`]), the counts and the
    /// two-level alternative.
    pub fn geometry_within(&self, max_triangles: u64, max_vertices: u64) -> Result<Geometry> {
        let path = self
            .source
            .as_deref()
            .unwrap_or(std::path::Path::new("scene"));
        let (t, v) = (self.triangle_count() as u64, self.vertex_count() as u64);
        let n = self.instance_count();
        for (what, value, limit) in [
            ("triangles", t, max_triangles),
            ("vertices", v, max_vertices),
        ] {
            if value > limit {
                return Err(Error::LimitExceeded {
                    path: path.to_path_buf(),
                    what: format!(
                        "the flattened form's {what} (counting each of {n} instances; two-level \
                         acceleration, --accel two-level, holds each mesh once)"
                    ),
                    value,
                    limit,
                });
            }
        }
        Ok(self.geometry())
    }

    /// Flattens the instances into one world-space triangle list.
    pub fn geometry(&self) -> Geometry {
        let mut g = Geometry {
            positions: Vec::with_capacity(self.vertex_count()),
            triangles: Vec::with_capacity(self.triangle_count()),
            mirrored: Vec::with_capacity(self.triangle_count()),
        };
        for (inst, mesh) in self.placed() {
            let base = g.positions.len() as u32;
            g.positions.extend(
                mesh.positions
                    .iter()
                    .map(|p| inst.world.transform_point3(p.as_dvec3()).as_vec3()),
            );
            g.triangles
                .extend(mesh.triangles.iter().map(|t| t.map(|i| i + base)));
            g.mirrored
                .extend(std::iter::repeat_n(inst.mirrored(), mesh.triangles.len()));
        }
        g
    }

    /// Maps a triangle id of [`Scene::geometry`] back to the glTF node, its instance (where it
    /// uses EXT_mesh_gpu_instancing), mesh, primitive and the primitive's own triangle index. `None` for `u32::MAX` (a miss) or an id out of range.
    /// A binary search over the instances' first triangle ids: O(log instances).
    pub fn triangle_source(&self, id: u32) -> Option<TriangleSource> {
        let id = id as u64;
        if id >= *self.first_triangle.last()? {
            return None;
        }
        // The last entry whose first triangle is <= id (entries drawing no triangle share a
        // first id with the next one, so take the last of equals).
        let k = self.first_triangle.partition_point(|&f| f <= id) - 1;
        let inst = &self.instances[k];
        let mesh = &self.meshes[inst.mesh];
        Some(TriangleSource {
            node: inst.node,
            instance: inst.instance,
            mesh: mesh.gltf_mesh,
            primitive: mesh.primitive,
            triangle: (id - self.first_triangle[k]) as u32,
            instance_id: inst.id,
        })
    }

    /// Finds a camera by index (as text: "0", "1", ...) or by name.
    pub fn find_camera(&self, key: &str) -> Option<&SceneCamera> {
        if let Ok(i) = key.parse::<usize>() {
            if let Some(c) = self.cameras.get(i) {
                return Some(c);
            }
        }
        self.cameras.iter().find(|c| c.name.as_deref() == Some(key))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scene_with_a_bad_reference_cannot_be_built() {
        let mesh = || Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            triangles: vec![[0, 1, 2]],
            ..Mesh::default()
        };
        let at = |node, mesh| Instance {
            id: node as u32,
            node,
            instance: None,
            mesh,
            world: DMat4::IDENTITY,
        };
        // An instance of a mesh that does not exist (the methods indexed `meshes[i.mesh]`).
        let err = Scene::new(vec![mesh()], vec![at(0, 7), at(1, 0)], Vec::new()).unwrap_err();
        assert!(err.to_string().contains("draws mesh 7"), "{err}");
        // A mesh whose triangle indexes past its positions.
        let mut bad = mesh();
        bad.triangles.push([0, 1, 3]);
        let err = Scene::new(vec![bad], vec![at(0, 0)], Vec::new()).unwrap_err();
        assert!(err.to_string().contains("only 3 positions"), "{err}");
        // A good one, and its parts round-trip.
        let scene = Scene::new(vec![mesh()], vec![at(0, 0), at(1, 0)], Vec::new()).unwrap();
        assert_eq!((scene.triangle_count(), scene.vertex_count()), (2, 6));
        assert_eq!(scene.triangle_source(1).map(|s| s.node), Some(1));
        let (m, i, c) = scene.into_parts();
        assert!(Scene::new(m, i, c).is_ok());
    }
}
