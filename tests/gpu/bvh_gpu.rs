//! The BVH path (every kernel: `cast_bvh`, quad, subgroup, packet) against the plain list
//! (`cast_brute`) on the adapter (lavapipe in CI): every pixel's hit, t, (u, v) and id must be
//! bit-identical, for every method, on
//! procedural scenes (curved, soup, axis-aligned with exact ties, finite ranges, origins
//! inside) and on real models. GPU tests fail, not skip, without an adapter.

use crate::common::gpu::renderer;
use std::path::Path;

use glam::{DVec3, Vec3};
use tuvcast::{
    procedural, Accel, BvhKernel, Camera, Frame, Geometry, Method, Projection, RayCasterOptions,
    RenderOptions, Renderer, MISS_ID,
};

fn cam(w: u32, h: u32, eye: DVec3, target: DVec3, vfov: f64) -> Camera {
    let c2w = tuvcast::look_at(eye, target, DVec3::Y).unwrap();
    Camera::perspective_vfov(w, h, vfov, c2w).unwrap()
}

/// Asserts bit-identical frames; returns the hit count.
fn same(label: &str, plain: &Frame, bvh: &Frame) -> usize {
    assert_eq!((plain.width, plain.height), (bvh.width, bvh.height));
    let mut hits = 0;
    for i in 0..plain.pixel_count() {
        let (a, b) = (plain.ids[i], bvh.ids[i]);
        let ok = a == b
            && plain.t[i].to_bits() == bvh.t[i].to_bits()
            && plain.uv[i][0].to_bits() == bvh.uv[i][0].to_bits()
            && plain.uv[i][1].to_bits() == bvh.uv[i][1].to_bits();
        assert!(
            ok,
            "{label}: pixel ({}, {}): plain id {a} t {} uv {:?}, BVH id {b} t {} uv {:?}",
            i % plain.width as usize,
            i / plain.width as usize,
            plain.t[i],
            plain.uv[i],
            bvh.t[i],
            bvh.uv[i]
        );
        hits += (a != MISS_ID) as usize;
    }
    hits
}

/// Renders `geom` through the plain list and both BVH kernels with every method; returns the
/// hits of the last.
fn check(label: &str, geom: &Geometry, camera: &Camera, opts: &RenderOptions) -> usize {
    let mut hits = 0;
    for &m in Method::ALL {
        let mut plain = renderer(m, Accel::None);
        let sp = plain.upload(geom).unwrap();
        assert_eq!(sp.accel(), Accel::None);
        let a = plain.render(&sp, camera, opts).unwrap();
        // Every kernel (the packet at each block side) on two methods (one with per-triangle
        // data), the quad, the 4x4 packet and the wide kernels on all methods, to bound the run time.
        let kernels: &[(BvhKernel, u32)] = if matches!(m, Method::Mt97 | Method::BaldwinWeber) {
            &[
                (BvhKernel::Plain, 4),
                (BvhKernel::Quad, 4),
                (BvhKernel::Subgroup, 4),
                (BvhKernel::Packet, 4),
                (BvhKernel::Packet, 2),
                (BvhKernel::Packet, 1),
                (BvhKernel::Wide, 4),
                (BvhKernel::WideQuad, 4),
            ]
        } else {
            &[
                (BvhKernel::Quad, 4),
                (BvhKernel::Packet, 4),
                (BvhKernel::Wide, 4),
                (BvhKernel::WideQuad, 4),
            ]
        };
        for &(kernel, side) in kernels {
            let mut bvh = Renderer::new(
                RayCasterOptions::default()
                    .with_method(m)
                    .with_bvh_kernel(kernel)
                    .with_packet_side(side),
            )
            .unwrap()
            .with_upload_options(tuvcast::UploadOptions::with_accel(Accel::Bvh));
            let sb = bvh.upload(geom).unwrap();
            assert_eq!(sb.accel(), Accel::Bvh);
            let b = bvh.render(&sb, camera, opts).unwrap();
            let what = format!("{label} / {} / {kernel:?} (side {side})", m.name());
            hits = same(&what, &a, &b);
        }
    }
    hits
}

