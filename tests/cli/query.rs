//! `tuvcast query` end to end: the three built modes' files and shapes on the bundled scene
//! (distances consistent with the closest points written: the same query), and the refusals
//! (bad shape, dtype, non-finite points, an even `--nsamples`), each with exit code 2, the file
//! named, and nothing written; `--occupancy` and the parity sign agree with each other.

use std::path::{Path, PathBuf};

use crate::common::cli::tuvcast;

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn scene() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/default.glb")
        .display()
        .to_string()
}

fn run(args: &[&str]) -> std::process::Output {
    tuvcast().args(args).output().unwrap()
}

/// An NPY file of any rank, read by npyz (tuvcast's own reader wants images).
fn npy<T: npyz::Deserialize>(path: &Path) -> (Vec<usize>, Vec<T>) {
    let bytes = std::fs::read(path).unwrap();
    let f = npyz::NpyFile::new(&bytes[..]).unwrap();
    let shape = f.shape().iter().map(|&s| s as usize).collect();
    (shape, f.into_vec().unwrap())
}

fn f32s(path: &Path) -> (Vec<usize>, Vec<f32>) {
    npy(path)
}

#[test]
fn query_writes_distances_closest_points_and_ids() {
    let dir = tmp("query_modes");
    let pts: Vec<f32> = vec![0.0, 0.0, 0.0, 3.0, 1.0, -2.0, 0.5, 40.0, 0.25];
    let p = dir.join("points.npy");
    std::fs::write(&p, tuvcast::io::encode_npy(&[3, 3], &pts).unwrap()).unwrap();
    let ps = p.display().to_string();
    let mut outs = Vec::new();
    for mode in ["--distance", "--signed-distance", "--closest"] {
        let o = dir.join(format!("{}.npy", &mode[2..]));
        let os = o.display().to_string();
        let r = run(&["query", &scene(), &ps, mode, "-o", &os, "--accel", "bvh"]);
        assert!(
            r.status.success(),
            "{mode}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        let (shape, _) = npy::<u32>(&dir.join(format!("{}_ids.npy", &mode[2..])));
        assert_eq!(shape, vec![3], "{mode}");
        outs.push(f32s(&o));
    }
    let (ds, d) = &outs[0];
    let (ss, s) = &outs[1];
    let (cs, c) = &outs[2];
    assert_eq!(
        (ds.as_slice(), ss.as_slice(), cs.as_slice()),
        (&[3][..], &[3][..], &[3, 3][..])
    );
    for i in 0..3 {
        assert_eq!(s[i].abs(), d[i], "point {i}: |signed| is the distance");
        let q = glam::Vec3::from_slice(&c[3 * i..3 * i + 3]);
        let p = glam::Vec3::from_slice(&pts[3 * i..3 * i + 3]);
        assert!(
            ((q - p).length() - d[i]).abs() <= 1e-5 * (1.0 + d[i]),
            "point {i}"
        );
    }
}

#[test]
fn query_refuses_bad_points_and_writes_nothing() {
    let dir = tmp("query_bad");
    let cases: [(&str, Vec<u8>, &str); 4] = [
        (
            "shape.npy",
            tuvcast::io::encode_npy(&[2, 2], &[0f32; 4]).unwrap(),
            "(N, 3)",
        ),
        (
            "dtype.npy",
            tuvcast::io::encode_npy(&[1, 3], &[0u32; 3]).unwrap(),
            "float32",
        ),
        (
            "nan.npy",
            tuvcast::io::encode_npy(&[2, 3], &[0.0, 0.0, 0.0, 1.0, f32::NAN, 0.0]).unwrap(),
            "point 1 is not finite",
        ),
        (
            "ok.npy",
            tuvcast::io::encode_npy(&[1, 3], &[0f32; 3]).unwrap(),
            "--nsamples must be odd",
        ),
    ];
    for (name, bytes, want) in cases {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        let o = dir.join(format!("out_{name}"));
        let mode = if name == "ok.npy" {
            "--occupancy"
        } else {
            "--distance"
        };
        let r = run(&[
            "query",
            &scene(),
            &p.display().to_string(),
            mode,
            "-o",
            &o.display().to_string(),
            "--nsamples",
            if name == "ok.npy" { "4" } else { "5" },
        ]);
        assert_eq!(r.status.code(), Some(2), "{name}");
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(err.contains(want), "{name}: {err}");
        if name != "ok.npy" {
            assert!(err.contains(name), "{name}: the file is named: {err}");
        }
        assert!(!o.exists(), "{name}: nothing written");
    }
}

/// `--occupancy` writes uint8 (N,) of 0/1, says how it decided, puts a point far outside
/// outside, and agrees point by point with `--signed-distance --sign occupancy` (the same
/// parity pass gives that sign), on every accel mode.
#[test]
fn query_occupancy_writes_u8_and_matches_the_parity_sign_on_every_accel() {
    let dir = tmp("query_occupancy");
    let mut pts: Vec<f32> = vec![1.0e3, 1.0e3, 1.0e3];
    for i in 0..64 {
        let f = i as f32 / 64.0;
        pts.extend([f * 2.0 - 1.0, (f * 7.0).sin(), (f * 5.0).cos() * 0.5]);
    }
    let n = pts.len() / 3;
    let p = dir.join("points.npy");
    std::fs::write(&p, tuvcast::io::encode_npy(&[n, 3], &pts).unwrap()).unwrap();
    let ps = p.display().to_string();
    for accel in ["none", "flat", "two-level"] {
        let o = dir.join(format!("occ_{accel}.npy"));
        let r = run(&[
            "query",
            &scene(),
            &ps,
            "--occupancy",
            "-o",
            &o.display().to_string(),
            "--accel",
            accel,
        ]);
        let out = String::from_utf8_lossy(&r.stdout);
        assert!(
            r.status.success(),
            "{accel}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        assert!(
            out.contains("crossing parity") || out.contains("a vote of 5 rays"),
            "{out}"
        );
        let (shape, inside) = npy::<u8>(&o);
        assert_eq!(shape, vec![n], "{accel}");
        assert!(inside.iter().all(|&i| i <= 1), "{accel}");
        assert_eq!(inside[0], 0, "{accel}: a point 1000 sizes away is outside");
        let s = dir.join(format!("sd_{accel}.npy"));
        let r = run(&[
            "query",
            &scene(),
            &ps,
            "--signed-distance",
            "--sign",
            "occupancy",
            "-o",
            &s.display().to_string(),
            "--accel",
            accel,
        ]);
        assert!(
            r.status.success(),
            "{accel}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        let (_, sd) = f32s(&s);
        for i in 0..n {
            assert_eq!(
                sd[i] < 0.0,
                inside[i] == 1,
                "{accel}: point {i}: {} vs {}",
                sd[i],
                inside[i]
            );
        }
    }
}
