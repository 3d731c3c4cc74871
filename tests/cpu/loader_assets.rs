//! The loader against the project's own assets (made by `scripts/make_assets.py`; see
//! assets/README.md for what each file tests).
//!
//! Every valid asset is checked three ways: the loader's triangle count, the independent
//! counter's (tests/common/gltf_count.rs), and the count written in the table below must agree.
//! Then each file's own facts are checked: vertex order of unrolled strips and fans,
//! dequantised values, sparse substitution, transforms, scene choice and cameras. The expected
//! values here are written out from the script's inputs, not read back from the files.

use crate::common;

use std::collections::BTreeSet;
use std::f64::consts::FRAC_PI_2;
use std::path::{Path, PathBuf};

use common::errors::{self, Fail};
use common::gltf_count;
use glam::{DMat4, DQuat, DVec3, Vec3};
use tuvcast::{load, Error, GltfProjection, LoadOptions, Mesh, Scene};

/// Every valid asset and the triangles its default scene draws (as in assets/README.md).
const EXPECTED: &[(&str, usize)] = &[
    ("default.glb", 735),
    ("triangle_asym.gltf", 1),
    ("strip.gltf", 9),
    ("fan.gltf", 9),
    ("indices_u8_u16_u32.gltf", 10),
    ("sparse.gltf", 3),
    ("quantized.gltf", 7),
    ("transforms.gltf", 6),
    ("multi_scene.gltf", 3),
    ("cameras.gltf", 2),
    ("external_bin.gltf", 12),
    ("points_lines.gltf", 2),
    ("no_triangles.gltf", 0),
];

/// Every broken asset and how it must fail (as in assets/README.md).
const BROKEN: &[(&str, Fail)] = &[
    ("truncated.glb", Fail::InvalidGltf),
    ("not_gltf.gltf", Fail::InvalidGltf),
    ("index_oob.gltf", Fail::BadScene),
    ("accessor_oob.gltf", Fail::BadScene),
    ("nan_position.gltf", Fail::BadScene),
    ("cycle.gltf", Fail::BadScene),
    (
        "draco_required.gltf",
        Fail::Unsupported("KHR_draco_mesh_compression"),
    ),
    (
        "meshopt_required.gltf",
        Fail::Unsupported("EXT_meshopt_compression"),
    ),
    ("missing_bin.gltf", Fail::Buffer),
    ("bad_base64.gltf", Fail::Buffer),
];

const ASYM: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets")
}

fn load_opts(name: &str, opts: &LoadOptions) -> Scene {
    let path = assets().join(name);
    load(&path, opts).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn load_asset(name: &str) -> Scene {
    load_opts(name, &LoadOptions::default())
}

fn is_gltf(p: &Path) -> bool {
    matches!(
        p.extension().and_then(|e| e.to_str()),
        Some("gltf") | Some("glb")
    )
}

fn files_in(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && is_gltf(p))
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect()
}

/// The loaded primitive `primitive` of glTF mesh `mesh`.
fn mesh_of(scene: &Scene, mesh: usize, primitive: usize) -> &Mesh {
    scene
        .meshes()
        .iter()
        .find(|m| m.gltf_mesh == mesh && m.primitive == primitive)
        .unwrap_or_else(|| panic!("mesh {mesh} primitive {primitive} was not loaded"))
}

fn v3(p: [f32; 3]) -> Vec3 {
    Vec3::from_array(p)
}

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol
}

fn dclose(a: DVec3, b: DVec3, tol: f64) -> bool {
    (a - b).abs().max_element() <= tol
}

fn mat_close(a: DMat4, b: DMat4, tol: f64) -> bool {
    a.to_cols_array()
        .iter()
        .zip(b.to_cols_array())
        .all(|(x, y)| (x - y).abs() <= tol)
}

/// The glTF 2.0 spec's unrolling (Meshes, topology types), written independently of the loader's:
/// strip triangle i is (v_i, v_{i+1+i%2}, v_{i+2−i%2}) (odd i: (v_i, v_{i+2}, v_{i+1}), the
/// same winding as OpenGL's (v_{i+1}, v_i, v_{i+2}), starting at another corner);
/// fan triangle i is (v_{i+1}, v_{i+2}, v_0).
fn unroll(mode: u32, c: &[u32]) -> Vec<[u32; 3]> {
    match mode {
        4 => c.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
        5 => (0..c.len().saturating_sub(2))
            .map(|i| {
                if i % 2 == 0 {
                    [c[i], c[i + 1], c[i + 2]]
                } else {
                    [c[i], c[i + 2], c[i + 1]]
                }
            })
            .collect(),
        6 => (0..c.len().saturating_sub(2))
            .map(|i| [c[i + 1], c[i + 2], c[0]])
            .collect(),
        _ => Vec::new(),
    }
}

