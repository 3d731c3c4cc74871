//! The CLI end to end: `render` writes every file (NPY that numpy loads as-is, EXR that
//! round-trips, 16-bit PNGs, render.json), every camera option works, and bad input exits 2
//! with the file named and nothing written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use tuvcast::io::{read_exr, read_npy, read_png, NpyData};

const STANDARD: &[&str] = &[
    "t.npy",
    "z.npy",
    "uv.npy",
    "ids.npy",
    "mask.npy",
    "depth.exr",
    "bary.exr",
    "depth.png",
    "bary.png",
    "ids.png",
    "instance_ids.npy",
    "mesh_ids.npy",
    "primitive_ids.npy",
    "primitive_triangle_ids.npy",
    "instance.png",
    "render.json",
];

fn tuvcast(args: &[&str]) -> Output {
    crate::common::cli::tuvcast()
        .args(args)
        .output()
        .expect("run tuvcast")
}

fn asset(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets")
        .join(name)
        .display()
        .to_string()
}

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "exit {:?}\nstderr: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn json(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("render.json")).unwrap()).unwrap()
}

fn f32s(p: &Path) -> (Vec<usize>, Vec<f32>) {
    let a = read_npy(p).unwrap();
    match a.data {
        NpyData::F32(v) => (a.shape, v),
        _ => panic!("{}: not f32", p.display()),
    }
}

#[test]
fn default_scene_renders_every_output() {
    let dir = tmp("default");
    let d = dir.display().to_string();
    let out = tuvcast(&["render", "-o", &d, "--width", "64", "--height", "40"]);
    ok(&out);
    for f in STANDARD {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    // No temporary files are left next to the outputs.
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into())
        .collect();
    assert_eq!(names.len(), STANDARD.len(), "{names:?}");

    let meta = json(&dir);
    assert_eq!(meta["image"]["width"], 64);
    assert_eq!(meta["image"]["height"], 40);
    assert_eq!(meta["camera"]["projection"], "perspective");
    assert!(meta["scene_stats"]["triangles"].as_u64().unwrap() > 100);
    assert!(meta["adapter"].as_str().unwrap().len() > 3);

    let (shape, t) = f32s(&dir.join("t.npy"));
    assert_eq!(shape, vec![40, 64]);
    let hits = t.iter().filter(|x| x.is_finite()).count();
    assert_eq!(hits as u64, meta["hit_pixels"].as_u64().unwrap());
    assert!(hits > 500, "the default camera sees the scene: {hits} hits");
    let (uv_shape, _) = f32s(&dir.join("uv.npy"));
    assert_eq!(uv_shape, vec![40, 64, 2]);
    let ids = read_npy(&dir.join("ids.npy")).unwrap();
    let NpyData::U32(ids) = ids.data else {
        panic!("ids not u32")
    };
    let mask = read_npy(&dir.join("mask.npy")).unwrap();
    let NpyData::U8(mask) = mask.data else {
        panic!("mask not u8")
    };
    for i in 0..t.len() {
        assert_eq!(t[i].is_finite(), ids[i] != u32::MAX);
        assert_eq!(mask[i] == 1, ids[i] != u32::MAX);
    }

    // EXR round-trips the same floats, bit for bit.
    let exr = read_exr(&dir.join("depth.exr")).unwrap();
    let et = exr.channel("T").unwrap();
    assert_eq!(
        bytemuck::cast_slice::<f32, u32>(et),
        bytemuck::cast_slice::<f32, u32>(&t)
    );
    let (_, z) = f32s(&dir.join("z.npy"));
    assert_eq!(
        bytemuck::cast_slice::<f32, u32>(exr.channel("Z").unwrap()),
        bytemuck::cast_slice::<f32, u32>(&z)
    );
    for i in 0..t.len() {
        if t[i].is_finite() {
            assert!(
                z[i] > 0.0 && z[i] <= t[i] * (1.0 + 1e-6),
                "z {} vs t {}",
                z[i],
                t[i]
            );
        }
    }
    let png = read_png(&dir.join("depth.png")).unwrap();
    assert_eq!((png.width, png.height, png.bit_depth), (64, 40, 16));
}

