//! The ids next to the flattened triangle id, end to end through the binary: `tuvcast render`
//! writes `instance_ids.npy`, `mesh_ids.npy`, `primitive_ids.npy`,
//! `primitive_triangle_ids.npy` and `instance.png`, and `render.json` maps each instance id to
//! its node; `tuvcast rays` writes the same four arrays per ray. Checked against
//! `Scene::triangle_source` of the written triangle ids, and against ids worked out by hand.
//!
//! Every render pins `--accel bvh` (the flattened BVH) and `--method mt`: the source ids are a
//! host-side function of the triangle id, the same in every accel mode by design.

use std::path::{Path, PathBuf};
use std::process::Output;

use base64::Engine as _;
use serde_json::{json, Value};
use tuvcast::io::{id_colour, read_png};
use tuvcast::{LoadOptions, Scene, MISS_ID};

fn tuvcast(args: &[&str]) -> Output {
    crate::common::cli::tuvcast()
        .env(
            "WGPU_ADAPTER_NAME",
            std::env::var("WGPU_ADAPTER_NAME").unwrap_or_else(|_| "llvmpipe".into()),
        )
        .args(args)
        .output()
        .expect("run tuvcast")
}

fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "exit {:?}\nstderr: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A `uint32` NPY file of any rank, read by npyz (not tuvcast's own reader, which wants images).
fn u32s(p: &Path) -> (Vec<usize>, Vec<u32>) {
    let bytes = std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
    let shape = npy.shape().iter().map(|&s| s as usize).collect();
    let data = npy
        .into_vec::<u32>()
        .unwrap_or_else(|e| panic!("{}: not uint32: {e}", p.display()));
    (shape, data)
}

const MISS: u32 = MISS_ID;

/// A scene in the z = 0 plane, seen from +z, that exercises every id:
/// - glTF mesh 0 has two primitives: 0, the unit quad [0,1]² as triangles
///   ((0,0),(1,0),(1,1)) and ((0,0),(1,1),(0,1)); 1, the triangle (1.2,0),(2,0),(1.2,1).
/// - glTF mesh 1: the triangle (0,0),(1,0),(0,1).
/// - node 0 `row` draws mesh 0 through EXT_mesh_gpu_instancing, TRANSLATION (0,0,0), (3,0,0),
///   (6,0,0): instance ids 0, 1, 2;
/// - node 1 `single` draws mesh 1 at (0,3,0): instance id 3;
/// - node 2, unnamed, draws mesh 0 again at (3,3,0): instance id 4.
///
/// Flattened triangle ids, by hand: instance k < 3 draws 3k, 3k+1 (primitive 0) and 3k+2
/// (primitive 1); instance 3 draws 9; instance 4 draws 10, 11 and 12.
fn instanced_doc() -> Value {
    let f32s =
        |v: &[[f32; 3]]| -> Vec<u8> { v.iter().flatten().flat_map(|c| c.to_le_bytes()).collect() };
    let quad = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let side = [[1.2, 0.0, 0.0], [2.0, 0.0, 0.0], [1.2, 1.0, 0.0]];
    let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let moves = [[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [6.0, 0.0, 0.0]];
    let parts: [(&[[f32; 3]], Value, Value); 4] = [
        (&quad, json!([0.0, 0.0, 0.0]), json!([1.0, 1.0, 0.0])),
        (&side, json!([1.2, 0.0, 0.0]), json!([2.0, 1.0, 0.0])),
        (&tri, json!([0.0, 0.0, 0.0]), json!([1.0, 1.0, 0.0])),
        (&moves, json!([0.0, 0.0, 0.0]), json!([6.0, 0.0, 0.0])),
    ];
    let (mut bin, mut views, mut accessors) = (Vec::new(), Vec::new(), Vec::new());
    for (k, (v, min, max)) in parts.iter().enumerate() {
        let b = f32s(v);
        views.push(json!({ "buffer": 0, "byteOffset": bin.len(), "byteLength": b.len() }));
        accessors.push(
            json!({ "bufferView": k, "componentType": 5126, "count": v.len(),
            "type": "VEC3", "min": min, "max": max }),
        );
        bin.extend(b);
    }
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    json!({
        "asset": { "version": "2.0" },
        "extensionsUsed": ["EXT_mesh_gpu_instancing"],
        "extensionsRequired": ["EXT_mesh_gpu_instancing"],
        "scene": 0,
        "scenes": [{ "nodes": [0, 1, 2] }],
        "nodes": [
            { "name": "row", "mesh": 0, "extensions": { "EXT_mesh_gpu_instancing": {
                "attributes": { "TRANSLATION": 3 } } } },
            { "name": "single", "mesh": 1, "translation": [0.0, 3.0, 0.0] },
            { "mesh": 0, "translation": [3.0, 3.0, 0.0] },
        ],
        "meshes": [
            { "primitives": [{ "attributes": { "POSITION": 0 } }, { "attributes": { "POSITION": 1 } }] },
            { "primitives": [{ "attributes": { "POSITION": 2 } }] },
        ],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{ "byteLength": bin.len(), "uri": uri }],
    })
}