/// Checks a loaded primitive triangle by triangle, by vertex position and in corner order:
/// `stored` are the accessor's positions, `corners` the index list (or 0..n).
/// Comparing positions rather than raw indices leaves the loader free to re-index vertices.
fn check_triangles(label: &str, mesh: &Mesh, stored: &[Vec3], corners: &[u32], mode: u32) {
    let want = unroll(mode, corners);
    assert_eq!(mesh.triangles.len(), want.len(), "{label}: triangle count");
    for (k, (got, want)) in mesh.triangles.iter().zip(&want).enumerate() {
        let got_p = got.map(|i| mesh.positions[i as usize]);
        let want_p = want.map(|i| stored[i as usize]);
        assert!(
            (0..3).all(|c| close(got_p[c], want_p[c], 1e-6)),
            "{label}: triangle {k} is {got:?} = {got_p:?}, expected corners {want:?} = {want_p:?}"
        );
    }
}

/// Structural invariants every loaded scene must keep.
fn check_invariants(name: &str, scene: &Scene) {
    for (k, m) in scene.meshes().iter().enumerate() {
        assert!(
            m.positions.iter().all(|p| p.is_finite()),
            "{name}: mesh {k} has a non-finite position"
        );
        let n = m.positions.len() as u32;
        assert!(
            m.triangles.iter().flatten().all(|&i| i < n),
            "{name}: mesh {k} has an index >= its {n} positions"
        );
    }
    for inst in scene.instances() {
        assert!(
            inst.mesh < scene.meshes().len(),
            "{name}: instance mesh index"
        );
        assert!(inst.world.is_finite(), "{name}: instance transform");
    }
    let g = scene.geometry();
    assert_eq!(
        g.triangle_count(),
        scene.triangle_count(),
        "{name}: geometry"
    );
    assert_eq!(
        g.mirrored.len(),
        g.triangle_count(),
        "{name}: mirrored flags"
    );
}

