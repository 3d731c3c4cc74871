//! Hostile and broken glTF input: declared sizes far beyond the data, node graphs that explode,
//! URIs that try to leave the model's folder, non-finite numbers. Every case must fail with a
//! clear error, before allocating anything large, and never panic.

use crate::common;

use std::path::{Path, PathBuf};

use common::hostile::{bytes, data_uri, f32_bytes, triangle, triangle_bin, triangle_external};
use serde_json::{json, Value};
use tuvcast::{Error, Limits, LoadOptions, Scene};

/// An accessor without a bufferView: all zeros, except one sparse substitution (the validator
/// wants a sparse field where there is no view). Its `count` costs the file nothing.
fn zeros(count: u64, component_type: u32, ty: &str) -> Value {
    json!({
        "componentType": component_type, "count": count, "type": ty,
        "sparse": { "count": 1, "indices": { "bufferView": 0, "componentType": 5121 }, "values": { "bufferView": 0 } },
    })
}

fn load_doc(doc: &Value, limits: Limits) -> tuvcast::Result<Scene> {
    let opts = LoadOptions::default().with_scene(None).with_limits(limits);
    tuvcast::load_slice(&bytes(doc), None, Path::new("hostile.gltf"), &opts)
}

/// What a refusal may hold at its peak, per byte of the document's text: its parse (the loader
/// measured up to ~250 bytes per JSON token, a token being 2+ bytes; `src/gltf/limits.rs`),
/// with room to spare, plus a fixed 16 MiB for the rest. Nothing sized by the counts the
/// documents declare (up to billions of elements) fits in that.
const REFUSAL_PEAK_PER_TEXT_BYTE: usize = 128;
const REFUSAL_PEAK_FIXED: usize = 16 << 20;

/// Loads and expects `LimitExceeded` whose `what` contains `what`; also checks that the refusal
/// came first: at its peak the load held no more than the document's parse needs
/// ([`REFUSAL_PEAK_PER_TEXT_BYTE`]), so nothing that the declared counts size was allocated or
/// decoded before the check.
fn expect_limit(doc: &Value, limits: Limits, what: &str) -> (u64, u64) {
    expect_limit_holding(doc, limits, what, 0)
}

/// [`expect_limit`] for a limit that is reached by doing bounded work first (node visits: the
/// walk keeps a record per visit until `max_nodes` is passed), which may hold `extra` bytes.
fn expect_limit_holding(doc: &Value, limits: Limits, what: &str, extra: usize) -> (u64, u64) {
    let text = bytes(doc).len();
    let allowed = REFUSAL_PEAK_PER_TEXT_BYTE * text + REFUSAL_PEAK_FIXED + extra;
    let (r, peak) = crate::alloc_peak::peak_during(|| load_doc(doc, limits));
    match r {
        Err(Error::LimitExceeded {
            what: w,
            value,
            limit,
            ..
        }) => {
            assert!(w.contains(what), "limit {w:?} does not mention {what:?}");
            assert!(
                peak <= allowed,
                "refusing {what} held {peak} bytes at its peak ({text} bytes of JSON, \
                 {allowed} allowed): something was allocated first"
            );
            let msg = Error::LimitExceeded {
                path: "hostile.gltf".into(),
                what: w,
                value,
                limit,
            }
            .to_string();
            assert!(msg.contains("above the limit of"), "{msg}");
            (value, limit)
        }
        Err(e) => panic!("expected LimitExceeded ({what}), got {e}"),
        Ok(s) => panic!(
            "expected LimitExceeded ({what}), loaded {} triangles",
            s.triangle_count()
        ),
    }
}

#[test]
fn the_base_document_loads() {
    let s = load_doc(&triangle(), Limits::default()).unwrap();
    assert_eq!(s.triangle_count(), 1);
}

#[test]
fn accessor_count_of_2_pow_32_without_a_buffer_view_is_refused() {
    // No bufferView: the accessor is all zeros, so its count costs the file nothing.
    let mut d = triangle();
    d["accessors"][0] = zeros(1 << 32, 5126, "VEC3");
    let (value, limit) = expect_limit(&d, Limits::default(), "vertex count");
    assert_eq!(value, 1 << 32);
    assert_eq!(limit, Limits::default().max_vertices);
}

