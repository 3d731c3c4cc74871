//! The loader reads what geometry needs and ignores the rest: errors in materials, textures,
//! animations, skins and unplaced cameras refuse nothing; required extensions that leave
//! geometry alone are accepted, those that change it (and unknown ones) are refused; errors in
//! what is read still refuse, naming where; accessors without a buffer view read as zeros with
//! sparse substitution.

use crate::common;

use std::path::Path;

use common::hostile::{bytes, data_uri, f32_bytes, triangle};
use glam::Vec3;
use serde_json::{json, Value};
use tuvcast::{Error, LoadOptions, Scene};

fn load(doc: &Value) -> tuvcast::Result<Scene> {
    load_bytes(&bytes(doc))
}

fn load_bytes(b: &[u8]) -> tuvcast::Result<Scene> {
    tuvcast::load_slice(b, None, Path::new("t.gltf"), &LoadOptions::default())
}

#[test]
fn errors_in_parts_that_are_not_read_refuse_nothing() {
    let mut d = triangle();
    // Each of these breaks the `gltf` crate's schema or validator.
    d["textures"] = json!([{ "sampler": 7 }]);
    d["images"] = json!([{ "uri": 5 }]);
    d["samplers"] = json!([{ "magFilter": 1 }]);
    d["materials"] = json!([{ "pbrMetallicRoughness": ["not an object"],
        "extensions": { "KHR_texture_transform": "not an object" } }]);
    d["animations"] = json!([{ "channels": [{ "sampler": 0, "target": { "path": "pointer" } }],
        "samplers": [{ "input": 99, "output": 98 }] }]);
    d["skins"] = json!([{ "joints": [42] }]);
    d["cameras"] = json!([{ "type": "fisheye" }]);
    d["meshes"][0]["primitives"][0]["material"] = json!(3);
    d["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = json!(17);
    d["meshes"][0]["primitives"][0]["targets"] = json!([{ "POSITION": 12 }]);
    d["nodes"][0]["skin"] = json!(0);
    d["extensions"] = json!({ "KHR_lights_punctual": { "lights": "none" } });
    // An accessor no primitive reads, broken for the crate's validator.
    d["accessors"].as_array_mut().unwrap().push(
        json!({ "bufferView": 0, "componentType": 5126, "count": 1, "type": "VEC3",
            "min": [0, 0] }),
    );
    assert_eq!(load(&d).unwrap().triangle_count(), 1);
}

#[test]
fn errors_in_what_is_read_still_refuse_naming_where() {
    let mut d = triangle();
    d["nodes"][0]["mesh"] = json!(4);
    let m = load(&d).unwrap_err().to_string();
    assert!(m.contains("nodes[0].mesh: Index out of bounds"), "{m}");

    let mut d = triangle();
    d["accessors"][0]["type"] = json!("VEC2");
    let m = load(&d).unwrap_err().to_string();
    assert!(
        m.contains("accessor 0 (POSITION): type must be VEC3"),
        "{m}"
    );

    let mut d = triangle();
    d["bufferViews"][0]["byteStride"] = json!(2);
    let m = load(&d).unwrap_err().to_string();
    assert!(m.contains("bufferViews[0].byteStride"), "{m}");

    // A camera a node places is read.
    let mut d = triangle();
    d["cameras"] = json!([{ "type": "perspective", "perspective": { "yfov": -1.0, "znear": 1 } }]);
    d["nodes"][0]["camera"] = json!(0);
    assert!(load(&d).is_err());
}

#[test]
fn required_extensions_are_refused_only_where_they_change_geometry() {
    let with = |ext: &str| {
        let mut d = triangle();
        d["extensionsUsed"] = json!([ext]);
        d["extensionsRequired"] = json!([ext]);
        load(&d)
    };
    for ok in [
        "KHR_materials_unlit",
        "KHR_texture_transform",
        "KHR_materials_iridescence",
        "KHR_materials_pbrSpecularGlossiness",
        "KHR_mesh_quantization",
    ] {
        assert_eq!(with(ok).unwrap().triangle_count(), 1, "{ok}");
    }
    for refused in [
        "KHR_draco_mesh_compression",
        "EXT_meshopt_compression",
        "ACME_unknown",
    ] {
        match with(refused) {
            Err(Error::UnsupportedExtension { extension, .. }) => assert_eq!(extension, refused),
            other => panic!("{refused}: {other:?}"),
        }
    }
}

#[test]
fn an_accessor_without_a_buffer_view_is_zeros_with_sparse_substitution() {
    let mut d = triangle();
    // Vertices 1 and 2 substituted from buffer 1: indices (u8) 1, 2, then two positions.
    let mut sparse = vec![1u8, 2, 0, 0];
    sparse.extend(f32_bytes(&[[3.0, 0.0, 0.0], [0.0, 5.0, 0.0]]));
    d["buffers"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "byteLength": sparse.len(), "uri": data_uri(&sparse) }));
    let views = d["bufferViews"].as_array_mut().unwrap();
    views.push(json!({ "buffer": 1, "byteOffset": 0, "byteLength": 2 }));
    views.push(json!({ "buffer": 1, "byteOffset": 4, "byteLength": 24 }));
    d["accessors"][0] = json!({ "componentType": 5126, "count": 3, "type": "VEC3",
        "sparse": { "count": 2, "indices": { "bufferView": 1, "componentType": 5121 },
                    "values": { "bufferView": 2 } } });
    let g = load(&d).unwrap().geometry();
    assert_eq!(
        g.positions,
        vec![
            Vec3::ZERO,
            Vec3::new(3.0, 0.0, 0.0),
            Vec3::new(0.0, 5.0, 0.0)
        ]
    );
    // Without sparse too: all zeros (a degenerate triangle, but one the file draws).
    d["accessors"][0].as_object_mut().unwrap().remove("sparse");
    let g = load(&d).unwrap().geometry();
    assert_eq!(g.positions, vec![Vec3::ZERO; 3]);
}

