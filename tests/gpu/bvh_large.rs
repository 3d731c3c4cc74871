//! A 10M-triangle scene renders through the BVH, with its arrays split over several storage
//! bindings where one is too small (lavapipe: 128 MiB per binding), and a few pixels agree
//! with the CPU: the f64 Möller–Trumbore on the hit triangle, and the CPU BVH traversal.
//! GPU tests fail, not skip, without an adapter.

use glam::{DVec3, Vec3};
use tuvcast::accel::{BuildConfig, Bvh};
use tuvcast::{
    procedural, Accel, Camera, GpuScene, RayCasterOptions, RenderOptions, Renderer, MISS_ID,
};

#[test]
fn ten_million_triangles_render() {
    let g = procedural::uv_sphere_about(10_000_000);
    assert!(g.triangle_count() >= 10_000_000);
    let bvh = Bvh::build(&g, &BuildConfig::default()).unwrap();
    eprintln!(
        "{} triangles, {} nodes, depth {}, built in {:.2} s",
        g.triangle_count(),
        bvh.nodes().len(),
        bvh.depth(),
        bvh.stats().build_time.as_secs_f64()
    );
    let mut r = Renderer::new(RayCasterOptions::default())
        .unwrap_or_else(|e| panic!("cannot create the renderer (GPU tests fail, not skip): {e}"))
        .with_upload_options(tuvcast::UploadOptions::with_accel(Accel::Bvh));
    let limit = {
        let l = r.device().limits();
        l.max_storage_buffer_binding_size.min(l.max_buffer_size)
    };
    let tri_bytes = 16 * g.triangle_count() as u64;
    eprintln!("binding limit {limit} bytes; reordered triangles {tri_bytes} bytes");
    let s = GpuScene::upload_bvh(r.device(), r.queue(), &g, &bvh).unwrap();
    assert_eq!(s.accel(), Accel::Bvh);

    let c2w = tuvcast::look_at(DVec3::new(0.4, 0.3, 2.6), DVec3::ZERO, DVec3::Y).unwrap();
    let camera = Camera::perspective_vfov(24, 18, 50.0, c2w).unwrap();
    let f = r.render(&s, &camera, &RenderOptions::default()).unwrap();
    assert!(f.hit_count() > 150, "{} hits", f.hit_count());

    let rg = camera.ray_gen();
    let mut checked = 0;
    for (i, &id) in f.ids.iter().enumerate() {
        let (col, row) = ((i % 24) as u32, (i / 24) as u32);
        if id == MISS_ID {
            continue;
        }
        // f64 MT on the triangle the GPU reports.
        let tri = g.triangle(id as usize).map(|p| p.as_dvec3());
        let ray = camera.pixel_ray(col, row);
        let (t, u, v) = tuvcast::lab::reference::mt_f64(&ray, tri[0], tri[1], tri[2])
            .unwrap_or_else(|| {
                panic!("pixel ({col}, {row}): the f64 ray misses GPU triangle {id}")
            });
        assert!(
            (f.t[i] as f64 - t).abs() <= 1e-5 * t,
            "pixel ({col}, {row}): t {} vs f64 {t}",
            f.t[i]
        );
        assert!((f.uv[i][0] as f64 - u).abs() <= 1e-3 && (f.uv[i][1] as f64 - v).abs() <= 1e-3);
        // The CPU traversal of the same BVH with the f32 ray the shader forms finds the same
        // triangle (or, on a shared edge, one at the same distance).
        if checked % 7 == 0 {
            let (fx, fy) = (col as f32, row as f32);
            let o = rg.o0 + fx * rg.o_dx + fy * rg.o_dy;
            let d = (rg.d0 + fx * rg.d_dx + fy * rg.d_dy).normalize();
            let test = |t: &[Vec3; 3], o: Vec3, d: Vec3| {
                tuvcast::lab::mirror::mt_f32(o, d, t[0], t[1], t[2])
            };
            let h = bvh
                .intersect(&g.positions, o, d, 0.0, f32::INFINITY, test)
                .expect("CPU BVH misses");
            assert!(
                h.id == id || (h.t - f.t[i]).abs() <= 1e-5 * h.t,
                "pixel ({col}, {row}): CPU BVH id {} t {}, GPU id {id} t {}",
                h.id,
                h.t,
                f.t[i]
            );
        }
        checked += 1;
    }
    assert!(checked > 150);
}
