//! EXT_mesh_gpu_instancing on hand-built documents: each instance's T·R·S applies in the
//! node's local space, under the node's world transform; ids map back to their instance;
//! mirrored instances are flagged; the attribute accessors are checked (counts, types, limits).
//! The expected positions are worked out by hand in the comments, not computed by the loader's
//! code.

use crate::common;

use std::path::Path;

use common::gltf_count;
use common::hostile::{bytes, data_uri, f32_bytes, triangle};
use glam::Vec3;
use serde_json::{json, Value};
use tuvcast::{Error, Limits, LoadOptions, Scene};

fn load(doc: &Value, limits: Limits) -> tuvcast::Result<Scene> {
    let opts = LoadOptions::default().with_scene(None).with_limits(limits);
    tuvcast::load_slice(&bytes(doc), None, Path::new("instanced.gltf"), &opts)
}

/// The unit triangle (0,0,0), (1,0,0), (0,1,0), drawn by node 1 (translation (0,0,0), scale 2)
/// under node 0 (translation (10,0,0)), three times:
/// - TRANSLATION (k, 0, 0) for instance k;
/// - ROTATION 90° about +Z for all, as normalised shorts (23170, 23170 ≈ 0.7071 each);
/// - SCALE (1,1,1), (1,1,1), (−1,1,1): the last instance mirrors.
fn instanced() -> Value {
    let mut d = triangle();
    let t = f32_bytes(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]);
    let r: Vec<u8> = [[0i16, 0, 23170, 23170]; 3]
        .iter()
        .flatten()
        .flat_map(|c| c.to_le_bytes())
        .collect();
    let s = f32_bytes(&[[1.0, 1.0, 1.0], [1.0, 1.0, 1.0], [-1.0, 1.0, 1.0]]);
    let mut bin = t.clone();
    bin.extend(&r);
    bin.extend(&s);
    d["buffers"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "byteLength": bin.len(), "uri": data_uri(&bin) }));
    let views = d["bufferViews"].as_array_mut().unwrap();
    views.push(json!({ "buffer": 1, "byteOffset": 0, "byteLength": t.len() }));
    views.push(json!({ "buffer": 1, "byteOffset": t.len(), "byteLength": r.len() }));
    views.push(json!({ "buffer": 1, "byteOffset": t.len() + r.len(), "byteLength": s.len() }));
    let accs = d["accessors"].as_array_mut().unwrap();
    accs.push(json!({ "bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3" }));
    accs.push(json!({ "bufferView": 2, "componentType": 5122, "normalized": true, "count": 3, "type": "VEC4" }));
    accs.push(json!({ "bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC3" }));
    d["extensionsUsed"] = json!(["EXT_mesh_gpu_instancing"]);
    d["extensionsRequired"] = json!(["EXT_mesh_gpu_instancing"]);
    d["nodes"] = json!([
        { "translation": [10.0, 0.0, 0.0], "children": [1] },
        { "mesh": 0, "scale": [2.0, 2.0, 2.0], "extensions": { "EXT_mesh_gpu_instancing": {
            "attributes": { "TRANSLATION": 1, "ROTATION": 2, "SCALE": 3 } } } },
    ]);
    d
}

fn near(a: Vec3, b: [f32; 3]) -> bool {
    (a - Vec3::from(b)).abs().max_element() < 1e-4
}

#[test]
fn each_instance_is_placed_in_the_nodes_local_space() {
    let scene = load(&instanced(), Limits::default()).unwrap();
    assert_eq!(scene.triangle_count(), 3);
    let g = scene.geometry();
    // Vertex (1,0,0): S, then R (→ (0,1,0) for S = 1, (0,−1,0) for S = (−1,1,1)), then T,
    // then the node's scale 2, then the parent's +10 in x.
    let expected = [[10.0, 2.0, 0.0], [12.0, 2.0, 0.0], [14.0, -2.0, 0.0]];
    for (k, want) in expected.iter().enumerate() {
        let [_, b, _] = g.triangle(k);
        assert!(
            near(b, *want),
            "instance {k}: vertex B at {b}, expected {want:?}"
        );
    }
    // Vertex (0,0,0) lands at the instance's translation, scaled by the node.
    for k in 0..3 {
        let [a, _, _] = g.triangle(k);
        assert!(
            near(a, [10.0 + 2.0 * k as f32, 0.0, 0.0]),
            "instance {k}: {a}"
        );
    }
    assert_eq!(g.mirrored, vec![false, false, true]);
}

