//! What each instance id names in the glTF file: the `instances` array of `render.json`.

use crate::scene::Scene;

/// One instance id's placement: the node that draws a glTF mesh, and which of the node's
/// EXT_mesh_gpu_instancing instances it is. Serialises with `null` for the absent options, so
/// every entry of the JSON array has the same keys.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct InstanceEntry {
    /// Index of the glTF node.
    pub node: usize,
    /// The node's name, where the file gives one.
    pub node_name: Option<String>,
    /// The node's EXT_mesh_gpu_instancing instance (an index into its attribute accessors);
    /// `None` for a node without the extension.
    pub ext_instance: Option<usize>,
    /// Index of the glTF mesh the node draws.
    pub gltf_mesh: usize,
}

/// Entry `i` describes instance id `i`, for every id of the scene
/// ([`Scene::instance_count`] entries).
pub fn instance_map(scene: &Scene) -> Vec<InstanceEntry> {
    scene
        .instance_ranges()
        .into_iter()
        .map(|r| {
            // The entries of one id share node, EXT instance and transform (Scene::new checks
            // it), and a node draws one glTF mesh, so the first entry speaks for all.
            let i = &scene.instances()[r.start];
            InstanceEntry {
                node: i.node,
                node_name: scene.node_name(i.node).map(str::to_string),
                ext_instance: i.instance,
                gltf_mesh: scene.meshes()[i.mesh].gltf_mesh,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Instance, Mesh};
    use glam::{DMat4, Vec3};

    #[test]
    fn each_id_names_its_node_ext_instance_and_mesh() {
        let mesh = |gltf_mesh, primitive| Mesh {
            gltf_mesh,
            primitive,
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            triangles: vec![[0, 1, 2]],
        };
        let at = |id, node, instance, mesh| Instance {
            id,
            node,
            instance,
            mesh,
            world: DMat4::IDENTITY,
        };
        // Node 0 (named) draws glTF mesh 2's two primitives: one id over two entries. Node 3
        // (unnamed) has two EXT instances of glTF mesh 7.
        let scene = Scene::new(
            vec![mesh(2, 0), mesh(2, 1), mesh(7, 0)],
            vec![
                at(0, 0, None, 0),
                at(0, 0, None, 1),
                at(1, 3, Some(0), 2),
                at(2, 3, Some(1), 2),
            ],
            Vec::new(),
        )
        .unwrap()
        .with_node_names(vec![Some("body".into()), None, None, None]);
        let map = instance_map(&scene);
        assert_eq!(map.len(), scene.instance_count());
        let entry = |node, name: Option<&str>, ext, gltf_mesh| InstanceEntry {
            node,
            node_name: name.map(str::to_string),
            ext_instance: ext,
            gltf_mesh,
        };
        assert_eq!(
            map,
            vec![
                entry(0, Some("body"), None, 2),
                entry(3, None, Some(0), 7),
                entry(3, None, Some(1), 7),
            ]
        );
        let json = serde_json::to_value(&map[1]).unwrap();
        assert_eq!(
            json,
            serde_json::json!({"node": 3, "node_name": null, "ext_instance": 0, "gltf_mesh": 7})
        );
    }
}
