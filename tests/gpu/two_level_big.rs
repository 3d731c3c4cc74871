//! The headline scene through two levels: 10,000 instances of an 81,920-triangle
//! sphere (819,200,000 drawn triangles). The flattened form is refused by the triangle limit;
//! two levels hold it in a few MiB of GPU buffers (at most 64 MiB asserted) and render it,
//! and a sample of pixels is checked against an f64 reference that moves each ray into every
//! instance it can meet in f64 and intersects the mesh there with f64 Möller–Trumbore. (Speed,
//! peak RSS and 1024×768: `tuvcast bench instancing`, docs/instancing.md.) GPU tests fail,
//! not skip, without an adapter.

use glam::{DMat4, DVec3, Vec3};
use tuvcast::accel::TwoLevel;
use tuvcast::camera::Ray;
use tuvcast::lab::instanced::bench_10k;
use tuvcast::lab::reference::mt_f64;
use tuvcast::{Accel, Error, Method, RenderOptions, MISS_ID};

use crate::common::gpu::renderer;
use crate::two_level::{EDGE, T_REL};

const W: u32 = 96;
const H: u32 = 72;

/// The nearest hit of `ray` (world, f64) over `two`'s instances: each instance whose world
/// box (the mesh's root box moved in f64) the ray meets gets the ray moved into its object
/// space in f64, and its mesh's BVH (CPU traversal, widened boxes) is searched with f64
/// Möller–Trumbore on the exact ray. Returns (t, u, v, flattened id).
fn reference(two: &TwoLevel, ray: &Ray) -> Option<(f64, f64, f64, u32)> {
    let mut best: Option<(f64, f64, f64, u32)> = None;
    for inst in two.instances() {
        let mesh = &two.meshes()[inst.mesh];
        let root = &mesh.bvh.nodes()[0];
        if !meets_box(
            &inst.world,
            root.min().as_dvec3(),
            root.max().as_dvec3(),
            ray,
        ) {
            continue;
        }
        let inv = inst.world.inverse();
        let o = inv.transform_point3(ray.origin);
        let d = inv.transform_vector3(ray.dir);
        let test = |tri: &[Vec3; 3], _: Vec3, _: Vec3| {
            let r = Ray { origin: o, dir: d };
            let [a, b, c] = tri.map(|p| p.as_dvec3());
            mt_f64(&r, a, b, c).map(|(t, u, v)| (t as f32, u as f32, v as f32))
        };
        let p = &mesh.geometry.positions;
        if let Some(h) = (mesh.bvh).intersect(p, o.as_vec3(), d.as_vec3(), 0.0, f32::INFINITY, test)
        {
            // The exact t again, for the comparison (the closure's is rounded).
            let [a, b, c] = mesh.geometry.triangle(h.id as usize).map(|q| q.as_dvec3());
            let (t, u, v) = mt_f64(&Ray { origin: o, dir: d }, a, b, c).unwrap();
            if best.is_none_or(|b| t < b.0) {
                best = Some((t, u, v, inst.first_id + h.id));
            }
        }
    }
    best
}

/// Whether `ray` meets the box `lo..hi` moved by `world` (its eight corners' world box, f64).
fn meets_box(world: &DMat4, lo: DVec3, hi: DVec3, ray: &Ray) -> bool {
    let (mut a, mut b) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    for k in 0..8 {
        let c = DVec3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        );
        let w = world.transform_point3(c);
        a = a.min(w);
        b = b.max(w);
    }
    // A little wider than the box: the reference must not miss what the GPU may find.
    let pad = 1e-6 * a.abs().max(b.abs()).max_element();
    let inv = ray.dir.recip();
    let t0 = (a - DVec3::splat(pad) - ray.origin) * inv;
    let t1 = (b + DVec3::splat(pad) - ray.origin) * inv;
    let near = t0.min(t1).max_element();
    let far = t0.max(t1).min_element();
    near <= far && far >= 0.0
}

#[test]
fn ten_thousand_instances_of_an_82k_sphere_render_in_two_levels_against_an_f64_reference() {
    let layout = bench_10k();
    let scene = layout.scene().unwrap();
    assert_eq!(scene.triangle_count(), 819_200_000);
    let cam = layout.camera(W, H).unwrap();

    let flat = renderer(Method::default(), Accel::Bvh).upload_scene(&scene);
    match flat {
        Err(e @ Error::LimitExceeded { .. }) => {
            let m = e.to_string();
            assert!(m.contains("819200000") && m.contains("two-level"), "{m}");
        }
        Err(e) => panic!("the flattened form failed otherwise: {e}"),
        Ok(_) => panic!("the flattened form was not refused"),
    }

    let mut r = renderer(Method::default(), Accel::TwoLevel);
    let gpu = r.upload_scene(&scene).unwrap();
    let bytes = gpu.gpu_bytes();
    assert!(bytes <= 64 << 20, "{bytes} bytes of GPU buffers");
    let frame = r.render(&gpu, &cam, &RenderOptions::default()).unwrap();
    assert!(
        frame.hit_count() > (W * H / 5) as usize,
        "{} hits",
        frame.hit_count()
    );

    let two = gpu.two_level().unwrap();
    let (mut checked, mut near) = (0, 0);
    for i in (0..frame.ids.len()).step_by(5) {
        let (col, row) = (i as u32 % W, i as u32 / W);
        let ray = cam.pixel_ray(col, row);
        let want = reference(two, &ray);
        let got = frame.ids[i];
        let edge = |uv: (f64, f64)| uv.0.min(uv.1).min(1.0 - uv.0 - uv.1) < EDGE as f64;
        match want {
            Some((t, _, _, id)) if id == got => {
                let dt = (frame.t[i] as f64 - t).abs();
                assert!(dt <= T_REL as f64 * t, "pixel {i}: t {} vs {t}", frame.t[i]);
                checked += 1;
            }
            Some((_, u, v, _)) if edge((u, v)) => near += 1,
            None if got == MISS_ID => checked += 1,
            _ if got != MISS_ID && edge((frame.uv[i][0] as f64, frame.uv[i][1] as f64)) => {
                near += 1
            }
            _ => panic!("pixel {i}: GPU {got} vs reference {want:?}"),
        }
    }
    assert!(checked > 1000, "{checked} pixels checked");
    assert!(near <= 5, "{near} pixels near edges");
}