fn write_instanced(dir: &Path) -> PathBuf {
    let p = dir.join("instanced.gltf");
    std::fs::write(&p, serde_json::to_vec(&instanced_doc()).unwrap()).unwrap();
    p
}

/// An orthographic view from +z over the whole instanced scene (x 0..8, y 0..4), 96×64.
const VIEW: &[&str] = &[
    "--eye", "4,2,10", "--target", "4,2,0", "--ortho", "6", "--width", "96", "--height", "64",
];

fn render(scene: &Path, out: &Path, extra: &[&str]) {
    let (s, o) = (scene.display().to_string(), out.display().to_string());
    let mut args = vec!["render", &s, "-o", &o, "--accel", "bvh", "--method", "mt"];
    args.extend_from_slice(extra);
    ok(&tuvcast(&args));
}

/// Each source-id array of a render folder equals `Scene::triangle_source` of its `ids.npy`,
/// pixel by pixel (misses: `u32::MAX` everywhere); returns the instance ids.
fn check_against_triangle_source(dir: &Path, scene: &Scene) -> Vec<u32> {
    let (shape, ids) = u32s(&dir.join("ids.npy"));
    let arrays = [
        "instance_ids.npy",
        "mesh_ids.npy",
        "primitive_ids.npy",
        "primitive_triangle_ids.npy",
    ]
    .map(|name| {
        let (s, v) = u32s(&dir.join(name));
        assert_eq!(s, shape, "{name}: shape");
        v
    });
    for (k, &id) in ids.iter().enumerate() {
        let want = scene.triangle_source(id).map_or([MISS; 4], |s| {
            [s.instance_id, s.mesh as u32, s.primitive as u32, s.triangle]
        });
        let got = arrays.each_ref().map(|a| a[k]);
        assert_eq!(got, want, "pixel {k}, triangle id {id}");
    }
    let [instance, ..] = arrays;
    instance
}

#[test]
fn render_writes_the_source_ids_of_an_ext_instanced_scene() {
    let dir = tmp("source_ids_render");
    let scene_path = write_instanced(&dir);
    let out = dir.join("out");
    render(&scene_path, &out, VIEW);
    let scene = tuvcast::load(&scene_path, &LoadOptions::default()).unwrap();
    let instance = check_against_triangle_source(&out, &scene);
    // The view sees every instance, and misses around them.
    let mut seen: Vec<u32> = instance.clone();
    seen.sort();
    seen.dedup();
    assert_eq!(seen, vec![0, 1, 2, 3, 4, MISS]);
    // Every triangle is seen, so each (mesh, primitive) pair the scene draws shows up.
    let (_, ids) = u32s(&out.join("ids.npy"));
    let mut tris: Vec<u32> = ids.iter().copied().filter(|&i| i != MISS).collect();
    tris.sort();
    tris.dedup();
    assert_eq!(tris, (0..13).collect::<Vec<u32>>());

    // instance.png: 16-bit RGB, each pixel its instance id's hashed colour, misses black.
    let png = read_png(&out.join("instance.png")).unwrap();
    assert_eq!(
        (png.width, png.height, png.channels, png.bit_depth),
        (96, 64, 3, 16)
    );
    for (k, &iid) in instance.iter().enumerate() {
        let want = if iid == MISS { [0; 3] } else { id_colour(iid) };
        assert_eq!(&png.data[3 * k..3 * k + 3], &want, "pixel {k}");
    }

    // render.json: the instance map, by hand, and the counts.
    let meta: Value =
        serde_json::from_slice(&std::fs::read(out.join("render.json")).unwrap()).unwrap();
    assert_eq!(
        meta["instances"],
        json!([
            { "node": 0, "node_name": "row", "ext_instance": 0, "gltf_mesh": 0 },
            { "node": 0, "node_name": "row", "ext_instance": 1, "gltf_mesh": 0 },
            { "node": 0, "node_name": "row", "ext_instance": 2, "gltf_mesh": 0 },
            { "node": 1, "node_name": "single", "ext_instance": null, "gltf_mesh": 1 },
            { "node": 2, "node_name": null, "ext_instance": null, "gltf_mesh": 0 },
        ])
    );
    let stats = &meta["scene_stats"];
    assert_eq!(stats["instances"], 5);
    // Two primitives per placement of mesh 0 (four placements), one for mesh 1.
    assert_eq!(stats["placed_primitives"], 9);
    // Held: mesh 0's 2 + 1 triangles and mesh 1's 1, once each; drawn: 13 (by hand above).
    assert_eq!(stats["held_triangles"], 4);
    assert_eq!(stats["drawn_triangles"], 13);
    assert_eq!(stats["triangles"], 13);
    assert_eq!(stats["meshes"], 3);
    assert_eq!(meta["accel"], "bvh");
}

