//! The point query (`tuvcast::gpu::points`) against the f64 brute force
//! (`tuvcast::lab::point_reference`), in every accel mode: distances, closest points, ids and
//! regions near faces, edges and vertices, far points, tiny distances, the exact 2^k scale
//! sweep, the three accel modes against each other, the continuation under a small budget (as
//! Mesa 22.3 needs it), the signed distance's sign against the generalised winding number, and
//! the empty scene. GPU tests fail, not skip, without an adapter.
//!
//! Tolerances. The reference runs Ericson's regions in f64 on the same f32 vertices, so the GPU
//! differs only by f32 rounding: the closest point is a convex combination of the corners
//! formed with a few roundings, off by a few ulps of the coordinates (2^-24 each), and the
//! distance by as much plus a few ulps of itself. [`FLAT_TOL`] (2^-20 of the scene's
//! coordinate magnitude plus the distance, about 1e-6 of the scene's size) bounds that with a
//! margin of about 16x. Two levels move each object-space corner to world space in f32 (the
//! flattened scene rounds the f64 product once), a few more ulps of the instance's scale:
//! [`TWO_LEVEL_TOL`] = 2^-18. Ids are compared only where the nearest and second-nearest
//! triangles differ by more than twice the tolerance (elsewhere both answers are right to
//! within it).

use glam::{DMat4, DQuat, DVec3, Vec3};
use tuvcast::gpu::points::{PointOut, PointQuery, PointScene};
use tuvcast::lab::point_reference::{nearest, winding_number};
use tuvcast::procedural::{icosphere, SplitMix64};
use tuvcast::{
    Accel, Geometry, GpuContext, GpuScene, Instance, Mesh, Method, RayCasterOptions, Scene,
    UploadOptions,
};

const FLAT_TOL: f64 = 1.0 / (1u64 << 20) as f64;
const TWO_LEVEL_TOL: f64 = 1.0 / (1u64 << 18) as f64;

fn ctx() -> GpuContext {
    GpuContext::new()
        .unwrap_or_else(|e| panic!("no GPU (GPU tests fail, not skip, without an adapter): {e}"))
}

/// One mesh (`g`'s triangles, in its frame) placed by each of `worlds`.
fn scene_of(g: &Geometry, worlds: &[DMat4]) -> Scene {
    let mesh = Mesh {
        gltf_mesh: 0,
        primitive: 0,
        positions: g.positions.clone(),
        triangles: g.triangles.clone(),
    };
    let instances = (worlds.iter().enumerate())
        .map(|(i, w)| Instance {
            id: i as u32,
            node: i,
            instance: None,
            mesh: 0,
            world: *w,
        })
        .collect();
    Scene::new(vec![mesh], instances, Vec::new()).unwrap()
}

/// The query of `points` over `scene` uploaded with `accel`, pseudo-normals included.
fn query(
    ctx: &GpuContext,
    scene: &Scene,
    accel: Accel,
    opts: RayCasterOptions,
    points: &[[f32; 3]],
) -> Vec<PointOut> {
    let up = UploadOptions::with_accel(accel);
    let gpu =
        GpuScene::upload_scene(&ctx.device, &ctx.queue, scene, &up, Method::default()).unwrap();
    assert_eq!(gpu.accel(), accel, "the scene must be uploaded as asked");
    let ps = PointScene::new(&ctx.device, &ctx.queue, scene, &gpu, true).unwrap();
    let mut q = PointQuery::new(&ctx.device, opts).unwrap();
    q.run(&ctx.device, &ctx.queue, &gpu, &ps, points).unwrap()
}

fn random_points(n: usize, seed: u64, half: f32) -> Vec<[f32; 3]> {
    let mut r = SplitMix64(seed);
    (0..n)
        .map(|_| [0; 3].map(|_| (r.next_f32() * 2.0 - 1.0) * half))
        .collect()
}