#[test]
fn ids_map_back_to_node_and_instance() {
    let scene = load(&instanced(), Limits::default()).unwrap();
    for k in 0..3u32 {
        let src = scene.triangle_source(k).unwrap();
        assert_eq!((src.node, src.instance), (1, Some(k as usize)));
        assert_eq!((src.mesh, src.primitive, src.triangle), (0, 0, 0));
        // One instance id per EXT_mesh_gpu_instancing instance, in the extension's order.
        assert_eq!(src.instance_id, k);
    }
    assert_eq!(scene.instance_count(), 3);
    assert!(scene.triangle_source(3).is_none());
    let plain = load(&triangle(), Limits::default()).unwrap();
    assert_eq!(plain.triangle_source(0).unwrap().instance, None);
    // A plain node's source leaves out the `instance` key (it has no EXT instance) but always
    // carries its instance id.
    let text = serde_json::to_value(plain.triangle_source(0).unwrap()).unwrap();
    assert!(text.get("instance").is_none(), "{text}");
    assert_eq!(text["instance_id"], json!(0), "{text}");
    let text = serde_json::to_value(scene.triangle_source(2).unwrap()).unwrap();
    assert_eq!(
        (&text["instance"], &text["instance_id"]),
        (&json!(2), &json!(2)),
        "{text}"
    );
}

#[test]
fn the_independent_counter_counts_instances() {
    let d = instanced();
    let count = gltf_count::count_json(&d, None).unwrap();
    assert_eq!(count.triangles, 3);
    assert_eq!(count.instances, 3);
}

#[test]
fn attributes_of_different_counts_are_refused() {
    let mut d = instanced();
    d["accessors"][3]["count"] = json!(2);
    let e = load(&d, Limits::default()).unwrap_err();
    let m = e.to_string();
    assert!(matches!(e, Error::BadScene { .. }), "{m}");
    assert!(
        m.contains("node 1: EXT_mesh_gpu_instancing") && m.contains("SCALE"),
        "{m}"
    );
}

#[test]
fn component_types_the_extension_does_not_allow_are_refused() {
    // ROTATION as unsigned bytes, and as non-normalised shorts.
    for (ct, normalized) in [(5121, true), (5122, false)] {
        let mut d = instanced();
        d["accessors"][2]["componentType"] = json!(ct);
        d["accessors"][2]["normalized"] = json!(normalized);
        let m = load(&d, Limits::default()).unwrap_err().to_string();
        assert!(m.contains("not allowed for ROTATION"), "{ct}: {m}");
    }
    let mut d = instanced();
    d["accessors"][1]["type"] = json!("VEC4");
    let m = load(&d, Limits::default()).unwrap_err().to_string();
    assert!(m.contains("TRANSLATION") && m.contains("VEC3"), "{m}");
}

#[test]
fn a_bad_attribute_reference_names_its_json_path() {
    let mut d = instanced();
    d["nodes"][1]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"]["SCALE"] = json!("x");
    let m = load(&d, Limits::default()).unwrap_err().to_string();
    assert!(
        m.contains("/nodes/1/extensions/EXT_mesh_gpu_instancing/attributes/SCALE"),
        "{m}"
    );
}

#[test]
fn the_instance_count_is_limited_before_anything_is_read() {
    // An accessor without a buffer view costs the file nothing, whatever its count.
    let mut d = instanced();
    for a in 1..=3 {
        d["accessors"][a]["count"] = json!(1u64 << 40);
        d["accessors"][a]
            .as_object_mut()
            .unwrap()
            .remove("bufferView");
    }
    match load(&d, Limits::default()) {
        Err(Error::LimitExceeded { what, value, .. }) => {
            assert!(what.contains("instance count"), "{what}");
            assert_eq!(value, 1 << 40);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn instances_count_as_node_visits() {
    // 3 instances under a limit of 3 nodes: 2 nodes visited, then 3 instances.
    let limits = Limits::default().with_max_nodes(3);
    match load(&instanced(), limits) {
        Err(Error::LimitExceeded { what, value, .. }) => {
            assert!(
                what.contains("counting EXT_mesh_gpu_instancing instances"),
                "{what}"
            );
            assert_eq!(value, 5);
        }
        other => panic!("{other:?}"),
    }
    let limits = Limits::default().with_max_nodes(5);
    assert_eq!(load(&instanced(), limits).unwrap().triangle_count(), 3);
}