#[test]
fn every_asset_is_listed_and_matches_the_independent_count() {
    let dir = assets();
    let found = files_in(&dir);
    let listed: BTreeSet<String> = EXPECTED.iter().map(|(n, _)| n.to_string()).collect();
    assert_eq!(
        found, listed,
        "assets/ and EXPECTED differ: re-run scripts/make_assets.py or update the table"
    );
    let mut failures = Vec::new();
    for &(name, tris) in EXPECTED {
        let path = dir.join(name);
        let counted = gltf_count::count_file(&path).unwrap_or_else(|e| panic!("counter: {e}"));
        assert_eq!(
            counted.triangles, tris,
            "{name}: the independent counter disagrees with the table"
        );
        match load(&path, &LoadOptions::default()) {
            Ok(scene) => {
                check_invariants(name, &scene);
                if scene.triangle_count() != counted.triangles {
                    failures.push(format!(
                        "{name}: loader draws {} triangles, the counter {}",
                        scene.triangle_count(),
                        counted.triangles
                    ));
                }
                let meshes: BTreeSet<usize> = scene.meshes().iter().map(|m| m.gltf_mesh).collect();
                if meshes != counted.meshes {
                    failures.push(format!(
                        "{name}: loader has glTF meshes {meshes:?}, the counter {:?}",
                        counted.meshes
                    ));
                }
            }
            Err(e) => failures.push(format!("{name}: does not load: {e}")),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn counter_follows_the_counting_rules() {
    let doc = |s: &str| serde_json::from_str::<serde_json::Value>(s).unwrap();
    let count = |s: &str| gltf_count::count_json(&doc(s), None).unwrap().triangles;
    let accessors = r#""accessors": [{"count": 7}, {"count": 2}, {"count": 9}]"#;
    let with = |prims: &str, nodes: &str, scenes: &str| {
        format!(
            r#"{{{accessors}, "meshes": [{{"primitives": [{prims}]}}], "nodes": {nodes}, "scenes": {scenes}}}"#
        )
    };
    let one = r#"[{"mesh": 0}]"#;
    let s0 = r#"[{"nodes": [0]}]"#;
    // default mode 4: 7 / 3
    assert_eq!(
        count(&with(r#"{"attributes": {"POSITION": 0}}"#, one, s0)),
        2
    );
    // indices count wins over POSITION count
    assert_eq!(
        count(&with(
            r#"{"attributes": {"POSITION": 0}, "indices": 2}"#,
            one,
            s0
        )),
        3
    );
    assert_eq!(
        count(&with(
            r#"{"attributes": {"POSITION": 0}, "mode": 5}"#,
            one,
            s0
        )),
        5
    );
    assert_eq!(
        count(&with(
            r#"{"attributes": {"POSITION": 0}, "mode": 6}"#,
            one,
            s0
        )),
        5
    );
    assert_eq!(
        count(&with(
            r#"{"attributes": {"POSITION": 1}, "mode": 5}"#,
            one,
            s0
        )),
        0
    );
    for m in [0, 1, 2, 3] {
        let p = format!(r#"{{"attributes": {{"POSITION": 0}}, "mode": {m}}}"#);
        assert_eq!(count(&with(&p, one, s0)), 0, "mode {m}");
    }
    assert_eq!(count(&with(r#"{"attributes": {}}"#, one, s0)), 0);
    // per instance, through children
    let two = r#"[{"mesh": 0, "children": [1]}, {"mesh": 0}]"#;
    assert_eq!(
        count(&with(r#"{"attributes": {"POSITION": 2}}"#, two, s0)),
        6
    );
    // a scene without nodes, or no scenes at all, draws nothing
    assert_eq!(
        count(&with(r#"{"attributes": {"POSITION": 2}}"#, one, "[{}]")),
        0
    );
    assert_eq!(count(r#"{"asset": {"version": "2.0"}}"#), 0);
    // `scene` picks the scene
    let scenes = r#"[{"nodes": [0]}, {"nodes": [0, 1]}]"#;
    let d = with(
        r#"{"attributes": {"POSITION": 2}}"#,
        r#"[{"mesh": 0}, {"mesh": 0}]"#,
        scenes,
    );
    assert_eq!(count(&d), 3);
    let d1 = d.replacen('{', r#"{"scene": 1, "#, 1);
    assert_eq!(count(&d1), 6);
    assert_eq!(
        gltf_count::count_json(&doc(&d1), Some(0))
            .unwrap()
            .triangles,
        3
    );
    // cycles are refused, not looped over
    let cyc = with(
        r#"{"attributes": {"POSITION": 2}}"#,
        r#"[{"children": [1]}, {"children": [0]}]"#,
        s0,
    );
    assert!(gltf_count::count_json(&doc(&cyc), None).is_err());
    // GLB: header + JSON chunk, parsed without help
    let json = with(r#"{"attributes": {"POSITION": 2}}"#, one, s0);
    let mut chunk = json.into_bytes();
    while chunk.len() % 4 != 0 {
        chunk.push(b' ');
    }
    let mut glb = Vec::new();
    glb.extend_from_slice(b"glTF");
    glb.extend_from_slice(&2u32.to_le_bytes());
    glb.extend_from_slice(&(20 + chunk.len() as u32).to_le_bytes());
    glb.extend_from_slice(&(chunk.len() as u32).to_le_bytes());
    glb.extend_from_slice(b"JSON");
    glb.extend_from_slice(&chunk);
    let v = gltf_count::parse_json(&glb).unwrap();
    assert_eq!(gltf_count::count_json(&v, None).unwrap().triangles, 3);
    assert!(gltf_count::parse_json(&glb[..glb.len() / 2]).is_err());
}

#[test]
fn triangle_asym_keeps_the_file_vertex_order() {
    let scene = load_asset("triangle_asym.gltf");
    assert_eq!(scene.meshes().len(), 1);
    let m = &scene.meshes()[0];
    check_triangles("triangle_asym", m, &ASYM.map(v3), &[0, 1, 2], 4);
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
    assert_eq!(m.positions, ASYM.map(v3).to_vec());
    let g = scene.geometry();
    assert_eq!(g.triangle(0), ASYM.map(v3), "world A, B, C (identity node)");
    assert_eq!(g.mirrored, vec![false]);

    let cam = scene.find_camera("front").expect("camera `front`");
    assert_eq!(cam.camera, 0);
    assert_eq!(cam.node, 1);
    assert_eq!(
        cam.projection,
        GltfProjection::Perspective {
            yfov: 0.7f32 as f64,
            aspect_ratio: Some(1.0)
        }
    );
    let want = DMat4::from_translation(DVec3::new(0.7f32 as f64, 0.35f32 as f64, 3.0));
    assert!(
        mat_close(cam.cam_to_world, want, 1e-12),
        "{:?}",
        cam.cam_to_world
    );
}

fn zigzag(n: usize, x0: f32, y0: f32) -> Vec<Vec3> {
    (0..n)
        .map(|k| {
            Vec3::new(
                x0 + (k / 2) as f32,
                y0 + if k % 2 == 0 { 1.0 } else { 0.0 },
                0.0,
            )
        })
        .collect()
}

fn fan_points(n: usize, c: Vec3) -> Vec<Vec3> {
    let mut v = vec![c];
    for k in 0..n - 1 {
        let a = std::f64::consts::PI * k as f64 / (n - 2) as f64;
        v.push(Vec3::new(
            (c.x as f64 + a.cos()) as f32,
            (c.y as f64 + a.sin()) as f32,
            c.z,
        ));
    }
    v
}

fn permute(v: &[Vec3], perm: &[usize]) -> Vec<Vec3> {
    perm.iter().map(|&j| v[j]).collect()
}

#[test]
fn strips_unroll_in_spec_order() {
    let scene = load_asset("strip.gltf");
    assert_eq!(scene.meshes().len(), 2);
    let p0 = zigzag(6, 0.0, 0.0);
    check_triangles(
        "strip prim 0",
        mesh_of(&scene, 0, 0),
        &p0,
        &[0, 1, 2, 3, 4, 5],
        5,
    );
    let p1 = permute(&zigzag(7, 0.0, -2.0), &[4, 0, 6, 2, 5, 1, 3]);
    check_triangles(
        "strip prim 1",
        mesh_of(&scene, 0, 1),
        &p1,
        &[1, 5, 3, 6, 0, 4, 2],
        5,
    );
    // Non-indexed: the loader keeps the accessor's vertices, so the indices are the spec's.
    assert_eq!(
        mesh_of(&scene, 0, 0).triangles,
        vec![[0, 1, 2], [1, 3, 2], [2, 3, 4], [3, 5, 4]]
    );
}

#[test]
fn fans_unroll_in_spec_order() {
    let scene = load_asset("fan.gltf");
    assert_eq!(scene.meshes().len(), 2);
    let p0 = fan_points(6, Vec3::ZERO);
    check_triangles(
        "fan prim 0",
        mesh_of(&scene, 0, 0),
        &p0,
        &[0, 1, 2, 3, 4, 5],
        6,
    );
    let p1 = permute(
        &fan_points(7, Vec3::new(3.0, 0.0, 0.0)),
        &[3, 6, 0, 5, 1, 4, 2],
    );
    check_triangles(
        "fan prim 1",
        mesh_of(&scene, 0, 1),
        &p1,
        &[2, 4, 6, 0, 5, 3, 1],
        6,
    );
    assert_eq!(
        mesh_of(&scene, 0, 0).triangles,
        vec![[1, 2, 0], [2, 3, 0], [3, 4, 0], [4, 5, 0]]
    );
}

fn quad_xy(x0: f32, y0: f32, x1: f32, y1: f32) -> Vec<Vec3> {
    vec![
        Vec3::new(x0, y0, 0.0),
        Vec3::new(x1, y0, 0.0),
        Vec3::new(x1, y1, 0.0),
        Vec3::new(x0, y1, 0.0),
    ]
}

fn flat_tris(n: usize, x0: f64) -> Vec<Vec3> {
    (0..n)
        .flat_map(|k| {
            let x = x0 + 1.2 * k as f64;
            [[x, 0.0], [x + 1.0, 0.0], [x, 1.0]]
        })
        .map(|[x, y]| Vec3::new(x as f32, y as f32, 0.0))
        .collect()
}

#[test]
fn index_component_types_and_strides() {
    let scene = load_asset("indices_u8_u16_u32.gltf");
    assert_eq!(scene.meshes().len(), 4);
    let p0 = [Vec3::ZERO, Vec3::X, Vec3::Y];
    check_triangles(
        "u8 (accessor byteOffset 1)",
        mesh_of(&scene, 0, 0),
        &p0,
        &[2, 0, 1],
        4,
    );
    check_triangles(
        "u16",
        mesh_of(&scene, 0, 1),
        &quad_xy(2.0, 0.0, 3.0, 1.0),
        &[3, 1, 2, 1, 3, 0],
        4,
    );
    let p2: Vec<Vec3> = [[4, 0], [5, 0], [6, 0], [4, 1], [5, 1]]
        .iter()
        .map(|&[x, y]| Vec3::new(x as f32, y as f32, 0.0))
        .collect();
    check_triangles(
        "u32 (byteStride 24)",
        mesh_of(&scene, 0, 2),
        &p2,
        &[0, 1, 4, 1, 2, 4, 0, 4, 3],
        4,
    );
    let corners: Vec<u32> = (0..12).collect();
    check_triangles(
        "non-indexed",
        mesh_of(&scene, 0, 3),
        &flat_tris(4, 8.0),
        &corners,
        4,
    );
}

#[test]
fn sparse_values_are_substituted() {
    let scene = load_asset("sparse.gltf");
    let final0 = quad_xy(-2.0, 0.0, -1.0, 1.0);
    check_triangles(
        "sparse over a bufferView",
        mesh_of(&scene, 0, 0),
        &final0,
        &[0, 1, 2, 0, 2, 3],
        4,
    );
    let final1 = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
    check_triangles(
        "sparse over zeros",
        mesh_of(&scene, 0, 1),
        &final1,
        &[0, 1, 2],
        4,
    );
    for m in scene.meshes() {
        assert!(
            !m.positions.iter().any(|p| p.z != 0.0),
            "a base value (7,7,7) or (9,9,9) survived in {:?}",
            m.positions
        );
    }
}

/// (component bits, signed, normalized, raw vertices, node scale, node x translation), as in
/// QUANT in scripts/make_assets.py.
type Quant = (u32, bool, bool, [[i32; 3]; 3], f64, f64);
const QUANT: [Quant; 7] = [
    (
        16,
        true,
        true,
        [[-32768, 0, 8192], [32767, 0, 0], [0, 16384, -16384]],
        0.5,
        0.0,
    ),
    (
        8,
        true,
        true,
        [[-128, 0, 32], [127, 0, 0], [0, 64, -64]],
        0.5,
        3.0,
    ),
    (
        16,
        false,
        true,
        [[0, 0, 16384], [65535, 0, 0], [0, 32768, 0]],
        1.0,
        6.0,
    ),
    (
        16,
        false,
        false,
        [[0, 0, 250], [1000, 0, 0], [0, 500, 0]],
        0.001,
        9.0,
    ),
    (
        8,
        true,
        false,
        [[-3, 0, 1], [3, 0, 0], [0, 2, -2]],
        0.25,
        12.0,
    ),
    (
        8,
        false,
        true,
        [[0, 0, 51], [255, 0, 0], [0, 255, 0]],
        1.0,
        15.0,
    ),
    (
        16,
        true,
        false,
        [[-100, 0, 25], [100, 0, 0], [0, 50, -50]],
        0.01,
        18.0,
    ),
];

/// KHR_mesh_quantization / glTF 2.0 normalized integers: signed normalized `max(c / (2^(b−1) − 1), −1)`,
/// unsigned normalized `c / (2^b − 1)`, otherwise the integer as a float.
fn dequantize(c: i32, bits: u32, signed: bool, normalized: bool) -> f32 {
    match (normalized, signed) {
        (false, _) => c as f32,
        (true, true) => (c as f32 / ((1i64 << (bits - 1)) - 1) as f32).max(-1.0),
        (true, false) => c as f32 / ((1i64 << bits) - 1) as f32,
    }
}

#[test]
fn quantized_positions_dequantize() {
    let scene = load_asset("quantized.gltf");
    assert_eq!(scene.meshes().len(), QUANT.len());
    for (k, &(bits, signed, norm, raw, scale, tx)) in QUANT.iter().enumerate() {
        let label = format!("quantized mesh {k} ({bits}-bit, signed {signed}, normalized {norm})");
        let want: Vec<Vec3> = raw
            .iter()
            .map(|v| Vec3::from_array(v.map(|c| dequantize(c, bits, signed, norm))))
            .collect();
        check_triangles(&label, mesh_of(&scene, k, 0), &want, &[0, 1, 2], 4);
        let inst = scene
            .instances()
            .iter()
            .find(|i| scene.meshes()[i.mesh].gltf_mesh == k)
            .unwrap();
        let world = DMat4::from_scale_rotation_translation(
            DVec3::splat(scale as f32 as f64),
            DQuat::IDENTITY,
            DVec3::new(tx, 0.0, 0.0),
        );
        assert!(
            mat_close(inst.world, world, 1e-12),
            "{label}: node transform"
        );
        for (p, w) in scene.meshes()[inst.mesh].positions.iter().zip(&want) {
            let got = inst.world.transform_point3(p.as_dvec3());
            let exp = w.as_dvec3() * scale + DVec3::new(tx, 0.0, 0.0);
            assert!(dclose(got, exp, 1e-6), "{label}: world {got} vs {exp}");
        }
    }
    // The clamps: -32768 and -128 both give exactly -1.
    assert_eq!(
        mesh_of(&scene, 0, 0)
            .positions
            .iter()
            .map(|p| p.x)
            .fold(0.0, f32::min),
        -1.0
    );
    assert_eq!(
        mesh_of(&scene, 1, 0)
            .positions
            .iter()
            .map(|p| p.x)
            .fold(0.0, f32::min),
        -1.0
    );
}

fn quat_z90() -> DQuat {
    // The file holds it rounded to 9 digits; the tolerance below covers the difference.
    DQuat::from_rotation_z(FRAC_PI_2)
}

#[test]
fn transforms_compose_and_mirror() {
    let scene = load_asset("transforms.gltf");
    assert_eq!(scene.instances().len(), 4);
    assert_eq!(scene.meshes().len(), 2, "each drawn primitive is held once");
    let root = DMat4::from_scale_rotation_translation(
        DVec3::splat(2.0),
        quat_z90(),
        DVec3::new(1.0, 2.0, 3.0),
    );
    let child = DMat4::from_cols_array(&[
        1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.5, 0.0, 1.0, 1.0,
    ]);
    let expected = [
        (1, root * child, false),
        (
            2,
            DMat4::from_translation(DVec3::new(-4.0, 0.0, 0.0)),
            false,
        ),
        (
            3,
            root * DMat4::from_scale_rotation_translation(
                DVec3::new(-1.0, 1.0, 1.0),
                DQuat::IDENTITY,
                DVec3::new(0.0, -1.0, 0.0),
            ),
            true,
        ),
        (
            4,
            DMat4::from_scale_rotation_translation(
                DVec3::new(-1.0, -1.0, 1.0),
                DQuat::IDENTITY,
                DVec3::new(0.0, 5.0, 0.0),
            ),
            false,
        ),
    ];
    for (node, world, mirrored) in expected {
        let inst = scene
            .instances()
            .iter()
            .find(|i| i.node == node)
            .unwrap_or_else(|| panic!("no instance for node {node}"));
        assert!(
            mat_close(inst.world, world, 1e-6),
            "node {node}: world {:?}, expected {world:?}",
            inst.world
        );
        assert_eq!(inst.mirrored(), mirrored, "node {node}: mirrored()");
    }
    let by_node = |n: usize| scene.instances().iter().find(|i| i.node == n).unwrap();
    assert_eq!(by_node(1).mesh, by_node(2).mesh, "mesh 0 instanced twice");
    assert_eq!(by_node(3).mesh, by_node(4).mesh, "mesh 1 instanced twice");
    assert_eq!(scene.meshes()[by_node(1).mesh].gltf_mesh, 0);
    assert_eq!(scene.meshes()[by_node(3).mesh].gltf_mesh, 1);

    // World corners of child_matrix's triangle, worked by hand: the matrix maps A=(0,0,0) to
    // (0.5,0,1), B=(2,0,0) to (2.5,0,1), C=(0,1,0) to (0.5,0,4); scale 2, then +90° about Z
    // ((x,y) → (−y,x)), then +(1,2,3).
    let g = scene.geometry();
    let first = scene
        .instances()
        .iter()
        .take_while(|i| i.node != 1)
        .map(|i| scene.meshes()[i.mesh].triangles.len())
        .sum::<usize>();
    let t = g.triangle(first);
    let want = [
        Vec3::new(1.0, 3.0, 5.0),
        Vec3::new(1.0, 7.0, 5.0),
        Vec3::new(1.0, 3.0, 11.0),
    ];
    assert!(
        (0..3).all(|k| close(t[k], want[k], 1e-5)),
        "child_matrix triangle in world space: {t:?}, expected {want:?}"
    );
    // Geometry's per-triangle mirrored flags follow the instances.
    let mut id = 0;
    for inst in scene.instances() {
        for _ in &scene.meshes()[inst.mesh].triangles {
            assert_eq!(g.mirrored[id], inst.mirrored(), "triangle {id}");
            let src = scene.triangle_source(id as u32).unwrap();
            assert_eq!(src.node, inst.node);
            id += 1;
        }
    }
}

#[test]
fn multi_scene_loads_only_the_chosen_scene() {
    let path = assets().join("multi_scene.gltf");
    let gltf_meshes = |s: &Scene| {
        s.meshes()
            .iter()
            .map(|m| m.gltf_mesh)
            .collect::<BTreeSet<_>>()
    };

    let default = load_asset("multi_scene.gltf");
    assert_eq!(default.triangle_count(), 3, "`scene: 1` is the default");
    assert_eq!(gltf_meshes(&default), BTreeSet::from([1]));
    assert_eq!(default.instances().len(), 1);
    assert_eq!(default.instances()[0].node, 1);
    // node 1 sits under the group node's (0, 2, 0)
    assert!(dclose(
        default.instances()[0].world.w_axis.truncate(),
        DVec3::new(0.0, 2.0, 0.0),
        0.0
    ));

    for (choice, tris, mesh) in [(0, 2, 0), (1, 3, 1)] {
        let opts = LoadOptions::default().with_scene(Some(choice));
        let s = load_opts("multi_scene.gltf", &opts);
        assert_eq!(s.triangle_count(), tris, "scene {choice}");
        assert_eq!(gltf_meshes(&s), BTreeSet::from([mesh]), "scene {choice}");
        let counted = gltf_count::count_file_scene(&path, Some(choice)).unwrap();
        assert_eq!(counted.triangles, tris);
    }

    let opts = LoadOptions::default().with_scene(Some(2));
    match load(&path, &opts) {
        Err(Error::NotFound(msg)) => assert!(msg.contains("2"), "{msg}"),
        Err(e) => panic!("scene 2: expected NotFound, got {} ({e})", errors::kind(&e)),
        Ok(_) => panic!("scene 2 does not exist, but the file loaded"),
    }
}

fn rx(deg: f64) -> DMat4 {
    DMat4::from_rotation_x(deg.to_radians())
}

fn assert_rigid(label: &str, m: DMat4) {
    let x = m.x_axis.truncate();
    let y = m.y_axis.truncate();
    let z = m.z_axis.truncate();
    let ok = [x.length(), y.length(), z.length()]
        .iter()
        .all(|l| (l - 1.0).abs() < 1e-6)
        && x.dot(y).abs() < 1e-6
        && y.dot(z).abs() < 1e-6
        && z.dot(x).abs() < 1e-6
        && (m.determinant() - 1.0).abs() < 1e-5;
    assert!(
        ok,
        "{label}: cam_to_world is not rigid (scale not removed?): {m:?}"
    );
}

#[test]
fn cameras_have_names_projections_and_placement() {
    let scene = load_asset("cameras.gltf");
    assert_eq!(
        scene.cameras().len(),
        4,
        "four camera nodes in the scene; `orphan_cam` (node 7) is outside it: {:?}",
        scene
            .cameras()
            .iter()
            .map(|c| (c.node, &c.name))
            .collect::<Vec<_>>()
    );
    assert!(
        scene.cameras().iter().all(|c| c.node != 7),
        "orphan_cam loaded"
    );

    let persp = scene.find_camera("persp_aspect").expect("persp_aspect");
    assert_eq!((persp.camera, persp.node), (0, 2));
    assert_eq!(
        persp.projection,
        GltfProjection::Perspective {
            yfov: 0.6f32 as f64,
            aspect_ratio: Some(1.5)
        }
    );
    // rig: T(0,1,0) · Ry(90°); node: T(0,0,5) → eye (5,1,0), looking down world −X
    let want = DMat4::from_translation(DVec3::new(0.0, 1.0, 0.0))
        * DMat4::from_rotation_y(FRAC_PI_2)
        * DMat4::from_translation(DVec3::new(0.0, 0.0, 5.0));
    assert!(
        mat_close(persp.cam_to_world, want, 1e-6),
        "{:?}",
        persp.cam_to_world
    );
    assert!(dclose(
        persp.cam_to_world.w_axis.truncate(),
        DVec3::new(5.0, 1.0, 0.0),
        1e-6
    ));
    assert!(dclose(
        -persp.cam_to_world.z_axis.truncate(),
        DVec3::NEG_X,
        1e-6
    ));

    let noaspect = scene.find_camera("persp_noaspect").expect("persp_noaspect");
    assert_eq!((noaspect.camera, noaspect.node), (1, 5));
    assert_eq!(
        noaspect.projection,
        GltfProjection::Perspective {
            yfov: 1.0,
            aspect_ratio: None
        }
    );
    assert!(mat_close(
        noaspect.cam_to_world,
        DMat4::from_translation(DVec3::new(0.0, 0.0, 10.0)),
        1e-12
    ));

    let nodecam = scene
        .find_camera("nodecam")
        .expect("the unnamed camera takes its node's name");
    assert_eq!((nodecam.camera, nodecam.node), (3, 6));
    assert_eq!(nodecam.name.as_deref(), Some("nodecam"));
    assert_eq!(
        nodecam.projection,
        GltfProjection::Perspective {
            yfov: 0.8f32 as f64,
            aspect_ratio: None
        }
    );
    let m = nodecam.cam_to_world;
    assert!(dclose(m.w_axis.truncate(), DVec3::splat(3.0), 1e-6));
    assert!(
        dclose(-m.z_axis.truncate(), DVec3::splat(-1.0).normalize(), 1e-6),
        "looks at the origin"
    );
    assert!(m.x_axis.y.abs() < 1e-6 && m.y_axis.y > 0.0, "upright");

    // Placement of every camera is rigid: scale (here the parent's 2×) is removed.
    let ortho = scene.find_camera("ortho").expect("ortho");
    assert_eq!((ortho.camera, ortho.node), (2, 4));
    assert_eq!(
        ortho.projection,
        GltfProjection::Orthographic {
            xmag: 2.0,
            ymag: 1.5
        }
    );
    for c in scene.cameras() {
        assert_rigid(c.name.as_deref().unwrap_or("?"), c.cam_to_world);
    }
    // rig: T(0,1,0) · Ry(90°); ortho_parent: T(1,0,0) · S(2); node: T(0,0,4) · Rx(−30°)
    // → eye rig(1 + 2·(0,0,4)) = Ry(90°)(1,0,8) + (0,1,0) = (8,1,−1); rotation Ry(90°) · Rx(−30°).
    let want = DMat4::from_translation(DVec3::new(8.0, 1.0, -1.0))
        * DMat4::from_rotation_y(FRAC_PI_2)
        * rx(-30.0);
    assert!(
        mat_close(ortho.cam_to_world, want, 1e-6),
        "{:?}",
        ortho.cam_to_world
    );

    // Lookup by index and by name.
    assert_eq!(
        scene.find_camera("1").map(|c| c.node),
        Some(scene.cameras()[1].node)
    );
    assert!(scene.find_camera("no such camera").is_none());
}

#[test]
fn external_buffer_is_read_relative_to_the_gltf() {
    let scene = load_asset("external_bin.gltf");
    assert_eq!(scene.triangle_count(), 12);
    let b = scene.bounds();
    assert!(dclose(b.min, DVec3::splat(-0.5), 0.0) && dclose(b.max, DVec3::splat(0.5), 0.0));
    // Relative to the working directory (cargo runs tests from the package root), too.
    let rel = Path::new("assets/external_bin.gltf");
    let s = load(rel, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.triangle_count(), 12);
}

#[test]
fn points_and_lines_are_skipped() {
    let scene = load_asset("points_lines.gltf");
    assert_eq!(scene.triangle_count(), 2);
    assert!(
        scene.meshes().iter().all(|m| m.primitive == 0),
        "only the TRIANGLES primitive is drawn: {:?}",
        scene
            .meshes()
            .iter()
            .map(|m| m.primitive)
            .collect::<Vec<_>>()
    );
    check_triangles(
        "points_lines prim 0",
        mesh_of(&scene, 0, 0),
        &quad_xy(0.0, 0.0, 1.0, 1.0),
        &[0, 1, 2, 0, 2, 3],
        4,
    );
}

#[test]
fn a_scene_of_points_loads_empty() {
    let scene = load_asset("no_triangles.gltf");
    assert_eq!(scene.triangle_count(), 0);
    assert!(scene.geometry().triangles.is_empty());
}

#[test]
fn default_scene_is_framed_by_its_camera() {
    let scene = load_asset("default.glb");
    assert_eq!(scene.triangle_count(), 735);
    assert_eq!(scene.instances().len(), 5);
    let cam = scene.find_camera("default").expect("camera `default`");
    let GltfProjection::Perspective { yfov, aspect_ratio } = cam.projection else {
        panic!("the default camera is perspective");
    };
    assert!((yfov - 0.75).abs() < 1e-6);
    assert_eq!(aspect_ratio, Some(1.5));
    assert_rigid("default", cam.cam_to_world);
    // Every world vertex lies inside the camera's view (3:2), in front of it.
    let inv = cam.cam_to_world.inverse();
    let tan_v = (yfov / 2.0).tan();
    let g = scene.geometry();
    let mut inside = 0;
    for p in &g.positions {
        let c = inv.transform_point3(p.as_dvec3());
        assert!(c.z < 0.0, "vertex {p} is behind the camera");
        let (x, y) = (c.x / -c.z / (tan_v * 1.5), c.y / -c.z / tan_v);
        if x.abs() <= 1.0 && y.abs() <= 1.0 {
            inside += 1;
        }
    }
    // The ground plane's far corners may leave the frame; the objects may not.
    assert!(
        inside + 4 >= g.positions.len(),
        "{inside} of {} vertices in view",
        g.positions.len()
    );
    // Nested TRS: objects (0,0,0.3) > sphere (-1.4,0.8,1.0), scale 0.8
    let sphere = scene
        .instances()
        .iter()
        .find(|i| i.node == 0)
        .expect("sphere instance");
    let want = DMat4::from_scale_rotation_translation(
        DVec3::splat(0.8f32 as f64),
        DQuat::IDENTITY,
        DVec3::new(-1.4f32 as f64, 0.8f32 as f64, 1.0 + 0.3f32 as f64),
    );
    assert!(mat_close(sphere.world, want, 1e-6), "{:?}", sphere.world);
}

#[test]
fn broken_assets_fail_with_the_named_error() {
    let dir = assets().join("broken");
    let found = files_in(&dir);
    let listed: BTreeSet<String> = BROKEN.iter().map(|(n, _)| n.to_string()).collect();
    assert_eq!(found, listed, "assets/broken/ and BROKEN differ");
    let mut failures = Vec::new();
    for &(name, want) in BROKEN {
        let path = dir.join(name);
        match load(&path, &LoadOptions::default()) {
            Ok(s) => failures.push(format!(
                "{name}: loaded ({} triangles), expected {want:?}",
                s.triangle_count()
            )),
            Err(e) => {
                if let Err(msg) = errors::check(&path, &e, want) {
                    failures.push(msg);
                }
                if let Error::Buffer { index, uri, .. } = &e {
                    if *index != 0 {
                        failures.push(format!("{name}: buffer index {index}, expected 0"));
                    }
                    if name == "missing_bin.gltf" && uri != "missing_bin.bin" {
                        failures.push(format!("{name}: buffer uri {uri:?}"));
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn missing_files_and_directories_are_io_errors() {
    for path in [assets().join("does_not_exist.gltf"), assets()] {
        let e = load(&path, &LoadOptions::default()).expect_err("must fail");
        errors::check(&path, &e, Fail::Io).unwrap();
    }
}