#[test]
fn integers_written_as_floats_are_integers() {
    let mut d = triangle();
    d["scene"] = json!(0.0);
    d["accessors"][0]["count"] = json!(3.0);
    d["accessors"][0]["componentType"] = json!(5.126e3);
    assert_eq!(load(&d).unwrap().triangle_count(), 1);
    d["accessors"][0]["count"] = json!(2.5);
    assert!(load(&d).is_err());
}

#[test]
fn a_min_version_above_2_0_is_refused() {
    let mut d = triangle();
    d["asset"]["minVersion"] = json!("2.0");
    assert!(load(&d).is_ok());
    d["asset"]["minVersion"] = json!("2.1");
    let m = load(&d).unwrap_err().to_string();
    assert!(m.contains("minVersion"), "{m}");
}

#[test]
fn primitive_restart_indices_are_refused() {
    let mut d = triangle();
    let idx = [0u16, 1, 0xffff];
    let b: Vec<u8> = idx.iter().flat_map(|i| i.to_le_bytes()).collect();
    d["buffers"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "byteLength": b.len(), "uri": data_uri(&b) }));
    d["bufferViews"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "buffer": 1, "byteLength": b.len() }));
    d["accessors"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR" }));
    d["meshes"][0]["primitives"][0]["indices"] = json!(1);
    // Points too: the indices are checked before the primitive is passed over.
    for mode in [4, 0] {
        d["meshes"][0]["primitives"][0]["mode"] = json!(mode);
        let m = load(&d).unwrap_err().to_string();
        assert!(m.contains("primitive-restart"), "mode {mode}: {m}");
    }
}

#[test]
fn bytes_after_a_glb_container_are_ignored() {
    let json = bytes(&triangle());
    let mut chunk = json.clone();
    chunk.resize(json.len().div_ceil(4) * 4, b' ');
    let total = 12 + 8 + chunk.len();
    let mut glb = b"glTF".to_vec();
    glb.extend(2u32.to_le_bytes());
    glb.extend((total as u32).to_le_bytes());
    glb.extend((chunk.len() as u32).to_le_bytes());
    glb.extend(b"JSON");
    glb.extend(&chunk);
    assert_eq!(load_bytes(&glb).unwrap().triangle_count(), 1);
    glb.push(0);
    assert_eq!(load_bytes(&glb).unwrap().triangle_count(), 1);
}
