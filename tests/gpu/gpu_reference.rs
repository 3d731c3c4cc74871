//! GPU against the f64 CPU reference, per pixel, on several scenes (lavapipe in CI).
//!
//! Tolerances, and why:
//! - hit masks and ids agree exactly, except at pixels whose ray passes within
//!   `EDGE_REL × (t + |origin|)` of a triangle boundary: there the f32 ray (rounded direction,
//!   rounded vertex differences) can land on either side, which is correct behaviour;
//! - t: relative error ≤ 1e-5 (f32 carries ~6e-8; MT's divisions and the f32 ray direction
//!   add a few ulps, well inside this);
//! - (u, v): absolute error ≤ 1e-4.
//!
//! Every reference test runs the default method on BOTH paths, pinned: the chunked triangle
//! list (`Accel::None`) and the BVH (`Accel::Bvh`), and asserts that the two agree bit for bit
//! (the BVH's promise). `scripts/test.sh` runs these on Debian 12's stock Mesa 22.3 as well.

use glam::{DMat4, DVec3, Vec3};
use tuvcast::lab::reference::ReferenceFrame;
use tuvcast::{Accel, Camera, Frame, Geometry, Method, RenderOptions, Renderer, MISS_ID};

const EDGE_REL: f64 = 2e-6;

/// The two paths every test here runs.
const PATHS: [Accel; 2] = [Accel::None, Accel::Bvh];

fn renderer(accel: Accel) -> Renderer {
    crate::common::gpu::renderer(Method::default(), accel)
}

/// Renders `geom` on every path of [`PATHS`], asserts that they agree bit for bit, and returns
/// the list's frame.
fn render_paths(geom: &Geometry, camera: &Camera, opts: &RenderOptions) -> Frame {
    let frames: Vec<Frame> = PATHS
        .iter()
        .map(|&accel| {
            let mut r = renderer(accel);
            let scene = r.upload(geom).unwrap();
            r.render(&scene, camera, opts).unwrap()
        })
        .collect();
    for (accel, f) in PATHS.iter().zip(&frames).skip(1) {
        let a = &frames[0];
        assert_eq!(a.ids, f.ids, "{accel:?}: ids differ from the list's");
        assert_eq!(
            bytemuck::cast_slice::<f32, u32>(&a.t),
            bytemuck::cast_slice::<f32, u32>(&f.t),
            "{accel:?}: t differs from the list's"
        );
        assert_eq!(a.uv, f.uv, "{accel:?}: uv differs from the list's");
    }
    frames.into_iter().next().unwrap()
}

struct Check {
    compared: usize,
    excluded: usize,
    hits: usize,
}

fn compare(gpu: &Frame, reference: &ReferenceFrame) -> Check {
    let mut c = Check {
        compared: 0,
        excluded: 0,
        hits: 0,
    };
    for i in 0..gpu.pixel_count() {
        if reference.near_edge[i] {
            c.excluded += 1;
            continue;
        }
        c.compared += 1;
        let (col, row) = (i as u32 % gpu.width, i as u32 / gpu.width);
        match reference.hits[i] {
            None => assert_eq!(
                gpu.ids[i], MISS_ID,
                "pixel ({col},{row}): GPU hit {} but the reference misses",
                gpu.ids[i]
            ),
            Some(h) => {
                c.hits += 1;
                assert_eq!(gpu.ids[i], h.id, "pixel ({col},{row}): id");
                let rel = (gpu.t[i] as f64 - h.t).abs() / h.t.abs().max(1e-30);
                assert!(
                    rel <= 1e-5,
                    "pixel ({col},{row}): t {} vs {} (rel {rel:e})",
                    gpu.t[i],
                    h.t
                );
                let [u, v] = gpu.uv[i];
                assert!(
                    (u as f64 - h.u).abs() <= 1e-4 && (v as f64 - h.v).abs() <= 1e-4,
                    "pixel ({col},{row}): uv ({u},{v}) vs ({},{})",
                    h.u,
                    h.v
                );
            }
        }
    }
    c
}

