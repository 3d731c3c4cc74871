//! The parts of a document a ray caster never reads, taken out of the loose JSON before it is
//! typed, so that errors in them cannot refuse a file.
//!
//! The `gltf` crate's serde model is stricter than the spec in places a loader of geometry
//! never looks at (a texture without `source`, an animation channel without `node` under
//! KHR_animation_pointer, ...), and one bad material would refuse the whole file. Removed here:
//! materials, textures, images, samplers, animations, skins and the root's extensions (lights,
//! variants); on nodes their skin, morph weights and extensions (EXT_mesh_gpu_instancing is
//! read before, see [`instancing`](super::instancing)); on meshes their weights and
//! extensions; on primitives every attribute but POSITION, their material, morph targets and
//! extensions. Cameras no node places are replaced by a neutral one, so that indices stay put.
//! What is left is what the load reads, and errors there still refuse the file.

use serde_json::{json, Map, Value};

/// Removes what the load never reads (see the module docs).
pub(super) fn prune(doc: &mut Value) {
    let Some(root) = doc.as_object_mut() else {
        return;
    };
    for key in [
        "materials",
        "textures",
        "images",
        "samplers",
        "animations",
        "skins",
        "extensions",
    ] {
        root.remove(key);
    }
    let placed: Vec<u64> = array_mut(root, "nodes")
        .iter_mut()
        .filter_map(Value::as_object_mut)
        .filter_map(|node| {
            for key in ["skin", "weights", "extensions"] {
                node.remove(key);
            }
            node.get("camera").and_then(Value::as_u64)
        })
        .collect();
    for mesh in array_mut(root, "meshes")
        .iter_mut()
        .filter_map(Value::as_object_mut)
    {
        mesh.remove("weights");
        mesh.remove("extensions");
        for prim in array_mut(mesh, "primitives")
            .iter_mut()
            .filter_map(Value::as_object_mut)
        {
            for key in ["material", "targets", "extensions"] {
                prim.remove(key);
            }
            if let Some(attrs) = prim.get_mut("attributes").and_then(Value::as_object_mut) {
                attrs.retain(|k, _| k == "POSITION");
            }
        }
    }
    for (ci, cam) in array_mut(root, "cameras").iter_mut().enumerate() {
        if !placed.contains(&(ci as u64)) {
            *cam = json!({ "type": "perspective", "perspective": { "yfov": 1.0, "znear": 1.0 } });
        }
    }
}

/// `map[key]` as a mutable array; an empty one where it is absent or not an array.
fn array_mut<'m>(map: &'m mut Map<String, Value>, key: &str) -> &'m mut [Value] {
    match map.get_mut(key) {
        Some(Value::Array(items)) => items,
        _ => &mut [],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn what_is_read_stays_and_the_rest_goes() {
        let mut doc = json!({
            "asset": { "version": "2.0" },
            "textures": [{}],
            "nodes": [{ "mesh": 0, "skin": 0, "camera": 1 }],
            "cameras": [{ "type": "bogus" }, { "type": "orthographic" }],
            "meshes": [{ "primitives": [{
                "attributes": { "POSITION": 0, "NORMAL": 1 }, "indices": 2, "material": 0
            }] }],
        });
        prune(&mut doc);
        assert!(doc.get("textures").is_none());
        assert_eq!(doc["nodes"][0], json!({ "mesh": 0, "camera": 1 }));
        assert_eq!(doc["cameras"][0]["type"], "perspective");
        assert_eq!(doc["cameras"][1], json!({ "type": "orthographic" }));
        assert_eq!(
            doc["meshes"][0]["primitives"][0],
            json!({ "attributes": { "POSITION": 0 }, "indices": 2 })
        );
    }
}