#[test]
fn accessor_count_beyond_the_view_is_refused_before_reading() {
    let mut d = triangle();
    d["accessors"][0]["count"] = json!(1u64 << 40);
    expect_limit(&d, Limits::default(), "vertex count");
    // Within the vertex limit but beyond the 36-byte view: an out-of-bounds error.
    d["accessors"][0]["count"] = json!(1_000_000);
    let e = load_doc(&d, Limits::default()).unwrap_err();
    assert!(
        matches!(e, Error::BadScene { .. }) && e.to_string().contains("out of bounds"),
        "{e}"
    );
}

#[test]
fn huge_index_count_is_refused_from_the_counts_before_decoding() {
    // 3 vertices, but an index accessor (all zeros, no view) of 3 × 10^8 entries: 10^8
    // triangles, refused from the count alone rather than after decoding 1.2 GB of indices.
    let mut d = triangle();
    d["accessors"]
        .as_array_mut()
        .unwrap()
        .push(zeros(300_000_000, 5125, "SCALAR"));
    d["meshes"][0]["primitives"][0]["indices"] = json!(1);
    let limits = Limits::default().with_max_vertices(400_000_000);
    let (value, limit) = expect_limit(&d, limits, "triangle count with meshes[0].primitives[0]");
    assert_eq!((value, limit), (100_000_000, 50_000_000));
}

#[test]
fn buffer_byte_length_of_terabytes_is_refused() {
    let mut d = triangle();
    d["buffers"][0]["byteLength"] = json!(1u64 << 42);
    d["bufferViews"][0]["byteLength"] = json!(1u64 << 42);
    let (value, _) = expect_limit(&d, Limits::default(), "buffer 0 byteLength");
    assert_eq!(value, 1 << 42);
}

#[test]
fn buffer_bytes_are_summed_over_buffers() {
    // Two buffers of 36 bytes each, against a limit of 50: the second is refused.
    let mut d = triangle();
    let bin = triangle_bin();
    d["buffers"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "byteLength": 36, "uri": data_uri(&bin) }));
    d["bufferViews"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "buffer": 1, "byteLength": 36 }));
    d["accessors"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3" }));
    d["meshes"][0]["primitives"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "attributes": { "POSITION": 1 } }));
    let limits = Limits::default().with_max_buffer_bytes(50);
    let (value, limit) = expect_limit(&d, limits, "buffer 1");
    assert_eq!((value, limit), (72, 50));
    assert_eq!(
        load_doc(&d, Limits::default().with_max_buffer_bytes(72))
            .unwrap()
            .triangle_count(),
        2
    );
}

/// A chain of `levels` nodes where each lists the next one twice: 2^levels paths to the last.
fn doubling_dag(levels: usize, leaf_mesh: bool) -> Value {
    let mut d = triangle();
    let mut nodes: Vec<Value> = (0..levels)
        .map(|i| json!({ "children": [i + 1, i + 1] }))
        .collect();
    nodes.push(if leaf_mesh {
        json!({ "mesh": 0 })
    } else {
        json!({})
    });
    d["nodes"] = Value::Array(nodes);
    d
}

#[test]
fn a_billion_node_visits_through_shared_children_are_refused() {
    // 31 nodes in the file, 2^31 paths: without a visit bound this is a hang (no mesh) or
    // a billion instances (with one).
    for leaf_mesh in [false, true] {
        let d = doubling_dag(30, leaf_mesh);
        // The walk holds a record (under 128 bytes) per visit up to the limit, and no more:
        // without the bound it would hold one per path, 2^31 of them.
        let limits = Limits::default();
        let extra = 128 * limits.max_nodes as usize;
        let (value, limit) = expect_limit_holding(&d, limits, "node visits", extra);
        assert_eq!(value, limit + 1);
    }
}

#[test]
fn node_count_in_the_file_is_limited() {
    let mut d = triangle();
    d["nodes"] = Value::Array((0..101).map(|_| json!({})).collect());
    expect_limit(&d, Limits::default().with_max_nodes(100), "node count");
}