fn run(geom: &Geometry, camera: &Camera) -> Check {
    let gpu = render_paths(geom, camera, &RenderOptions::default());
    let reference = ReferenceFrame::render(geom, camera, 0.0, f64::INFINITY, EDGE_REL);
    let c = compare(&gpu, &reference);
    assert!(
        c.excluded <= (gpu.pixel_count() / 20).max(2),
        "too many edge pixels excluded: {}",
        c.excluded
    );
    c
}

fn cam(w: u32, h: u32, eye: DVec3, target: DVec3, vfov: f64) -> Camera {
    let c2w = tuvcast::look_at(eye, target, DVec3::Y).unwrap();
    Camera::perspective_vfov(w, h, vfov, c2w).unwrap()
}

#[test]
fn asymmetric_triangle_pins_u_v_order_on_list_and_bvh() {
    // A at the origin, B far along x, C near along y: u grows toward B, v toward C.
    let g = Geometry::new(
        vec![
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2]],
    );
    let camera = cam(
        64,
        48,
        DVec3::new(0.7, 0.3, 1.6),
        DVec3::new(0.7, 0.3, 0.0),
        60.0,
    );
    let c = run(&g, &camera);
    assert!(
        c.hits > 200,
        "the triangle should cover many pixels, got {}",
        c.hits
    );

    // And directly: the pixel whose ray points at P = 0.5A + 0.25B + 0.25C must read u≈0.25, v≈0.25.
    let p = DVec3::new(0.5, 0.25, 0.0);
    let ortho = Camera::new(
        1,
        1,
        tuvcast::Projection::Orthographic {
            width: 1e-3,
            height: 1e-3,
        },
        DMat4::from_translation(p + DVec3::Z),
    )
    .unwrap();
    let f = render_paths(&g, &ortho, &RenderOptions::default());
    assert_eq!(f.ids[0], 0);
    assert!(
        (f.uv[0][0] - 0.25).abs() < 1e-6 && (f.uv[0][1] - 0.25).abs() < 1e-6,
        "uv {:?}",
        f.uv[0]
    );
    assert!((f.t[0] - 1.0).abs() < 1e-6);
}

fn soup(n: usize, seed: u64, size: f32) -> Geometry {
    tuvcast::procedural::random_soup(n, seed, size)
}

fn icosphere(subdiv: u32) -> Geometry {
    tuvcast::procedural::icosphere(subdiv)
}

#[test]
fn random_soup_overlapping_triangles_on_list_and_bvh() {
    let g = soup(300, 7, 0.6);
    let camera = cam(48, 40, DVec3::new(0.3, 0.4, 3.5), DVec3::ZERO, 50.0);
    let c = run(&g, &camera);
    assert!(c.hits > 500, "hits {}", c.hits);
}

#[test]
fn closed_icosphere_perspective_and_orthographic_on_list_and_bvh() {
    let g = icosphere(2);
    let camera = cam(48, 48, DVec3::new(1.5, 1.0, 2.5), DVec3::ZERO, 45.0);
    let c = run(&g, &camera);
    assert!(c.hits > 400, "hits {}", c.hits);
    let c2w = tuvcast::look_at(DVec3::new(0.0, 0.0, 4.0), DVec3::ZERO, DVec3::Y).unwrap();
    let ortho = Camera::new(
        40,
        30,
        tuvcast::Projection::Orthographic {
            width: 2.6,
            height: 1.95,
        },
        c2w,
    )
    .unwrap();
    let c = run(&g, &ortho);
    assert!(c.hits > 500, "hits {}", c.hits);
}

#[test]
fn intrinsics_camera_off_centre_on_list_and_bvh() {
    let g = icosphere(1);
    let c2w = tuvcast::look_at(DVec3::new(0.0, 0.5, 3.0), DVec3::ZERO, DVec3::Y).unwrap();
    let k = tuvcast::Projection::Perspective {
        fx: 40.0,
        fy: 46.0,
        cx: 20.5,
        cy: 13.0,
    };
    let camera = Camera::new(50, 30, k, c2w).unwrap();
    let c = run(&g, &camera);
    assert!(c.hits > 300, "hits {}", c.hits);
}