#[test]
fn the_instance_preview_is_deterministic() {
    // Same input, same adapter: the same bytes, in a second render to another folder.
    let dir = tmp("source_ids_determinism");
    let scene_path = write_instanced(&dir);
    let (a, b) = (dir.join("a"), dir.join("b"));
    render(&scene_path, &a, VIEW);
    render(&scene_path, &b, VIEW);
    for name in [
        "instance.png",
        "instance_ids.npy",
        "mesh_ids.npy",
        "primitive_ids.npy",
        "primitive_triangle_ids.npy",
    ] {
        let (x, y) = (
            std::fs::read(a.join(name)).unwrap(),
            std::fs::read(b.join(name)).unwrap(),
        );
        assert!(x == y, "{name} differs between two identical renders");
    }
}

#[test]
fn render_maps_the_nodes_of_a_bundled_multi_node_asset() {
    // transforms.gltf: the scene's nodes are 0 `root_trs` (children 1 `child_matrix`, mesh 0,
    // and 3 `mirror`, mesh 1), 2 `second_instance` (mesh 0) and 4 `double_negative` (mesh 1).
    // Depth-first, each drawing node one instance: nodes 1, 3, 2, 4.
    let asset = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/transforms.gltf");
    let dir = tmp("source_ids_transforms");
    render(&asset, &dir, &["--width", "80", "--height", "60"]);
    let scene = tuvcast::load(&asset, &LoadOptions::default()).unwrap();
    let instance = check_against_triangle_source(&dir, &scene);
    assert!(
        instance.iter().any(|&i| i != MISS),
        "the view sees the scene"
    );
    let meta: Value =
        serde_json::from_slice(&std::fs::read(dir.join("render.json")).unwrap()).unwrap();
    let map = meta["instances"].as_array().unwrap();
    assert_eq!(map.len(), scene.instance_count());
    assert_eq!(map.len(), 4);
    let names: Vec<&str> = map
        .iter()
        .map(|e| e["node_name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "child_matrix",
            "mirror",
            "second_instance",
            "double_negative"
        ]
    );
    let field = |k: &str| -> Vec<u64> { map.iter().map(|e| e[k].as_u64().unwrap()).collect() };
    assert_eq!(field("node"), [1, 3, 2, 4]);
    assert_eq!(field("gltf_mesh"), [0, 1, 0, 1]);
    assert!(map.iter().all(|e| e["ext_instance"].is_null()));
    for (id, e) in map.iter().enumerate() {
        let node = e["node"].as_u64().unwrap() as usize;
        assert_eq!(scene.node_name(node), e["node_name"].as_str(), "{id}");
    }
}

#[test]
fn rays_writes_the_source_ids_of_each_ray() {
    let dir = tmp("source_ids_rays");
    let scene_path = write_instanced(&dir);
    // Straight down from z = 10 onto points whose triangles are worked out by hand (see
    // `instanced_doc`), and one ray that misses.
    let at = [
        (0.7, 0.2), // instance 0, primitive 0, below the quad's diagonal: triangle 0 (id 0)
        (3.2, 0.8), // instance 1, primitive 0, above the diagonal: triangle 1 (id 4)
        (7.4, 0.3), // instance 2, primitive 1 (local x 1.4): triangle 0 (id 8)
        (0.2, 3.2), // instance 3, mesh 1 (id 9)
        (3.5, 3.2), // instance 4, primitive 0, below the diagonal (id 10)
        (10.0, 10.0),
    ];
    let rays: Vec<f32> = at
        .iter()
        .flat_map(|&(x, y)| [x, y, 10.0, 0.0, 0.0, -1.0])
        .collect();
    let rays_path = dir.join("rays.npy");
    std::fs::write(
        &rays_path,
        tuvcast::io::encode_npy(&[at.len(), 6], &rays).unwrap(),
    )
    .unwrap();
    let out = dir.join("hits.npy");
    let (s, r, o) = (
        scene_path.display().to_string(),
        rays_path.display().to_string(),
        out.display().to_string(),
    );
    let stdout = ok(&tuvcast(&[
        "rays", &s, &r, "-o", &o, "--method", "mt", "--accel", "bvh",
    ]));
    assert!(stdout.contains("hits: 5"), "{stdout}");
    let read = |suffix: &str| -> Vec<u32> {
        let (shape, v) = u32s(&dir.join(format!("hits_{suffix}")));
        assert_eq!(shape, vec![at.len()], "{suffix}");
        v
    };
    assert_eq!(read("ids.npy"), [0, 4, 8, 9, 10, MISS]);
    assert_eq!(read("instance_ids.npy"), [0, 1, 2, 3, 4, MISS]);
    assert_eq!(read("mesh_ids.npy"), [0, 0, 0, 1, 0, MISS]);
    assert_eq!(read("primitive_ids.npy"), [0, 0, 1, 0, 0, MISS]);
    assert_eq!(read("primitive_triangle_ids.npy"), [0, 1, 0, 0, 0, MISS]);
}