/// Two spheres and a third one stretched, turned and mirrored: a two-level scene whose
/// flattened form is the reference's geometry.
fn three_spheres() -> Scene {
    let g = icosphere(2);
    let turn = DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 0.5).normalize(), 0.7);
    scene_of(
        &g,
        &[
            DMat4::from_translation(DVec3::new(-1.5, 0.0, 0.0)),
            DMat4::from_scale_rotation_translation(
                DVec3::splat(0.5),
                turn,
                DVec3::new(1.5, 0.2, 0.0),
            ),
            DMat4::from_scale_rotation_translation(
                DVec3::new(-0.8, 0.4, 1.2),
                turn,
                DVec3::new(0.0, 1.5, 0.5),
            ),
        ],
    )
}

/// Every answer against the f64 brute force over `scene`'s flattened geometry, within `tol` of
/// the coordinate magnitude plus the distance.
fn check_against_reference(
    scene: &Scene,
    points: &[[f32; 3]],
    got: &[PointOut],
    tol: f64,
    what: &str,
) {
    let g = scene.geometry();
    let b = scene.bounds();
    let size = b.min.abs().max(b.max.abs()).max_element();
    let mut checked_ids = 0;
    for (i, (p, o)) in points.iter().zip(got).enumerate() {
        let p = Vec3::from_array(*p).as_dvec3();
        let r = nearest(&g, p).unwrap();
        let t = tol * (size + r.dist);
        assert!(
            (o.dist as f64 - r.dist).abs() <= t,
            "{what}: point {i} {p}: distance {} vs {} (tol {t})",
            o.dist,
            r.dist
        );
        let q = Vec3::from_array(o.point).as_dvec3();
        assert!(
            (q - p).length() - r.dist <= 2.0 * t,
            "{what}: point {i}: the closest point {q} is {} away, the nearest {}",
            (q - p).length(),
            r.dist
        );
        if r.second - r.dist > 2.0 * t {
            checked_ids += 1;
            assert_eq!(o.id, r.id, "{what}: point {i} {p}: id");
            assert!(
                (q - r.point).length() <= 2.0 * t,
                "{what}: point {i}: {q} vs {}",
                r.point
            );
            let inst = scene.instance_ranges().iter().position(|rg| {
                let (lo, hi) = (scene.first_triangle(rg.start), scene.first_triangle(rg.end));
                (lo..hi).contains(&(o.id as u64))
            });
            assert_eq!(Some(o.inst as usize), inst, "{what}: point {i}: instance");
            let [a, bb, c] = g.triangle(o.id as usize);
            let n = (bb - a).cross(c - a).normalize();
            assert!(
                Vec3::from_array(o.normal).dot(n) > 0.9999,
                "{what}: point {i}: normal"
            );
        }
    }
    // A point whose closest point is a vertex or an edge has several triangles at exactly that
    // distance (the ties above), and outside a convex mesh most points are nearest a vertex
    // or an edge; the floor only keeps the id comparison from being vacuous.
    assert!(
        checked_ids * 10 > points.len(),
        "{what}: too few ids compared: {checked_ids}"
    );
}

#[test]
fn points_bvh_match_the_f64_brute_force() {
    let ctx = ctx();
    let scene = scene_of(&icosphere(3), &[DMat4::IDENTITY]);
    let points = random_points(2000, 1, 2.0);
    let got = query(
        &ctx,
        &scene,
        Accel::Bvh,
        RayCasterOptions::default(),
        &points,
    );
    check_against_reference(&scene, &points, &got, FLAT_TOL, "bvh");
}

#[test]
fn points_list_match_the_f64_brute_force() {
    let ctx = ctx();
    let scene = scene_of(&icosphere(2), &[DMat4::IDENTITY]);
    let points = random_points(500, 2, 2.0);
    // Small chunks: the carry between chunks is exercised.
    let opts = RayCasterOptions::default().with_max_chunk(37);
    let got = query(&ctx, &scene, Accel::None, opts, &points);
    check_against_reference(&scene, &points, &got, FLAT_TOL, "none");
}

