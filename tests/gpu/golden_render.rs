//! Golden images: small renders of scenes from `assets/` compared with references committed in
//! `tests/golden/<name>/` (`t.npy`, `uv.npy`, `ids.npy`), headless on lavapipe.
//!
//! The references were blessed on lavapipe, Mesa 25.0.7 (LLVM 15), with
//! `WGPU_ADAPTER_NAME=llvmpipe TUVCAST_BLESS=1 cargo test --test gpu golden_render::`.
//!
//! Each test first renders twice and asserts the two renders are **bit-identical** (the pass is
//! deterministic: a fixed nearest-hit order, no atomics, no races), then compares with the
//! reference under [`TOLERANCES`]:
//!
//! - `t` and `(u, v)`: `|a − e| ≤ 1e-5` or `|a − e| ≤ 1e-5·|e|` per pixel (the defaults of
//!   `tuvcast diff`). On the blessing machine the renders are bit-identical; the slack is for
//!   other drivers or LLVM versions that round or contract (`fma`) the f32 arithmetic
//!   differently, a few ulps.
//! - **Silhouette allowance**: up to `max(2, 0.2 % of the pixels)` pixels (12 of 96×64) may
//!   flip between hit and miss or change triangle id. Those are rays passing within a few ulps
//!   of a triangle edge, where a different rounding legitimately lands on the other side; a
//!   real regression moves whole edges (tens of pixels) or values (every pixel).
//!
//! On a mismatch the harness writes the actual frame and heat maps under
//! `target/golden-failures/` (see tests/common/golden.rs).

use crate::common;

use common::golden::check_golden;
use glam::DVec3;
use tuvcast::diff::Tolerances;
use tuvcast::{Camera, Frame, Projection, RenderOptions, Renderer};

const TOLERANCES: Tolerances = Tolerances::exact()
    .with_max_abs(1e-5)
    .with_max_rel(1e-5)
    .with_max_mismatched_ids(2)
    .with_max_mismatched_fraction(0.002)
    .with_preview_max_abs(1.0 / 256.0);

fn load(name: &str) -> tuvcast::Scene {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets")
        .join(name);
    tuvcast::load(&p, &Default::default()).unwrap()
}

/// Renders twice, asserts bit-identical, compares with the golden.
fn golden(name: &str, scene: &tuvcast::Scene, camera: &Camera) {
    golden_as(|_| name.to_string(), scene, camera)
}

/// [`golden`] with the reference named from the renderer's device (its mirror rounding).
fn golden_as(name: impl Fn(&Renderer) -> String, scene: &tuvcast::Scene, camera: &Camera) {
    let mut r = Renderer::new(Default::default()).unwrap_or_else(|e| {
        panic!("cannot create the renderer (GPU tests fail, not skip, without an adapter): {e}")
    });
    let name = &name(&r);
    let s = r.upload(&scene.geometry()).unwrap();
    let a = r.render(&s, camera, &RenderOptions::default()).unwrap();
    let b = r.render(&s, camera, &RenderOptions::default()).unwrap();
    assert_identical(name, &a, &b);
    assert!(a.hit_count() > 0, "{name}: nothing in view");
    check_golden(name, &a, &TOLERANCES);
}

fn assert_identical(name: &str, a: &Frame, b: &Frame) {
    let bits = |f: &Frame| {
        let mut v: Vec<u32> = bytemuck::cast_slice(&f.t).to_vec();
        v.extend(bytemuck::cast_slice::<[f32; 2], u32>(&f.uv));
        v.extend(&f.ids);
        v
    };
    assert!(
        bits(a) == bits(b),
        "{name}: two renders of the same input differ"
    );
}

fn scene_camera(scene: &tuvcast::Scene, w: u32, h: u32) -> Camera {
    let c = scene.cameras().first().expect("the asset has a camera");
    Camera::new(w, h, c.projection.fit(w, h), c.cam_to_world).unwrap()
}

#[test]
fn golden_default_glb_with_its_camera() {
    let scene = load("default.glb");
    // Per rounding: on Mesa 26 (native fma) 2 near-edge pixels' u, v differ from Mesa 25's by
    // up to 1.3e-5 (beyond the 1e-5 tolerance), ids and t within it; each driver's frame is
    // still bit-identical run to run.
    let camera = scene_camera(&scene, 96, 64);
    golden_as(
        |r| {
            let arith = tuvcast::lab::stability::device_arith(r.device(), r.queue()).unwrap();
            common::golden::per_rounding("default_96x64", arith)
        },
        &scene,
        &camera,
    );
}

#[test]
fn golden_triangle_asym_with_its_camera() {
    let scene = load("triangle_asym.gltf");
    golden("triangle_asym_64x64", &scene, &scene_camera(&scene, 64, 64));
}

#[test]
fn golden_transforms_orthographic() {
    let scene = load("transforms.gltf");
    let b = scene.bounds();
    let c = b.center();
    let c2w = tuvcast::look_at(c + DVec3::new(0.0, 0.0, b.diagonal() + 1.0), c, DVec3::Y).unwrap();
    let size = (b.max - b.min).max_element() * 1.1;
    let camera = Camera::new(
        80,
        60,
        Projection::Orthographic {
            width: size * 80.0 / 60.0,
            height: size,
        },
        c2w,
    )
    .unwrap();
    golden("transforms_ortho_80x60", &scene, &camera);
}

#[test]
fn golden_cameras_gltf_node_camera() {
    // The unnamed camera on node `nodecam`, at (3, 3, 3) looking at the origin.
    let scene = load("cameras.gltf");
    let cam = scene
        .find_camera("nodecam")
        .expect("cameras.gltf has a camera on node `nodecam`");
    let camera = Camera::new(64, 48, cam.projection.fit(64, 48), cam.cam_to_world).unwrap();
    golden("cameras_nodecam_64x48", &scene, &camera);
}

#[test]
fn silhouette_allowance_is_as_documented() {
    assert_eq!(TOLERANCES.allowance(96 * 64), 12);
    assert_eq!(TOLERANCES.allowance(64 * 48), 6);
    assert_eq!(TOLERANCES.allowance(10), 2);
    TOLERANCES.validate().unwrap();
}
