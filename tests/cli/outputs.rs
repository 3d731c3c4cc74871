//! `tuvcast render --outputs`: a subset writes exactly its files (and render.json lists
//! them), an unknown name exits 2 and writes nothing, and the parallel writer gives the same
//! bytes in every run.

use std::path::{Path, PathBuf};
use std::process::Output;

use tuvcast::io::{Outputs, RENDER_FILES};

fn tuvcast(args: &[&str]) -> Output {
    crate::common::cli::tuvcast()
        .args(args)
        .output()
        .expect("run tuvcast")
}

pub(crate) fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The file names in `dir`, sorted (hidden temporaries included, so none may be left).
fn names(dir: &Path) -> Vec<String> {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut v: Vec<String> = rd
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

pub(crate) fn render(dir: &Path, extra: &[&str]) -> Output {
    let d = dir.display().to_string();
    // The bundled default scene, pinned to the BVH so every run takes the same path.
    let mut args = vec![
        "render", "-o", &d, "--width", "40", "--height", "30", "--accel", "bvh",
    ];
    args.extend_from_slice(extra);
    tuvcast(&args)
}

pub(crate) fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "exit {:?}\nstderr: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_subset_writes_its_files_and_nothing_else() {
    for (list, want) in [
        ("t", vec!["t.npy"]),
        ("json,ids", vec!["ids.npy", "render.json"]),
        (
            "sources,mask",
            vec![
                "instance_ids.npy",
                "mask.npy",
                "mesh_ids.npy",
                "primitive_ids.npy",
                "primitive_triangle_ids.npy",
            ],
        ),
        (
            "exr,png,json",
            vec![
                "bary.exr",
                "bary.png",
                "depth.exr",
                "depth.png",
                "ids.png",
                "instance.png",
                "render.json",
            ],
        ),
    ] {
        let dir = tmp(&format!("outputs-{}", list.replace(',', "-")));
        ok(&render(&dir, &["--outputs", list]));
        assert_eq!(names(&dir), want, "--outputs {list}");
        if list.contains("json") {
            let meta: serde_json::Value =
                serde_json::from_slice(&std::fs::read(dir.join("render.json")).unwrap()).unwrap();
            let listed: Vec<String> = serde_json::from_value(meta["files"].clone()).unwrap();
            let mut listed_sorted = listed.clone();
            listed_sorted.sort();
            assert_eq!(listed_sorted, want, "render.json's files for {list}");
            let asked = Outputs::parse(list).unwrap();
            assert_eq!(listed, asked.files(), "in the writer's order");
        }
    }
    // The default is every file.
    let dir = tmp("outputs-default");
    ok(&render(&dir, &[]));
    let mut all: Vec<String> = RENDER_FILES.iter().map(|s| s.to_string()).collect();
    all.sort();
    assert_eq!(names(&dir), all);
}

#[test]
fn an_unknown_output_exits_2_and_writes_nothing() {
    let dir = tmp("outputs-unknown");
    let out = render(&dir, &["--outputs", "t,depth"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("unknown output \"depth\""), "{err}");
    assert!(
        err.contains("t, z, uv, ids, mask, exr, png, sources, json"),
        "{err}"
    );
    assert!(!dir.exists(), "no folder, no files");
}

#[test]
fn a_subset_leaves_the_other_files_of_an_earlier_render_alone() {
    let dir = tmp("outputs-over");
    ok(&render(&dir, &[]));
    let before = std::fs::read(dir.join("mask.npy")).unwrap();
    let d = dir.display().to_string();
    let small = [
        "render",
        "-o",
        &d,
        "--width",
        "20",
        "--height",
        "10",
        "--outputs",
        "t",
    ];
    ok(&tuvcast(&small));
    assert_eq!(std::fs::read(dir.join("mask.npy")).unwrap(), before);
    let t = tuvcast::io::read_npy(&dir.join("t.npy")).unwrap();
    assert_eq!(t.shape, vec![10, 20]);
}

/// Two renders of the same input give the same bytes in every file but render.json (whose
/// timings differ), although the files are encoded in parallel.
#[test]
fn every_file_is_the_same_bytes_in_every_run() {
    let (a, b) = (tmp("outputs-run-a"), tmp("outputs-run-b"));
    ok(&render(&a, &[]));
    ok(&render(&b, &[]));
    assert_eq!(names(&a), names(&b));
    for name in names(&a).iter().filter(|n| *n != "render.json") {
        let (x, y) = (
            std::fs::read(a.join(name)).unwrap(),
            std::fs::read(b.join(name)).unwrap(),
        );
        assert!(x == y, "{name} differs between two runs");
    }
}

/// The help text names every group with its files, as `OUTPUT_GROUPS` holds them (the help is
/// written by hand, so this keeps the two together).
#[test]
fn the_help_names_every_group_and_its_files() {
    let out = tuvcast(&["render", "--help"]);
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout)
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    for g in tuvcast::io::OUTPUT_GROUPS {
        let want = format!("{} ({})", g.name, g.files.join(", "));
        assert!(help.contains(&want), "help lacks {want:?}:\n{help}");
    }
}