#[test]
fn points_two_level_match_the_f64_brute_force() {
    let ctx = ctx();
    let scene = three_spheres();
    let points = random_points(1500, 3, 3.0);
    let got = query(
        &ctx,
        &scene,
        Accel::TwoLevel,
        RayCasterOptions::default(),
        &points,
    );
    check_against_reference(&scene, &points, &got, TWO_LEVEL_TOL, "two-level");
}

/// Flat, two-level and list answers agree with each other (to the two-level tolerance; the
/// flat BVH and the list exactly, as they test the same f32 world triangles).
#[test]
fn points_flat_two_level_and_none_agree() {
    let ctx = ctx();
    let scene = three_spheres();
    let points = random_points(800, 4, 3.0);
    let o = RayCasterOptions::default();
    let flat = query(&ctx, &scene, Accel::Bvh, o, &points);
    let none = query(&ctx, &scene, Accel::None, o, &points);
    let two = query(&ctx, &scene, Accel::TwoLevel, o, &points);
    assert_eq!(
        flat, none,
        "the flat BVH and the list test the same triangles"
    );
    for (i, (f, t)) in flat.iter().zip(&two).enumerate() {
        let tol = TWO_LEVEL_TOL * (3.0 + f.dist as f64);
        assert!(
            (f.dist as f64 - t.dist as f64).abs() <= tol,
            "{i}: {} vs {}",
            f.dist,
            t.dist
        );
    }
}

/// Points just off faces, edges and vertices of an icosphere, inside and outside, at a
/// distance of 2^-8 of its size: the region, closest point and sign of each.
#[test]
fn points_near_faces_edges_and_vertices() {
    let ctx = ctx();
    let g = icosphere(1);
    let scene = scene_of(&g, &[DMat4::IDENTITY]);
    let h = 1.0 / 256.0;
    let mut points = Vec::new();
    let mut want = Vec::new();
    for id in 0..g.triangle_count() {
        let [a, b, c] = g.triangle(id);
        let n = (b - a).cross(c - a).normalize();
        let features = [(a + b + c) / 3.0, a, (a + b) / 2.0];
        for (k, f) in features.iter().enumerate() {
            // Along the feature's outward direction (the face normal; for a vertex or an
            // edge midpoint of a unit sphere its own direction).
            let out = if k == 0 { n } else { f.normalize() };
            for s in [1.0f32, -1.0] {
                points.push((*f + s * h * out).to_array());
                want.push((*f, s));
            }
        }
    }
    for accel in [Accel::Bvh, Accel::None] {
        let got = query(&ctx, &scene, accel, RayCasterOptions::default(), &points);
        for (i, (o, (f, s))) in got.iter().zip(&want).enumerate() {
            let q = Vec3::from_array(o.point);
            // Outside a vertex or an edge the closest point is that feature; inside, a
            // nearby face may be closer, so only outside points pin the point.
            if *s > 0.0 {
                assert!((q - *f).length() < 1e-5, "{accel:?} {i}: {q} vs {f}");
            }
            assert_eq!(
                o.signed_dist.signum(),
                *s,
                "{accel:?} {i}: sign of {}",
                o.signed_dist
            );
            assert!((o.signed_dist.abs() - o.dist).abs() == 0.0);
        }
    }
    check_against_reference(
        &scene,
        &points,
        &query(
            &ctx,
            &scene,
            Accel::Bvh,
            RayCasterOptions::default(),
            &points,
        ),
        FLAT_TOL,
        "near features",
    );
}