#[test]
fn assimp_sample_model_on_list_and_bvh() {
    let path =
        std::path::Path::new("/usr/share/assimp/models/glTF2/BoxTextured-glTF/BoxTextured.gltf");
    assert!(
        path.exists(),
        "{} missing: run scripts/setup-lavapipe.sh --test-models",
        path.display()
    );
    let scene = tuvcast::load(path, &Default::default()).unwrap();
    let g = scene.geometry();
    let camera = Camera::framing(&g.bounds(), 48, 36).unwrap();
    let c = run(&g, &camera);
    assert!(c.hits > 300, "hits {}", c.hits);
}

/// Many tiles and chunks (forced tiny) give bit-identical images to a single dispatch.
#[test]
fn list_tiles_and_chunks_do_not_change_the_answer() {
    let g = soup(500, 3, 0.5);
    let camera = cam(70, 45, DVec3::new(0.0, 0.0, 3.0), DVec3::ZERO, 60.0);
    let mut whole = Renderer::new(
        tuvcast::RayCasterOptions::default().with_max_tests_per_dispatch(u64::MAX / 2),
    )
    .unwrap()
    .with_upload_options(tuvcast::UploadOptions::with_accel(tuvcast::Accel::None));
    let s = whole.upload(&g).unwrap();
    let a = whole
        .render(&s, &camera, &RenderOptions::default())
        .unwrap();
    assert_eq!(whole.last_stats().dispatches, 2, "one cast and one resolve");
    let mut split = Renderer::new(
        tuvcast::RayCasterOptions::default()
            .with_max_chunk(37)
            .with_max_tests_per_dispatch(64 * 37),
    )
    .unwrap()
    .with_upload_options(tuvcast::UploadOptions::with_accel(tuvcast::Accel::None));
    split.set_tests_per_submit(100_000);
    let s2 = split.upload(&g).unwrap();
    let b = split
        .render(&s2, &camera, &RenderOptions::default())
        .unwrap();
    assert!(split.last_stats().dispatches > 100 && split.last_stats().submissions > 3);
    assert_eq!(a.ids, b.ids);
    assert_eq!(
        bytemuck::cast_slice::<f32, u32>(&a.t),
        bytemuck::cast_slice::<f32, u32>(&b.t)
    );
    assert_eq!(a.uv, b.uv);
}

/// Mesa 22.3 lavapipe ends an invocation after 65,535 loop iterations. With 70,000 triangles
/// of which only the last is visible, an unchunked loop would return all misses.
#[test]
fn last_of_seventy_thousand_triangles_is_tested_on_list_and_bvh() {
    let n = 70_000u32;
    let g = tuvcast::procedural::last_one_visible(n);
    let camera = cam(16, 16, DVec3::new(0.0, 0.0, 3.0), DVec3::ZERO, 40.0);
    // The list's chunks and the BVH's walk are what is under test.
    let f = render_paths(&g, &camera, &RenderOptions::default());
    let hits = f.ids.iter().filter(|&&i| i == n - 1).count();
    assert!(hits > 50, "only {hits} pixels hit the last triangle");
    assert!(f.ids.iter().all(|&i| i == n - 1 || i == MISS_ID));
}

#[test]
fn chunks_at_or_above_the_old_lavapipe_limit_are_refused() {
    let ctx = tuvcast::GpuContext::new().unwrap();
    let e = tuvcast::RayCaster::new(
        &ctx.device,
        tuvcast::RayCasterOptions::default().with_max_chunk(65_535),
    );
    assert!(e.is_err());
}

#[test]
fn same_input_gives_bit_identical_output_on_list_and_bvh() {
    let g = icosphere(3);
    let camera = cam(64, 48, DVec3::new(1.0, 1.2, 2.0), DVec3::ZERO, 50.0);
    for accel in PATHS {
        let mut r = renderer(accel);
        let s = r.upload(&g).unwrap();
        let a = r.render(&s, &camera, &RenderOptions::default()).unwrap();
        let b = r.render(&s, &camera, &RenderOptions::default()).unwrap();
        let mut r2 = renderer(accel);
        let s2 = r2.upload(&g).unwrap();
        let c = r2.render(&s2, &camera, &RenderOptions::default()).unwrap();
        for f in [&b, &c] {
            assert_eq!(
                bytemuck::cast_slice::<f32, u32>(&a.t),
                bytemuck::cast_slice::<f32, u32>(&f.t),
                "{accel:?}"
            );
            assert_eq!(a.ids, f.ids, "{accel:?}");
            assert_eq!(a.uv, f.uv, "{accel:?}");
        }
    }
}

