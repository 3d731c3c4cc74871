//! The all-hits queries (any hit, count, list; `tuvcast::gpu::rays::hits`) on the GPU
//! (lavapipe in CI, and on Mesa 22.3 by scripts/test.sh) against the f64 references of
//! `tuvcast::lab::hits`, on every accel path: the chunked list (`Accel::None`), the flat BVH
//! and two levels, each pinned.
//!
//! Tolerances, and why:
//! - counts, any hit and the list's ids are exact, except for rays passing within
//!   `EDGE_REL × (t + |origin|)` of a triangle boundary, which are excluded: f32 may land either
//!   side of an edge, and the f64 reference (edges inclusive) counts a shared edge twice;
//! - t: relative 1e-5 (the GPU normalises the direction in f32 and divides t back, a few
//!   ulps, as tests/gpu/rays.rs); (u, v): absolute 1e-4 (as there).
//! - rays aimed exactly through vertices and edges of a closed convex mesh: exactly 2
//!   crossings with a watertight method, no exclusions (that is the guarantee under test).

use glam::{DVec3, Vec3};
use tuvcast::gpu::plan::MIN_BVH_BUDGET;
use tuvcast::lab::hits::all_hits_f64;
use tuvcast::lab::instanced::{sphere_field, Arrangement, FieldSpec};
use tuvcast::lab::reference::near_edge;
use tuvcast::procedural::{icosphere, SplitMix64};
use tuvcast::{
    Accel, GpuScene, HitCaster, Instance, Mesh, Method, Ray, RayCasterOptions, RayDesc, Scene,
    UploadOptions,
};

use crate::common::gpu::renderer;

const EDGE_REL: f64 = 2e-6;
const PATHS: [Accel; 3] = [Accel::None, Accel::Bvh, Accel::TwoLevel];

/// A scene of overlapping spheres (two levels have several instances to walk through).
fn field() -> Scene {
    let spec = FieldSpec::new(6, 320).with_arrangement(Arrangement::Random);
    sphere_field(&spec).scene().unwrap()
}

/// A scene drawing `g` once, untransformed.
pub fn one_mesh_scene(g: &tuvcast::Geometry) -> Scene {
    let mesh = Mesh {
        gltf_mesh: 0,
        primitive: 0,
        positions: g.positions.clone(),
        triangles: g.triangles.clone(),
    };
    let inst = Instance {
        id: 0,
        node: 0,
        instance: None,
        mesh: 0,
        world: glam::DMat4::IDENTITY,
    };
    Scene::new(vec![mesh], vec![inst], vec![]).unwrap()
}

fn upload(scene: &Scene, accel: Accel, method: Method) -> (tuvcast::Renderer, GpuScene) {
    let r = renderer(method, accel);
    let opts = UploadOptions::with_accel(accel);
    let gpu = GpuScene::upload_scene(r.device(), r.queue(), scene, &opts, method).unwrap();
    assert_eq!(gpu.is_two_level(), accel == Accel::TwoLevel, "{accel:?}");
    assert_eq!(gpu.bvh_info().is_some(), accel != Accel::None, "{accel:?}");
    (r, gpu)
}

/// Rays from a sphere of radius `3 × extent` around the scene's centre toward random points
/// inside its box, direction lengths 0.05 to 20 (t in units of the given direction); every
/// fifth with a t range that cuts the ray short.
fn random_rays(scene: &Scene, n: usize, seed: u64) -> Vec<RayDesc> {
    let b = scene.bounds();
    let (lo, hi) = (b.min.as_vec3(), b.max.as_vec3());
    let (c, ext) = ((lo + hi) * 0.5, (hi - lo).max_element());
    let mut rng = SplitMix64(seed);
    let mut f = || rng.next_f32();
    (0..n)
        .map(|i| {
            let o =
                c + Vec3::new(f() - 0.5, f() - 0.5, f() - 0.5).normalize_or(Vec3::Z) * 3.0 * ext;
            let target = lo + (hi - lo) * Vec3::new(f(), f(), f());
            let len = 0.05 * 400f32.powf(f());
            let d = (target - o).normalize() * len;
            let mut r = RayDesc::new(o.to_array(), d.to_array());
            if i % 5 == 0 {
                r.t_max = (target - o).length() / len;
            }
            r
        })
        .collect()
}

fn ray64(r: &RayDesc) -> Ray {
    Ray {
        origin: Vec3::from(r.origin).as_dvec3(),
        dir: Vec3::from(r.dir).as_dvec3(),
    }
}