#[test]
fn numpy_reads_the_arrays_as_is() {
    let dir = tmp("numpy");
    let d = dir.display().to_string();
    ok(&tuvcast(&[
        "render",
        &asset("triangle_asym.gltf"),
        "-o",
        &d,
        "--width",
        "32",
        "--height",
        "24",
    ]));
    let script = r#"
import numpy as np, sys
d = sys.argv[1]
t = np.load(d + "/t.npy"); z = np.load(d + "/z.npy"); uv = np.load(d + "/uv.npy")
ids = np.load(d + "/ids.npy"); m = np.load(d + "/mask.npy")
assert t.dtype == np.float32 and t.shape == (24, 32), (t.dtype, t.shape)
assert z.dtype == np.float32 and z.shape == (24, 32)
assert uv.dtype == np.float32 and uv.shape == (24, 32, 2)
assert ids.dtype == np.uint32 and ids.shape == (24, 32)
assert m.dtype == np.uint8 and m.shape == (24, 32)
hit = ids != 0xffffffff
assert hit.sum() > 20
assert (np.isfinite(t) == hit).all() and (m.astype(bool) == hit).all()
assert (np.isinf(t[~hit])).all() and (uv[~hit] == 0).all()
assert (uv[hit] >= 0).all() and (uv[hit].sum(axis=-1) <= 1 + 1e-6).all()
# One node drawing one one-triangle primitive: instance, mesh, primitive and triangle 0 on a hit.
for name in ["instance_ids", "mesh_ids", "primitive_ids", "primitive_triangle_ids"]:
    a = np.load(d + "/" + name + ".npy")
    assert a.dtype == np.uint32 and a.shape == (24, 32), (name, a.dtype, a.shape)
    assert (a[hit] == 0).all() and (a[~hit] == 0xffffffff).all(), name
print("numpy ok", int(hit.sum()))
"#;
    // scripts/test.sh sets TUVCAST_PYTHON to a python3 that has numpy (Debian's python3-numpy
    // on a stock Debian 12, whose python3 refuses `pip install`).
    let python = std::env::var("TUVCAST_PYTHON").unwrap_or_else(|_| "python3".into());
    let out = Command::new(&python)
        .arg("-c")
        .arg(script)
        .arg(&d)
        .output()
        .unwrap_or_else(|e| panic!("{python}: {e}"));
    assert!(
        out.status.success(),
        "numpy check failed (scripts/test.sh installs python3-numpy): {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn camera_options() {
    let scene = asset("triangle_asym.gltf");
    // Look-at.
    let dir = tmp("lookat");
    let d = dir.display().to_string();
    ok(&tuvcast(&[
        "render",
        &scene,
        "-o",
        &d,
        "--width",
        "40",
        "--height",
        "30",
        "--eye",
        "0.7,0.3,2",
        "--target",
        "0.7,0.3,0",
        "--vfov",
        "60",
    ]));
    let m = json(&dir);
    let k = &m["camera"]["K"];
    let fy = 15.0 / (30f64.to_radians()).tan();
    assert!((k[1][1].as_f64().unwrap() - fy).abs() < 1e-9);
    assert_eq!(k[0][2].as_f64().unwrap(), 19.5);
    assert_eq!(m["camera"]["cam_to_world"][2][3].as_f64().unwrap(), 2.0);
    assert!(m["hit_pixels"].as_u64().unwrap() > 100);

    // Intrinsics, reported back as K.
    let dir = tmp("intrinsics");
    let d = dir.display().to_string();
    ok(&tuvcast(&[
        "render",
        &scene,
        "-o",
        &d,
        "--width",
        "40",
        "--height",
        "30",
        "--eye",
        "0.7,0.3,2",
        "--intrinsics",
        "30,32,18.5,16",
    ]));
    let m = json(&dir);
    assert_eq!(
        m["camera"]["K"],
        serde_json::json!([[30.0, 0.0, 18.5], [0.0, 32.0, 16.0], [0.0, 0.0, 1.0]])
    );

    // Orthographic.
    let dir = tmp("ortho");
    let d = dir.display().to_string();
    ok(&tuvcast(&[
        "render",
        &scene,
        "-o",
        &d,
        "--width",
        "40",
        "--height",
        "20",
        "--eye",
        "0.7,0.3,2",
        "--target",
        "0.7,0.3,0",
        "--ortho",
        "1.5",
    ]));
    let m = json(&dir);
    assert_eq!(m["camera"]["projection"], "orthographic");
    assert_eq!(m["camera"]["params"]["view_height"].as_f64().unwrap(), 1.5);
    assert_eq!(m["camera"]["params"]["view_width"].as_f64().unwrap(), 3.0);
    let (_, t) = f32s(&dir.join("t.npy"));
    // Parallel rays onto the z = 0 plane from z = 2: every hit is at t = 2.
    assert!(t
        .iter()
        .filter(|x| x.is_finite())
        .all(|&x| (x - 2.0).abs() < 1e-6));

    // glTF cameras by name and by index give the same image.
    let cams = asset("cameras.gltf");
    let info = tuvcast(&["info", &cams, "--json"]);
    ok(&info);
    let v: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
    let name = v["cameras"][0]["name"].as_str().unwrap().to_string();
    let (a, b) = (tmp("cam_name"), tmp("cam_index"));
    ok(&tuvcast(&[
        "render",
        &cams,
        "-o",
        &a.display().to_string(),
        "--width",
        "24",
        "--height",
        "16",
        "--camera",
        &name,
    ]));
    ok(&tuvcast(&[
        "render",
        &cams,
        "-o",
        &b.display().to_string(),
        "--width",
        "24",
        "--height",
        "16",
        "--camera",
        "0",
    ]));
    assert_eq!(
        std::fs::read(a.join("t.npy")).unwrap(),
        std::fs::read(b.join("t.npy")).unwrap()
    );
    let out = tuvcast(&[
        "render",
        &cams,
        "-o",
        &tmp("cam_missing").display().to_string(),
        "--camera",
        "no-such-camera",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no-such-camera"));
}

#[test]
fn scene_without_triangles_renders_all_miss_with_a_warning() {
    let dir = tmp("empty");
    let out = tuvcast(&[
        "render",
        &asset("no_triangles.gltf"),
        "-o",
        &dir.display().to_string(),
        "--width",
        "8",
        "--height",
        "8",
    ]);
    ok(&out);
    assert!(String::from_utf8_lossy(&out.stderr)
        .to_lowercase()
        .contains("no triangles"));
    let (_, t) = f32s(&dir.join("t.npy"));
    assert!(t.iter().all(|x| x.is_infinite()));
}

#[test]
fn info_prints_counts_and_gpu_bytes() {
    let out = tuvcast(&["info", &asset("default.glb")]);
    ok(&out);
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(
        s.contains("triangles:") && s.contains("GPU bytes") && s.contains("mt97"),
        "{s}"
    );
}

/// Each bad input: exit code 2, the file named in the message, no panic, no output written.
#[test]
fn bad_input_exits_2_names_the_file_and_writes_nothing() {
    let broken = |n: &str| asset(&format!("broken/{n}"));
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["/no/such/file.glb".into()], "/no/such/file.glb"),
        (vec![broken("not_gltf.gltf")], "not_gltf.gltf"),
        (vec![broken("truncated.glb")], "truncated.glb"),
        (vec![broken("missing_bin.gltf")], "missing_bin.gltf"),
        (vec![broken("index_oob.gltf")], "index_oob.gltf"),
        (vec![broken("accessor_oob.gltf")], "accessor_oob.gltf"),
        (vec![broken("nan_position.gltf")], "nan_position.gltf"),
        (
            vec![broken("draco_required.gltf")],
            "KHR_draco_mesh_compression",
        ),
        (vec![broken("meshopt_required.gltf")], "meshopt"),
        (vec![broken("cycle.gltf")], "cycle"),
        (
            vec![asset("triangle_asym.gltf"), "--width".into(), "0".into()],
            "width",
        ),
        (
            vec![
                asset("triangle_asym.gltf"),
                "--width".into(),
                "100000".into(),
                "--height".into(),
                "4".into(),
            ],
            "100000",
        ),
        (
            vec![asset("triangle_asym.gltf"), "--vfov".into(), "0".into()],
            "--vfov",
        ),
        (
            vec![
                asset("triangle_asym.gltf"),
                "--eye".into(),
                "1,1,1".into(),
                "--target".into(),
                "1,1,1".into(),
            ],
            "zero length",
        ),
    ];
    for (i, (args, needle)) in cases.iter().enumerate() {
        let dir = tmp(&format!("bad{i}"));
        let d = dir.display().to_string();
        let mut a = vec!["render"];
        a.extend(args.iter().map(String::as_str));
        a.extend(["-o", &d]);
        let out = tuvcast(&a);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(needle),
            "{args:?}: message should mention {needle:?}: {err}"
        );
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(!dir.exists(), "{args:?}: output written");
    }
}

#[test]
fn rendering_over_an_earlier_output_replaces_it_whole() {
    let dir = tmp("replace");
    let d = dir.display().to_string();
    ok(&tuvcast(&[
        "render", "-o", &d, "--width", "16", "--height", "12",
    ]));
    let before = std::fs::read(dir.join("t.npy")).unwrap();
    // A failing render leaves the earlier files as they were.
    let out = tuvcast(&["render", &asset("broken/index_oob.gltf"), "-o", &d]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read(dir.join("t.npy")).unwrap(), before);
    // A good one replaces them.
    ok(&tuvcast(&[
        "render", "-o", &d, "--width", "20", "--height", "12",
    ]));
    assert_ne!(std::fs::read(dir.join("t.npy")).unwrap(), before);
}
