//! `tuvcast render --cameras FILE` end to end: the stacked arrays hold, view by view, exactly
//! what a single render of that camera writes (the same kernels: bit for bit), the images come
//! per view, render.json lists every camera, `--outputs` still chooses the files; and bad
//! camera files (not JSON, not a list, an unknown key, conflicting keys, mixed sizes, an
//! unknown glTF camera) exit 2 naming the file and the entry, and write nothing.

use std::path::Path;

// The render folder tests' helpers: the bundled scene at 40x30 on the flat BVH (pinned).
use crate::outputs::{ok, render, tmp};

/// Three cameras in three forms: the command line's own (an empty entry), a look-at with its
/// own vertical field of view, and pinhole intrinsics at a look-at pose.
const CAMERAS: &str = r#"[
  {},
  {"eye": [2.5, 1.5, 3.0], "vfov": 40},
  {"eye": [-2.0, 2.0, 2.5], "target": [0, 0, 0], "intrinsics": [40, 40, 19.5, 14.5]}
]"#;

/// The same three on the command line, for the single renders.
const SINGLE: [&[&str]; 3] = [
    &[],
    &["--eye", "2.5,1.5,3.0", "--vfov", "40"],
    &[
        "--eye",
        "-2.0,2.0,2.5",
        "--target",
        "0,0,0",
        "--intrinsics",
        "40,40,19.5,14.5",
    ],
];

/// An NPY file's header (its dict, as text) and its data bytes (version 1 files: a 2-byte
/// header length at byte 8, what tuvcast writes).
fn npy_parts(path: &Path) -> (String, Vec<u8>) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..8], b"\x93NUMPY\x01\x00", "{path:?}");
    let end = 10 + u16::from_le_bytes([b[8], b[9]]) as usize;
    (
        String::from_utf8_lossy(&b[10..end]).into_owned(),
        b[end..].to_vec(),
    )
}

#[test]
fn stacked_arrays_hold_each_single_render_and_images_come_per_view() {
    let dir = tmp("views_many");
    let file = dir.with_extension("json");
    std::fs::write(&file, CAMERAS).unwrap();
    let f = file.display().to_string();
    ok(&render(&dir, &["--cameras", &f]));
    for (k, extra) in SINGLE.iter().enumerate() {
        let one = tmp(&format!("views_single_{k}"));
        ok(&render(&one, extra));
        for name in [
            "t.npy",
            "z.npy",
            "uv.npy",
            "ids.npy",
            "mask.npy",
            "mesh_ids.npy",
        ] {
            let (head, stacked) = npy_parts(&dir.join(name));
            let (one_head, single) = npy_parts(&one.join(name));
            let shape = |h: &str| {
                let from = &h[h.find("'shape': (").unwrap() + 10..];
                from[..from.find(')').unwrap()].to_string()
            };
            assert_eq!(shape(&head), format!("3, {}", shape(&one_head)), "{name}");
            let n = single.len();
            assert!(
                stacked[k * n..(k + 1) * n] == single[..],
                "{name}, view {k}"
            );
        }
        for name in ["depth.exr", "bary.png", "instance.png"] {
            let per = std::fs::read(dir.join(format!("view_{k:03}_{name}"))).unwrap();
            assert!(
                per == std::fs::read(one.join(name)).unwrap(),
                "{name}, view {k}"
            );
        }
    }
    let meta: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("render.json")).unwrap()).unwrap();
    assert_eq!(meta["views"], 3);
    assert_eq!(meta["cameras"].as_array().unwrap().len(), 3);
    assert_eq!(meta["image"]["height"], 30);
    let files = meta["files"].as_array().unwrap();
    assert!(files.iter().any(|f| f == "view_002_ids.png"), "{files:?}");
}

#[test]
fn outputs_still_choose_the_files_of_many_views() {
    let dir = tmp("views_outputs");
    let file = dir.with_extension("json");
    std::fs::write(&file, CAMERAS).unwrap();
    let f = file.display().to_string();
    ok(&render(&dir, &["--cameras", &f, "--outputs", "t,png"]));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut want = vec!["t.npy".to_string()];
    for k in 0..3 {
        for n in ["bary.png", "depth.png", "ids.png", "instance.png"] {
            want.push(format!("view_{k:03}_{n}"));
        }
    }
    want.sort();
    assert_eq!(names, want);
}

#[test]
fn bad_camera_files_exit_2_name_the_file_and_entry_and_write_nothing() {
    let cases: [(&str, &str, &[&str]); 7] = [
        ("not_json", "[{]", &["not a JSON list"]),
        ("not_list", r#"{"eye": [1, 2, 3]}"#, &["not a JSON list"]),
        ("empty", "[]", &["empty"]),
        (
            "unknown_key",
            r#"[{}, {"eyes": [1, 2, 3]}]"#,
            &["camera 1", "eyes"],
        ),
        (
            "conflict",
            r#"[{"intrinsics": [1, 1, 1, 1], "vfov": 30}]"#,
            &["camera 0", "intrinsics", "vfov"],
        ),
        (
            "sizes",
            r#"[{}, {}, {"width": 41}]"#,
            &["camera 2", "41x30", "40x30"],
        ),
        (
            "no_gltf_camera",
            r#"[{"camera": "nope"}]"#,
            &["camera 0", "nope"],
        ),
    ];
    for (name, text, needles) in cases {
        let dir = tmp(&format!("views_bad_{name}"));
        let file = dir.with_extension("json");
        std::fs::write(&file, text).unwrap();
        let o = render(&dir, &["--cameras", &file.display().to_string()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(&*file.display().to_string()), "{name}: {err}");
        for n in needles {
            assert!(err.contains(n), "{name}: no {n:?} in {err}");
        }
        assert!(!dir.exists(), "{name}: wrote {dir:?}");
    }
}