#[test]
fn instanced_vertices_are_limited_before_the_scene_is_flattened() {
    // One primitive with 1M (zero) vertices but a single triangle, placed by 2^5 paths: 32M
    // vertices in `Scene::geometry`, though each instance adds only one triangle. The loader
    // holds each mesh once (two-level acceleration draws it so), so it accepts 1M held
    // vertices under a 4M limit; the flattened form, which copies the mesh per instance, is
    // what the vertex limit refuses, in `Scene::geometry_within`, before it allocates.
    let mut d = doubling_dag(5, true);
    d["accessors"][0] = zeros(1_000_000, 5126, "VEC3");
    d["accessors"]
        .as_array_mut()
        .unwrap()
        .push(zeros(3, 5121, "SCALAR"));
    d["meshes"][0]["primitives"][0]["indices"] = json!(1);
    let limits = Limits::default().with_max_vertices(4_000_000);
    let scene = load_doc(&d, limits).expect("held vertices are within the limit");
    assert_eq!((scene.meshes().len(), scene.instance_count()), (1, 32));
    assert_eq!(scene.vertex_count(), 32_000_000);
    let (r, peak) = crate::alloc_peak::peak_during(|| {
        scene.geometry_within(limits.max_triangles, limits.max_vertices)
    });
    match r {
        Err(e @ Error::LimitExceeded { .. }) => {
            let Error::LimitExceeded {
                path,
                what,
                value,
                limit,
            } = &e
            else {
                unreachable!()
            };
            assert_eq!(path, Path::new("hostile.gltf"), "{e}");
            assert!(what.contains("flattened form's vertices"), "{what}");
            assert!(what.contains("two-level"), "{what}");
            assert_eq!((*value, *limit), (32_000_000, 4_000_000));
            assert!(e.to_string().contains("hostile.gltf"), "{e}");
        }
        other => panic!("expected LimitExceeded for the flattened vertices, got {other:?}"),
    }
    // The flattened form would be 32M × 12 bytes; the refusal allocates (next to) nothing.
    assert!(
        peak <= REFUSAL_PEAK_FIXED,
        "refusing the flattened form held {peak} bytes"
    );
}

#[test]
fn drawn_triangles_are_limited_at_load() {
    // 2^5 paths draw the one-triangle mesh 32 times: held once, drawn 32 times. The drawn
    // count (what the u32 triangle ids count in) is refused at load past its own limit,
    // whatever the held count.
    let d = doubling_dag(5, true);
    let ok = load_doc(&d, Limits::default().with_max_drawn_triangles(32)).unwrap();
    assert_eq!((ok.meshes().len(), ok.triangle_count()), (1, 32));
    let limits = Limits::default().with_max_drawn_triangles(31);
    let (value, limit) = expect_limit(&d, limits, "drawn triangle count (counting instances)");
    assert_eq!((value, limit), (32, 31));
}

#[test]
fn file_size_is_limited() {
    let d = triangle();
    let n = bytes(&d).len() as u64;
    expect_limit(
        &d,
        Limits::default().with_max_file_bytes(n - 1),
        "file size",
    );
}

#[test]
fn deep_hierarchies_are_limited_without_recursion() {
    let mut d = triangle();
    let n = 100_000;
    let mut nodes: Vec<Value> = (0..n - 1).map(|i| json!({ "children": [i + 1] })).collect();
    nodes.push(json!({ "mesh": 0 }));
    d["nodes"] = Value::Array(nodes);
    expect_limit(&d, Limits::default(), "node hierarchy depth");
}