/// Points 1e6 sizes away (the squared distance 1e12 in the scaled frame) and 1e-6 sizes off
/// the surface: both within the tolerance of the f64 answer.
#[test]
fn points_far_away_and_very_near() {
    let ctx = ctx();
    let g = icosphere(2);
    let scene = scene_of(&g, &[DMat4::IDENTITY]);
    let far: Vec<[f32; 3]> = (random_points(300, 5, 1.0).iter())
        .map(|p| (Vec3::from_array(*p).normalize() * 1e6).to_array())
        .collect();
    let near: Vec<[f32; 3]> = (0..g.triangle_count())
        .map(|id| {
            let [a, b, c] = g.triangle(id);
            let n = (b - a).cross(c - a).normalize();
            ((a + b + c) / 3.0 + n * 1e-6).to_array()
        })
        .collect();
    for accel in [Accel::Bvh, Accel::None] {
        let o = RayCasterOptions::default();
        let got = query(&ctx, &scene, accel, o, &far);
        for (i, (p, r)) in far.iter().zip(&got).enumerate() {
            let want = nearest(&g, Vec3::from_array(*p).as_dvec3()).unwrap().dist;
            let rel = (r.dist as f64 - want).abs() / want;
            assert!(rel < 1e-6, "{accel:?} far {i}: {} vs {want}", r.dist);
        }
        let got = query(&ctx, &scene, accel, o, &near);
        check_against_reference(&scene, &near, &got, FLAT_TOL, "near");
        for r in &got {
            assert!(r.dist < 3e-6 && r.signed_dist > 0.0, "{r:?}");
        }
    }
}

/// Scaling the scene and the points by 2^k scales every answer by exactly 2^k (the frame's
/// power of two absorbs it), in every accel mode.
#[test]
fn points_scale_sweep_is_exact() {
    let ctx = ctx();
    let base = icosphere(2);
    let points = random_points(300, 6, 2.0);
    for accel in [Accel::Bvh, Accel::None, Accel::TwoLevel] {
        let run = |k: i32| {
            let s = 2f32.powi(k);
            let g = Geometry::new(
                base.positions.iter().map(|p| *p * s).collect(),
                base.triangles.clone(),
            );
            let worlds: Vec<DMat4> = [0.0, 3.0]
                .map(|x| DMat4::from_translation(DVec3::new(x * s as f64, 0.0, 0.0)))
                .to_vec();
            let scene = scene_of(&g, &worlds);
            let pts: Vec<[f32; 3]> = points.iter().map(|p| p.map(|x| x * s)).collect();
            query(&ctx, &scene, accel, RayCasterOptions::default(), &pts)
        };
        let one = run(0);
        for k in [-40, -9, 7, 40] {
            let s = 2f32.powi(k);
            for (i, (a, b)) in one.iter().zip(&run(k)).enumerate() {
                assert_eq!(a.id, b.id, "{accel:?} 2^{k} {i}");
                assert_eq!(a.dist * s, b.dist, "{accel:?} 2^{k} {i}");
                assert_eq!(a.signed_dist * s, b.signed_dist, "{accel:?} 2^{k} {i}");
                assert_eq!(a.point.map(|x| x * s), b.point, "{accel:?} 2^{k} {i}");
                assert_eq!((a.u, a.v), (b.u, b.v), "{accel:?} 2^{k} {i}");
            }
        }
    }
}

/// The smallest budget sends nearly every point through the stackless continuation (as
/// Mesa 22.3's loop limit would on a big scene): the same bits as the default budget.
#[test]
fn points_continuation_under_a_small_budget_gives_the_same_bits() {
    let ctx = ctx();
    let small = RayCasterOptions::default().with_bvh_budget(tuvcast::gpu::budget::MIN_BVH_BUDGET);
    let points = random_points(700, 7, 3.0);
    for (accel, scene) in [
        (Accel::Bvh, scene_of(&icosphere(4), &[DMat4::IDENTITY])),
        (Accel::TwoLevel, three_spheres()),
    ] {
        let a = query(&ctx, &scene, accel, RayCasterOptions::default(), &points);
        let b = query(&ctx, &scene, accel, small, &points);
        assert_eq!(a, b, "{accel:?}");
    }
}