#[test]
fn t_min_keeps_a_surface_from_hitting_itself_on_list_and_bvh() {
    // A ray that starts exactly on a triangle: with t_min = 1e-4 it passes through to the one behind.
    let g = Geometry::new(
        vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(-1.0, -1.0, -1.0),
            Vec3::new(1.0, -1.0, -1.0),
            Vec3::new(0.0, 1.0, -1.0),
        ],
        vec![[0, 1, 2], [3, 4, 5]],
    );
    let c2w = DMat4::from_translation(DVec3::new(0.0, 0.0, 0.0));
    let ortho = Camera::new(
        4,
        4,
        tuvcast::Projection::Orthographic {
            width: 0.2,
            height: 0.2,
        },
        c2w,
    )
    .unwrap();
    let f = render_paths(&g, &ortho, &RenderOptions::default().with_t_min(1e-4));
    assert!(f.ids.iter().all(|&i| i == 1), "{:?}", f.ids);
    let f = render_paths(&g, &ortho, &RenderOptions::default().with_t_max(0.5));
    assert!(f.ids.iter().all(|&i| i == MISS_ID || i == 0), "{:?}", f.ids);
}

/// Readback strips wgpu's 256-byte row padding for any width (widths whose rows are and are
/// not multiples of 256 bytes).
#[test]
fn any_image_width_reads_back_correctly_on_list_and_bvh() {
    let g = icosphere(1);
    for (w, h) in [(1, 1), (7, 3), (33, 5), (64, 2), (65, 9), (129, 4)] {
        let camera = cam(w, h, DVec3::new(0.0, 0.0, 3.0), DVec3::ZERO, 60.0);
        run(&g, &camera);
    }
}

/// Loaded scenes with node transforms (TRS, matrix, mirrored instances) against the reference,
/// through their own glTF cameras, and ids mapped back to glTF.
#[test]
fn loaded_assets_through_their_cameras_on_list_and_bvh() {
    for name in [
        "default.glb",
        "transforms.gltf",
        "triangle_asym.gltf",
        "quantized.gltf",
        "strip.gltf",
    ] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("assets")
            .join(name);
        let scene = tuvcast::load(&path, &Default::default()).unwrap();
        let g = scene.geometry();
        let camera = match scene.cameras().first() {
            Some(c) => Camera::new(40, 30, c.projection.fit(40, 30), c.cam_to_world).unwrap(),
            None => Camera::framing(&g.bounds(), 40, 30).unwrap(),
        };
        let gpu = render_paths(&g, &camera, &RenderOptions::default());
        let reference = ReferenceFrame::render(&g, &camera, 0.0, f64::INFINITY, EDGE_REL);
        let c = compare(&gpu, &reference);
        assert!(c.hits > 5, "{name}: {} hits", c.hits);
        for &id in gpu.ids.iter().filter(|&&i| i != MISS_ID) {
            let src = scene
                .triangle_source(id)
                .unwrap_or_else(|| panic!("{name}: id {id} maps to nothing"));
            let inst = scene
                .instances()
                .iter()
                .find(|i| {
                    i.node == src.node
                        && (
                            scene.meshes()[i.mesh].gltf_mesh,
                            scene.meshes()[i.mesh].primitive,
                        ) == (src.mesh, src.primitive)
                })
                .unwrap();
            let mesh = &scene.meshes()[inst.mesh];
            let local = mesh.triangles[src.triangle as usize];
            let world = local.map(|k| {
                inst.world
                    .transform_point3(mesh.positions[k as usize].as_dvec3())
                    .as_vec3()
            });
            assert_eq!(
                world,
                g.triangle(id as usize),
                "{name}: id {id} maps to the wrong triangle"
            );
        }
        assert!(scene.triangle_source(MISS_ID).is_none());
    }
}