/// A grid of unit quads in z = 0, drawn twice (the second copy in reverse order), so that
/// every hit is an exact tie between two ids, and every axis-aligned ray through a grid line
/// lands on a shared edge.
fn doubled_grid(n: u32) -> Geometry {
    let mut pos = Vec::new();
    for y in 0..=n {
        for x in 0..=n {
            pos.push(Vec3::new(
                x as f32 - n as f32 / 2.0,
                y as f32 - n as f32 / 2.0,
                0.0,
            ));
        }
    }
    let mut tris = Vec::new();
    for y in 0..n {
        for x in 0..n {
            let i = y * (n + 1) + x;
            tris.push([i, i + 1, i + n + 2]);
            tris.push([i, i + n + 2, i + n + 1]);
        }
    }
    let back: Vec<[u32; 3]> = tris.iter().rev().map(|t| [t[2], t[0], t[1]]).collect();
    tris.extend(back);
    Geometry::new(pos, tris)
}

#[test]
fn sphere_soup_and_ranges_match_the_plain_list() {
    let sphere = procedural::uv_sphere_about(20_000);
    let camera = cam(64, 48, DVec3::new(0.4, 0.3, 2.6), DVec3::ZERO, 50.0);
    let hits = check("uv sphere", &sphere, &camera, &RenderOptions::default());
    assert!(hits > 1000, "{hits} hits");
    // A finite range cutting through the sphere: near hits before t_min and far ones after
    // t_max are dropped identically.
    let cut = RenderOptions::default().with_t_min(2.0).with_t_max(2.7);
    let hits = check("uv sphere in (2, 2.7)", &sphere, &camera, &cut);
    assert!(hits > 100, "{hits} hits");

    let soup = procedural::random_soup(20_000, 11, 0.15);
    let camera = cam(64, 48, DVec3::new(0.5, 0.7, 3.2), DVec3::ZERO, 50.0);
    let hits = check("soup", &soup, &camera, &RenderOptions::default());
    assert!(hits > 1500, "{hits} hits");
    // Origins inside the soup.
    let inside = cam(
        48,
        48,
        DVec3::new(0.1, -0.2, 0.05),
        DVec3::new(1.0, 0.3, 0.2),
        90.0,
    );
    let hits = check(
        "soup from inside",
        &soup,
        &inside,
        &RenderOptions::default(),
    );
    assert!(hits > 1000, "{hits} hits");
}

/// Images whose sides are not multiples of the 4x4 block (nor of the 2x2 quad): the blocks at
/// the right and bottom edges hold fewer rays (tile edges; tiles of 16 pixels cut 61 x 37 too).
#[test]
fn ragged_image_edges_match_the_plain_list() {
    let sphere = procedural::uv_sphere_about(5_000);
    let camera = cam(61, 37, DVec3::new(0.3, -0.4, 2.4), DVec3::ZERO, 55.0);
    let hits = check(
        "uv sphere 61x37",
        &sphere,
        &camera,
        &RenderOptions::default(),
    );
    assert!(hits > 600, "{hits} hits");
}

#[test]
fn ties_and_shared_edges_match_the_plain_list() {
    let g = doubled_grid(24);
    // Orthographic, axis-aligned: every column of rays lies in a grid line's plane.
    let c2w = tuvcast::look_at(DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, DVec3::Y).unwrap();
    let ortho = Camera::new(
        48,
        48,
        Projection::Orthographic {
            width: 24.0,
            height: 24.0,
        },
        c2w,
    )
    .unwrap();
    let hits = check("doubled grid, ortho", &g, &ortho, &RenderOptions::default());
    assert!(hits > 2000, "{hits} hits");
    let oblique = cam(48, 40, DVec3::new(3.0, -2.0, 9.0), DVec3::ZERO, 70.0);
    let hits = check(
        "doubled grid, oblique",
        &g,
        &oblique,
        &RenderOptions::default(),
    );
    assert!(hits > 1000, "{hits} hits");
}

#[test]
fn tiny_scenes_match_the_plain_list() {
    let one = Geometry::new(
        vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2]],
    );
    let camera = cam(16, 16, DVec3::new(0.0, 0.0, 3.0), DVec3::ZERO, 60.0);
    assert!(check("one triangle", &one, &camera, &RenderOptions::default()) > 20);
    let empty = Geometry::new(vec![], vec![]);
    assert_eq!(
        check("empty", &empty, &camera, &RenderOptions::default()),
        0
    );
}