/// The sign of the signed distance against the generalised winding number (f64) on closed
/// meshes, mirrored instance included (the winding number is -1 inside it); points within 1e-4 of the surface are left out (there
/// the f32 answer may sit on either side).
#[test]
fn points_sign_matches_the_winding_number() {
    let ctx = ctx();
    let scene = three_spheres();
    let g = scene.geometry();
    let points = random_points(1500, 8, 2.5);
    for accel in [Accel::TwoLevel, Accel::Bvh] {
        let got = query(&ctx, &scene, accel, RayCasterOptions::default(), &points);
        let mut inside = 0;
        for (i, (p, o)) in points.iter().zip(&got).enumerate() {
            if o.dist < 1e-4 {
                continue;
            }
            let wn = winding_number(&g, Vec3::from_array(*p).as_dvec3());
            // A mirrored instance's world winding is reversed: its inside has winding -1.
            let want = if wn.abs() > 0.5 { -1.0 } else { 1.0 };
            inside += usize::from(wn.abs() > 0.5);
            assert_eq!(o.signed_dist.signum(), want, "{accel:?} {i}: {p:?} wn {wn}");
        }
        assert!(inside > 50, "{accel:?}: {inside} points inside");
    }
}

/// An empty scene: no triangle, +inf distances, `u32::MAX` ids; a non-finite point: NaN.
#[test]
fn points_empty_scene_and_bad_points() {
    let ctx = ctx();
    let empty = scene_of(&Geometry::new(Vec::new(), Vec::new()), &[DMat4::IDENTITY]);
    let got = query(
        &ctx,
        &empty,
        Accel::None,
        RayCasterOptions::default(),
        &[[0.0, 1.0, 2.0]],
    );
    assert_eq!(got[0].id, u32::MAX);
    assert_eq!(got[0].inst, u32::MAX);
    assert_eq!(got[0].dist, f32::INFINITY);
    let scene = scene_of(&icosphere(1), &[DMat4::IDENTITY]);
    for accel in [Accel::Bvh, Accel::None] {
        let got = query(
            &ctx,
            &scene,
            accel,
            RayCasterOptions::default(),
            &[[f32::NAN, 0.0, 0.0], [0.0, 0.0, 2.0]],
        );
        assert!(got[0].dist.is_nan() && got[0].id == u32::MAX, "{accel:?}");
        assert!(
            (got[1].dist - 1.0).abs() < 0.1 && got[1].id != u32::MAX,
            "{accel:?}"
        );
    }
}

/// Points at and near the centre of an 81,920-triangle sphere: every triangle is nearly as
/// far as the nearest, so no box can be pruned and the walk takes more steps than Mesa 22.3's
/// 65,535 loop iterations allow one invocation. With the default budget the first pass stops
/// and the continuation finishes: the same bits as the chunked list (which tests the same f32
/// world triangles), and the f64 brute force's distance.
#[test]
fn points_bvh_walk_past_the_loop_limit_matches_the_list() {
    let ctx = ctx();
    let g = icosphere(6);
    let scene = scene_of(&g, &[DMat4::IDENTITY]);
    // The centre itself: every face plane is within 1e-3 of the nearest, no box is pruned.
    let mut points: Vec<[f32; 3]> = random_points(24, 9, 0.05);
    points.push([0.0; 3]);
    let o = RayCasterOptions::default();
    let bvh = query(&ctx, &scene, Accel::Bvh, o, &points);
    let list = query(&ctx, &scene, Accel::None, o, &points);
    assert_eq!(bvh, list);
    for (p, r) in points.iter().zip(&bvh) {
        let want = nearest(&g, Vec3::from_array(*p).as_dvec3()).unwrap().dist;
        assert!(
            (r.dist as f64 - want).abs() <= FLAT_TOL * (1.0 + want),
            "{p:?}: {} vs {want}",
            r.dist
        );
        assert!(r.signed_dist < 0.0, "{p:?}: inside");
    }
}
