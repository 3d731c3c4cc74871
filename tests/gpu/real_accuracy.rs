//! The default method against `mt-f64` on real files nobody here wrote (issue 10): every
//! Asset Generator `Positive/` file (all valid) that loads with triangles, through its framing
//! camera on the default path, as it is and scaled by 2^-10 (a model about a millimetre
//! across). The default must agree with the f64 reference on every pixel's hit mask and triangle
//! id at both scales; `mt97`, whose fixed epsilon drops small triangles, must not (the finding
//! the default fixes). `tuvcast bench methods` charts the same over more files. GPU tests fail,
//! not skip, without an adapter.

use std::path::{Path, PathBuf};

use tuvcast::{Camera, Frame, Geometry, Method, RayCasterOptions, Renderer, MISS_ID};

const W: u32 = 48;
const H: u32 = 36;

fn files() -> Vec<PathBuf> {
    let root =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/conformance/asset-generator/Positive");
    let mut out = Vec::new();
    for group in std::fs::read_dir(&root).unwrap() {
        let group = group.unwrap().path();
        if !group.is_dir() {
            continue;
        }
        for f in std::fs::read_dir(&group).unwrap() {
            let f = f.unwrap().path();
            if matches!(f.extension().and_then(|e| e.to_str()), Some("gltf" | "glb")) {
                out.push(f);
            }
        }
    }
    out.sort();
    out
}

/// The scenes that load with triangles, each as it is and scaled by 2^-10, with its camera.
fn scenes() -> Vec<(String, Geometry, Camera)> {
    let mut v = Vec::new();
    for f in files() {
        let Ok(s) = tuvcast::load(&f, &Default::default()) else {
            continue;
        };
        let g = s.geometry();
        if g.triangle_count() == 0 {
            continue;
        }
        for k in [0, -10] {
            let sc = 2f32.powi(k);
            let g = Geometry::new(
                g.positions.iter().map(|p| *p * sc).collect(),
                g.triangles.clone(),
            );
            let cam = Camera::framing(&g.bounds(), W, H).unwrap();
            v.push((format!("{} at 2^{k}", f.display()), g, cam));
        }
    }
    v
}

fn render_all(method: Method, scenes: &[(String, Geometry, Camera)]) -> Vec<Frame> {
    let mut r =
        Renderer::new(RayCasterOptions::default().with_method(method)).unwrap_or_else(|e| {
            panic!("cannot create the renderer (GPU tests fail, not skip, without an adapter): {e}")
        });
    scenes
        .iter()
        .map(|(_, g, cam)| {
            let s = r.upload(g).unwrap();
            r.render(&s, cam, &Default::default()).unwrap()
        })
        .collect()
}

/// (pixels whose mask differs, pixels both hit on different triangles) per scene.
fn diffs(a: &[Frame], b: &[Frame]) -> Vec<(usize, usize)> {
    a.iter()
        .zip(b)
        .map(|(f, e)| {
            let mask = f
                .ids
                .iter()
                .zip(&e.ids)
                .filter(|(x, y)| (**x == MISS_ID) != (**y == MISS_ID))
                .count();
            let ids = f
                .ids
                .iter()
                .zip(&e.ids)
                .filter(|(x, y)| **x != MISS_ID && **y != MISS_ID && x != y)
                .count();
            (mask, ids)
        })
        .collect()
}

#[test]
fn the_default_agrees_with_mt_f64_on_real_files_at_any_scale() {
    let scenes = scenes();
    assert!(scenes.len() >= 200, "only {} scenes", scenes.len());
    let reference = render_all(Method::MtF64, &scenes);
    let hits: usize = reference.iter().map(|f| f.hit_count()).sum();
    assert!(hits > 0);
    let default = diffs(&render_all(Method::default(), &scenes), &reference);
    for ((name, _, _), (mask, ids)) in scenes.iter().zip(&default) {
        assert_eq!(
            (mask, ids),
            (&0, &0),
            "{name}: mask / id pixels differ from mt-f64"
        );
    }
    // MT97 loses most of the millimetre scenes (measured on lavapipe: 63,590 of the 136,216
    // reference hits of both scales differ, nearly all of the 2^-10 half).
    let mt97 = diffs(&render_all(Method::Mt97, &scenes), &reference);
    let lost: usize = mt97.iter().map(|d| d.0).sum();
    eprintln!(
        "{} scenes, {hits} reference hits; mt97 differs on {lost}",
        scenes.len()
    );
    assert!(
        lost * 5 > hits * 2,
        "mt97 lost only {lost} of {hits} pixels"
    );
}