#[test]
fn sample_models_match_the_plain_list() {
    let root = Path::new("/usr/share/assimp/models/glTF2");
    for (file, w, h, min_hits) in [
        (
            "2CylinderEngine-glTF-Binary/2CylinderEngine.glb",
            40,
            30,
            100,
        ),
        ("BoxTextured-glTF/BoxTextured.gltf", 48, 36, 300),
    ] {
        let path = root.join(file);
        assert!(
            path.exists(),
            "{} missing: run scripts/setup-lavapipe.sh --test-models",
            path.display()
        );
        let g = tuvcast::load(&path, &Default::default())
            .unwrap()
            .geometry();
        let camera = Camera::framing(&g.bounds(), w, h).unwrap();
        let hits = check(file, &g, &camera, &RenderOptions::default());
        assert!(hits > min_hits, "{file}: {hits} hits");
        // An oblique view too: rays at odd angles through the model's boxes.
        let b = g.bounds();
        let eye = b.center() + DVec3::new(0.6, 0.45, 0.7) * b.diagonal();
        let oblique = cam(w, h, eye, b.center(), 40.0);
        check(
            &format!("{file} oblique"),
            &g,
            &oblique,
            &RenderOptions::default(),
        );
    }
}

#[test]
fn auto_picks_by_triangle_count_and_bvh_scenes_update() {
    // The threshold is measured (docs/crossover.json), so the test takes it from the policy.
    let n = tuvcast::accel::AUTO_BVH_MIN_TRIANGLES;
    assert_eq!(Accel::Auto.resolve(n - 1), Accel::None);
    assert_eq!(Accel::Auto.resolve(n), Accel::Bvh);
    assert_eq!(Accel::Auto.resolve(10_000_000), Accel::Bvh);
    let r = renderer(Method::Mt97, Accel::Auto);
    let big = procedural::uv_sphere_about(200_000);
    let mut s = r.upload(&big).unwrap();
    assert_eq!(s.accel(), Accel::Bvh);
    let info = s.bvh_info().unwrap();
    assert!(info.node_count > 1000 && info.depth <= tuvcast::accel::MAX_STACK as u32);
    // update() rebuilds the BVH for the new geometry.
    let moved = Geometry::new(
        big.positions.iter().map(|p| *p + Vec3::X).collect(),
        big.triangles.clone(),
    );
    s.update(r.device(), r.queue(), &moved).unwrap();
    assert_eq!(s.accel(), Accel::Bvh);
}

#[test]
fn ray_batches_match_the_plain_list() {
    use tuvcast::gpu::rays::RayDesc;
    let soup = procedural::random_soup(30_000, 5, 0.12);
    let mut rng = procedural::SplitMix64(77);
    let mut f = || rng.next_f32() * 2.0 - 1.0;
    let mut rays = Vec::new();
    for i in 0..6000 {
        let o = [f() * 3.0, f() * 3.0, f() * 3.0];
        // Aim near the soup's centre, with any length of direction.
        let target = [f() * 0.8, f() * 0.8, f() * 0.8];
        let s = 0.25 + (i % 7) as f32;
        let mut r = RayDesc::new(
            o,
            [
                (target[0] - o[0]) * s,
                (target[1] - o[1]) * s,
                (target[2] - o[2]) * s,
            ],
        );
        if i % 3 == 1 {
            r.t_min = 0.05 / s;
            r.t_max = 0.9 / s;
        }
        rays.push(r);
    }
    for &m in Method::ALL {
        let mut plain = renderer(m, Accel::None);
        let mut bvh = renderer(m, Accel::Bvh);
        let sp = plain.upload(&soup).unwrap();
        let sb = bvh.upload(&soup).unwrap();
        let a = plain.cast_rays(&sp, &rays).unwrap();
        let b = bvh.cast_rays(&sb, &rays).unwrap();
        let mut hits = 0;
        for (i, (x, y)) in a.hits.iter().zip(&b.hits).enumerate() {
            assert_eq!(
                bytemuck::bytes_of(x),
                bytemuck::bytes_of(y),
                "{}: ray {i}: plain {x:?}, BVH {y:?}",
                m.name()
            );
            hits += x.is_hit() as usize;
        }
        assert!(hits > 1500, "{hits} hits");
    }
}
