//! Occupancy (`tuvcast::occupancy`) on the GPU against the generalised winding number (f64,
//! `tuvcast::lab::hits::winding_number`), pinned to the method, accel and decision rule it
//! means: parity for closed scenes, the vote for open ones.
//!
//! Tolerances, and why:
//! - closed scenes, watertight method: exact agreement for every point at least 1e-4 × the
//!   scene's size from the surface (nearer, f32 points and the f64 reference may disagree on
//!   which side a point is; parity itself is exact);
//! - an open scene (a sphere with a hole): the vote is a heuristic, so at least 97% of the
//!   points agree with "winding number > 0.5", all of those far from the hole.

use tuvcast::gpu::rays::hits::{geometry_is_closed, scene_is_closed};
use tuvcast::lab::hits::{surface_distance, winding_number};
use tuvcast::lab::instanced::{sphere_field, FieldSpec};
use tuvcast::procedural::{icosphere, SplitMix64};
use tuvcast::{
    occupancy, Accel, GpuScene, HitCaster, Method, OccupancyMethod, RayCasterOptions, UploadOptions,
};

use crate::common::gpu::renderer;

/// `n` points uniform in the box of `g` grown by a quarter on each side.
fn points(g: &tuvcast::Geometry, n: usize, seed: u64) -> Vec<[f32; 3]> {
    let b = g.bounds();
    let (lo, hi) = (b.min.as_vec3(), b.max.as_vec3());
    let (c, h) = ((lo + hi) * 0.5, (hi - lo) * 0.75);
    let mut rng = SplitMix64(seed);
    (0..n)
        .map(|_| {
            let mut f = || rng.next_f32() * 2.0 - 1.0;
            (c + h * glam::Vec3::new(f(), f(), f())).to_array()
        })
        .collect()
}

fn run(
    scene: &tuvcast::Scene,
    accel: Accel,
    closed: bool,
    pts: &[[f32; 3]],
    nsamples: u32,
) -> tuvcast::Occupancy {
    let m = Method::Watertight;
    let r = renderer(m, accel);
    let opts = UploadOptions::with_accel(accel);
    let gpu = GpuScene::upload_scene(r.device(), r.queue(), scene, &opts, m).unwrap();
    let mut hc = HitCaster::new(RayCasterOptions::default().with_method(m)).unwrap();
    occupancy(&mut hc, r.device(), r.queue(), &gpu, closed, pts, nsamples).unwrap()
}

#[test]
fn parity_occupancy_equals_the_winding_number_on_closed_scenes_watertight_every_path() {
    let spec = FieldSpec::new(5, 320);
    let scene = sphere_field(&spec).scene().unwrap();
    assert!(scene_is_closed(&scene));
    let g = scene.geometry();
    let size = g.bounds().diagonal();
    let pts = points(&g, 1500, 3);
    let want: Vec<Option<u8>> = pts
        .iter()
        .map(|p| {
            let p = glam::Vec3::from(*p).as_dvec3();
            (surface_distance(&g, p) > 1e-4 * size).then(|| u8::from(winding_number(&g, p) > 0.5))
        })
        .collect();
    let inside = want.iter().filter(|w| **w == Some(1)).count();
    assert!(inside > 25, "only {inside} points inside");
    for accel in [Accel::None, Accel::Bvh, Accel::TwoLevel] {
        let occ = run(&scene, accel, true, &pts, 1);
        assert_eq!(occ.method, OccupancyMethod::Parity);
        for (i, w) in want.iter().enumerate() {
            if let Some(w) = w {
                assert_eq!(occ.inside[i], *w, "{accel:?} point {i} {:?}", pts[i]);
            }
        }
    }
}

#[test]
fn an_open_sphere_is_not_closed_and_votes_close_to_the_winding_number_bvh() {
    let mut g = icosphere(3);
    // A hole: the triangles around the +z pole.
    g.triangles.retain(|t| {
        let z = t
            .iter()
            .map(|&i| g.positions[i as usize].z)
            .fold(f32::MIN, f32::max);
        z < 0.95
    });
    g.mirrored.truncate(g.triangles.len());
    assert!(!geometry_is_closed(&g));
    assert!(geometry_is_closed(&icosphere(3)));
    let scene = crate::hits::one_mesh_scene(&g);
    assert!(!scene_is_closed(&scene));
    let pts = points(&g, 1500, 5);
    let occ = run(&scene, Accel::Bvh, false, &pts, 9);
    assert_eq!(occ.method, OccupancyMethod::Vote { nsamples: 9 });
    let mut agree = 0;
    for (i, p) in pts.iter().enumerate() {
        let p = glam::Vec3::from(*p).as_dvec3();
        agree += usize::from(occ.inside[i] == u8::from(winding_number(&g, p) > 0.5));
    }
    assert!(agree * 100 >= 97 * pts.len(), "{agree} of {}", pts.len());
}

#[test]
fn an_even_nsamples_is_refused() {
    let g = icosphere(0);
    let scene = crate::hits::one_mesh_scene(&g);
    let m = Method::Watertight;
    let r = renderer(m, Accel::Bvh);
    let opts = UploadOptions::with_accel(Accel::Bvh);
    let gpu = GpuScene::upload_scene(r.device(), r.queue(), &scene, &opts, m).unwrap();
    let mut hc = HitCaster::new(RayCasterOptions::default().with_method(m)).unwrap();
    let e = occupancy(&mut hc, r.device(), r.queue(), &gpu, false, &[[0.0; 3]], 4).unwrap_err();
    assert!(e.to_string().contains("odd"), "{e}");
}