#[test]
fn nan_float_position_is_refused_naming_the_accessor() {
    let mut d = triangle();
    let bin = f32_bytes(&[[0.0, 0.0, 0.0], [1.0, f32::NAN, 0.0], [0.0, 1.0, 0.0]]);
    d["buffers"][0]["uri"] = json!(data_uri(&bin));
    let e = load_doc(&d, Limits::default()).unwrap_err();
    let m = e.to_string();
    assert!(matches!(e, Error::BadScene { .. }), "{m}");
    assert!(
        m.contains("accessor 0 (POSITION)") && m.contains("vertex 1 is not finite"),
        "{m}"
    );
    // The committed broken asset, too.
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/broken/nan_position.gltf");
    let m = tuvcast::load(&p, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(m.contains("(POSITION)") && m.contains("not finite"), "{m}");
    // +inf too.
    let bin = f32_bytes(&[[0.0, 0.0, f32::INFINITY], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    d["buffers"][0]["uri"] = json!(data_uri(&bin));
    let m = load_doc(&d, Limits::default()).unwrap_err().to_string();
    assert!(m.contains("vertex 0 is not finite"), "{m}");
}

#[test]
fn quantized_positions_that_overflow_in_world_space_are_refused_naming_the_accessor() {
    // KHR_mesh_quantization: SHORT positions (always finite) under a node scale of 1e36: the
    // world-space f32 positions would be ±inf. Refused at load, naming node and accessor.
    let mut d = triangle();
    let bin: Vec<u8> = [[0i16, 0, 0, 0], [30000, 0, 0, 0], [0, 30000, 0, 0]]
        .iter()
        .flatten()
        .flat_map(|c| c.to_le_bytes())
        .collect();
    d["extensionsUsed"] = json!(["KHR_mesh_quantization"]);
    d["extensionsRequired"] = json!(["KHR_mesh_quantization"]);
    d["accessors"][0] =
        json!({ "bufferView": 0, "componentType": 5122, "count": 3, "type": "VEC3" });
    d["bufferViews"][0] = json!({ "buffer": 0, "byteLength": 24, "byteStride": 8 });
    d["buffers"][0] = json!({ "byteLength": 24, "uri": data_uri(&bin) });
    let s = load_doc(&d, Limits::default()).unwrap();
    assert_eq!(s.meshes()[0].positions[1].x, 30000.0);
    d["nodes"][0]["scale"] = json!([1e36, 1.0, 1.0]);
    let e = load_doc(&d, Limits::default()).unwrap_err();
    let m = e.to_string();
    assert!(matches!(e, Error::BadScene { .. }), "{m}");
    assert!(
        m.contains("node 0") && m.contains("accessor 0 (POSITION)") && m.contains("world space"),
        "{m}"
    );
}

#[test]
fn non_finite_transforms_are_refused() {
    let mut d = triangle();
    d["nodes"][0]["scale"] = json!([1e300, 1.0, 1.0]); // f32 in JSON: parses to inf
    assert!(load_doc(&d, Limits::default()).is_err());
    d["nodes"][0]["scale"] = json!([1e30, 1.0, 1.0]);
    d["nodes"] = json!([{ "scale": [1e30, 1e30, 1e30], "children": [1] }, { "scale": [1e30, 1e30, 1e30], "mesh": 0 }]);
    let m = load_doc(&d, Limits::default()).unwrap_err().to_string();
    assert!(m.contains("not finite"), "{m}");
}

// ---------------------------------------------------------------------------------------------
// External URIs, with real files in a temporary folder.
// ---------------------------------------------------------------------------------------------

struct Dir {
    _tmp: tempfile::TempDir,
    root: PathBuf,
}

/// `root/model/` holds the .gltf files; `root/secret.bin` is outside it.
fn dir() -> Dir {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().to_path_buf();
    std::fs::create_dir_all(root.join("model/sub")).unwrap();
    std::fs::write(root.join("secret.bin"), triangle_bin()).unwrap();
    std::fs::write(root.join("model/tri.bin"), triangle_bin()).unwrap();
    std::fs::write(root.join("model/sub/tri.bin"), triangle_bin()).unwrap();
    Dir { _tmp: tmp, root }
}

fn load_model(d: &Dir, uri: &str) -> tuvcast::Result<Scene> {
    let path = d.root.join("model").join(format!("m{}.gltf", uri.len()));
    std::fs::write(&path, bytes(&triangle_external(uri))).unwrap();
    tuvcast::load(&path, &LoadOptions::default())
}

fn refused(d: &Dir, uri: &str, why: &str) {
    match load_model(d, uri) {
        Err(e @ Error::Buffer { .. }) => assert!(e.to_string().contains(why), "{uri}: {e}"),
        Err(e) => panic!("{uri}: expected a Buffer error ({why}), got {e}"),
        Ok(_) => panic!("{uri}: loaded, but must be refused ({why})"),
    }
}

#[test]
fn relative_uris_inside_the_model_folder_load() {
    let d = dir();
    for uri in [
        "tri.bin",
        "./tri.bin",
        "sub/tri.bin",
        "sub/./tri.bin",
        "sub%2Ftri.bin",
    ] {
        assert_eq!(load_model(&d, uri).unwrap().triangle_count(), 1, "{uri}");
    }
}

#[test]
fn parent_absolute_and_scheme_uris_are_refused_even_when_the_file_exists() {
    let d = dir();
    let secret = d.root.join("secret.bin");
    assert!(secret.exists());
    refused(&d, "../secret.bin", "'..'");
    refused(&d, "sub/../../secret.bin", "'..'");
    refused(&d, "%2E%2E/secret.bin", "'..'");
    refused(&d, secret.to_str().unwrap(), "absolute");
    refused(
        &d,
        &format!("file://{}", secret.display()),
        "scheme \"file\"",
    );
    refused(&d, "http://127.0.0.1/secret.bin", "scheme \"http\"");
    refused(&d, "sub\\..\\..\\secret.bin", "backslash");
    refused(&d, "tri.bin%00.txt", "NUL");
}

#[test]
fn non_regular_files_are_refused() {
    let d = dir();
    std::fs::create_dir(d.root.join("model/adir.bin")).unwrap();
    refused(&d, "adir.bin", "not a regular file");
    refused(&d, "missing.bin", "cannot read");
}

/// Decision: a symbolic link is followed only where its target is inside the model folder
/// (both resolved). A link that leads out, as a hostile archive may unpack, is refused like
/// `..`; a model folder that is itself reached through a link is fine.
#[cfg(unix)]
#[test]
fn symlinks_may_not_lead_out_of_the_model_folder() {
    use std::os::unix::fs::symlink;
    let d = dir();
    symlink(d.root.join("secret.bin"), d.root.join("model/out.bin")).unwrap();
    refused(&d, "out.bin", "outside the model folder");
    symlink("/dev/zero", d.root.join("model/zero.bin")).unwrap();
    refused(&d, "zero.bin", "outside the model folder");
    symlink(
        d.root.join("model/sub/tri.bin"),
        d.root.join("model/in.bin"),
    )
    .unwrap();
    assert_eq!(load_model(&d, "in.bin").unwrap().triangle_count(), 1);
    // The whole model folder through a link.
    symlink(d.root.join("model"), d.root.join("linked")).unwrap();
    let path = d.root.join("linked/l.gltf");
    std::fs::write(&path, bytes(&triangle_external("sub/tri.bin"))).unwrap();
    assert_eq!(
        tuvcast::load(&path, &LoadOptions::default())
            .unwrap()
            .triangle_count(),
        1
    );
}

#[test]
fn external_files_count_their_real_size_against_the_buffer_limit() {
    // The file declares 36 bytes, but the .bin on disk is 4 KiB: the limit sees 4 KiB.
    let d = dir();
    let mut big = triangle_bin();
    big.resize(4096, 0);
    std::fs::write(d.root.join("model/big.bin"), big).unwrap();
    let path = d.root.join("model/big.gltf");
    std::fs::write(&path, bytes(&triangle_external("big.bin"))).unwrap();
    let limits = Limits::default().with_max_buffer_bytes(1000);
    match tuvcast::load(
        &path,
        &LoadOptions::default().with_scene(None).with_limits(limits),
    ) {
        Err(Error::LimitExceeded { value, .. }) => assert_eq!(value, 4096),
        other => panic!("expected LimitExceeded, got {other:?}"),
    }
}

#[test]
fn loading_from_memory_refuses_external_uris() {
    let e = load_doc(&triangle_external("tri.bin"), Limits::default()).unwrap_err();
    assert!(
        e.to_string()
            .contains("not allowed when loading from memory"),
        "{e}"
    );
}

#[test]
fn json_token_count_is_limited_before_parsing() {
    // 1M empty extras objects: 2M tokens in 3 MB of JSON, which would parse into ~300 MB.
    let mut d = triangle();
    d["extras"] = Value::Array(vec![json!({}); 1_000_000]);
    let limits = Limits::default().with_max_json_tokens(1_000_000);
    let (value, _) = expect_limit(&d, limits, "JSON structural token count");
    assert!(value > 2_000_000, "{value}");
    // Punctuation inside strings is not structure: a name full of it costs nothing.
    let mut d = triangle();
    d["nodes"][0]["name"] = json!("{[,:\\\"]}".repeat(100_000));
    let limits = Limits::default().with_max_json_tokens(100);
    assert_eq!(load_doc(&d, limits).unwrap().triangle_count(), 1);
}

#[test]
fn cli_limit_options_refuse_with_exit_2_naming_the_limit() {
    let fan = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/fan.gltf");
    let cases: &[(&[&str], &str)] = &[
        (&["info", "--max-triangles", "1"], "triangle count"),
        // fan.gltf draws 9 triangles, each once.
        (
            &["info", "--max-drawn-triangles", "8"],
            "drawn triangle count",
        ),
        (&["info", "--max-buffer-bytes", "10"], "byteLength"),
        (&["info", "--max-file-bytes", "1K"], "file size"),
        (&["info", "--max-triangles", "12X"], "unknown suffix"),
    ];
    for (args, needle) in cases {
        let o = crate::common::cli::tuvcast()
            .args(*args)
            .arg(&fan)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(needle),
            "{args:?}: stderr lacks {needle:?}: {err}"
        );
    }
    let o = crate::common::cli::tuvcast()
        .args(["info", "--max-triangles", "1M", "--max-buffer-bytes", "1G"])
        .args(["--max-drawn-triangles", "9"])
        .arg(&fan)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