#[test]
fn count_list_and_any_match_the_f64_reference_watertight_on_list_bvh_and_two_levels() {
    let scene = field();
    let geom = scene.geometry();
    let rays = random_rays(&scene, 600, 7);
    for accel in PATHS {
        let m = Method::Watertight;
        let (r, gpu) = upload(&scene, accel, m);
        let mut hc = HitCaster::new(RayCasterOptions::default().with_method(m)).unwrap();
        let (d, q) = (r.device(), r.queue());
        let counts = hc.count(d, q, &gpu, &rays).unwrap();
        let any = hc.any(d, q, &gpu, &rays).unwrap();
        let list = hc.list(d, q, &gpu, &rays).unwrap();
        assert_eq!(list.offsets.len(), rays.len() + 1);
        let (mut compared, mut crossings) = (0, 0);
        for (i, ray) in rays.iter().enumerate() {
            // Any hit is exactly "count > 0", and the list holds exactly the count: the same
            // walk and acceptance rule, no exclusions.
            assert_eq!(any[i], counts[i] > 0, "{accel:?} ray {i}");
            assert_eq!(list.count(i), counts[i] as usize, "{accel:?} ray {i}");
            let seg = list.offsets[i] as usize..list.offsets[i + 1] as usize;
            for k in seg.clone().skip(1) {
                let (a, b) = ((list.t[k - 1], list.ids[k - 1]), (list.t[k], list.ids[k]));
                assert!(
                    a.0 < b.0 || (a.0 == b.0 && a.1 < b.1),
                    "{accel:?} ray {i}: unsorted"
                );
            }
            let r64 = ray64(ray);
            let (t_min, t_max) = (ray.t_min as f64, ray.t_max as f64);
            let scale = r64.dir.length();
            let delta = |t: f64| EDGE_REL * (t * scale + r64.origin.length());
            if near_edge(&geom, &r64, t_min, t_max, delta) {
                continue;
            }
            let want = all_hits_f64(&geom, &r64, t_min, t_max);
            assert_eq!(want.len(), counts[i] as usize, "{accel:?} ray {i}: count");
            for (h, k) in want.iter().zip(seg) {
                assert_eq!(h.id, list.ids[k], "{accel:?} ray {i}: id");
                let t_err = (list.t[k] as f64 - h.t).abs() / h.t.abs().max(1e-30);
                assert!(
                    t_err <= 1e-5,
                    "{accel:?} ray {i}: t {} vs {}",
                    list.t[k],
                    h.t
                );
                let [u, v] = list.uv[k];
                assert!((u as f64 - h.u).abs() <= 1e-4 && (v as f64 - h.v).abs() <= 1e-4);
                let src = scene.triangle_source(h.id).unwrap();
                assert_eq!(list.instance_ids[k], src.instance_id, "{accel:?} ray {i}");
            }
            compared += 1;
            crossings += want.len();
        }
        assert!(
            compared > 500 && crossings > 300,
            "{accel:?}: {compared} rays, {crossings} hits"
        );
    }
}

/// Mesa 22.3's loop limit: at the smallest BVH budget every walk needs many continuation
/// dispatches (each resumed exactly from its next node and carried state); the answers are
/// the default budget's, bit for bit.
#[test]
fn a_walk_cut_into_many_dispatches_gives_the_same_count_and_list_bvh_and_two_levels() {
    let scene = field();
    let rays = random_rays(&scene, 300, 11);
    for accel in [Accel::Bvh, Accel::TwoLevel] {
        let m = Method::Watertight;
        let (r, gpu) = upload(&scene, accel, m);
        let (d, q) = (r.device(), r.queue());
        let base = RayCasterOptions::default().with_method(m);
        let mut a = HitCaster::new(base).unwrap();
        let mut b = HitCaster::new(base.with_bvh_budget(MIN_BVH_BUDGET)).unwrap();
        assert_eq!(
            a.list(d, q, &gpu, &rays).unwrap(),
            b.list(d, q, &gpu, &rays).unwrap()
        );
        assert_eq!(
            a.any(d, q, &gpu, &rays).unwrap(),
            b.any(d, q, &gpu, &rays).unwrap()
        );
    }
}

/// Rays from outside a closed convex mesh aimed exactly through one of its vertices (or the
/// midpoint of an edge) and its centre cross it exactly twice with a watertight method: no
/// crossing lost or doubled where triangles meet. Origins are the vertex times 2 and the
/// direction minus that, so the ray meets the vertex at t = 0.5 exactly in f32.
#[test]
fn rays_through_vertices_and_edges_count_exactly_two_watertight_on_every_path() {
    let g = icosphere(2);
    let scene = one_mesh_scene(&g);
    let mut rays = Vec::new();
    for v in &g.positions {
        rays.push(RayDesc::new((*v * 2.0).to_array(), (*v * -2.0).to_array()));
    }
    for t in &g.triangles {
        let [a, b] = [g.positions[t[0] as usize], g.positions[t[1] as usize]];
        let mid = (a + b) * 0.5;
        rays.push(RayDesc::new(
            (mid * 2.0).to_array(),
            (mid * -2.0).to_array(),
        ));
    }
    for m in [Method::Watertight, Method::WatertightNoF64] {
        for accel in PATHS {
            let (r, gpu) = upload(&scene, accel, m);
            let mut hc = HitCaster::new(RayCasterOptions::default().with_method(m)).unwrap();
            let counts = hc.count(r.device(), r.queue(), &gpu, &rays).unwrap();
            let bad: Vec<(usize, u32)> = (counts.iter().copied().enumerate())
                .filter(|&(_, c)| c != 2)
                .collect();
            assert!(
                bad.is_empty(),
                "{m:?} {accel:?}: {} of {} rays: {bad:?}",
                bad.len(),
                rays.len()
            );
        }
    }
}

/// The winding number check of the reference itself: 1 inside, 0 outside a closed sphere.
#[test]
fn the_winding_number_reference_is_one_inside_and_zero_outside() {
    let g = icosphere(1);
    let w = |p: DVec3| tuvcast::lab::hits::winding_number(&g, p);
    assert!((w(DVec3::ZERO) - 1.0).abs() < 1e-9);
    assert!((w(DVec3::new(0.3, -0.2, 0.1)) - 1.0).abs() < 1e-9);
    assert!(w(DVec3::new(2.0, 0.0, 0.1)).abs() < 1e-9);
}
