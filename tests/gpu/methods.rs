//! Every intersection method through the real cast pass (RayCaster) against the f64
//! reference, and per pixel against its CPU mirror through the count pass; the Method API.
//! GPU tests fail, not skip, without an adapter.

use glam::{DVec3, Vec3};
use tuvcast::lab::count::{Ray32, RayCounter};
use tuvcast::lab::mirror::count_cpu;
use tuvcast::lab::mirror::Plain;
use tuvcast::lab::reference::ReferenceFrame;
use tuvcast::{
    procedural, Accel, Camera, Geometry, GpuContext, GpuScene, Method, RayCasterOptions,
    RenderOptions, Renderer, UploadOptions, MISS_ID,
};

fn camera() -> Camera {
    let c2w = tuvcast::look_at(DVec3::new(0.4, 0.5, 2.4), DVec3::ZERO, DVec3::Y).unwrap();
    Camera::perspective_vfov(48, 36, 50.0, c2w).unwrap()
}

fn scene() -> Geometry {
    procedural::icosphere(2)
}

#[test]
fn names_round_trip_and_features_are_declared() {
    for &m in Method::ALL {
        assert_eq!(Method::from_name(m.name()), Some(m));
        assert_eq!(m.extra_bytes_per_triangle(), 16 * m.vec4s_per_triangle());
        assert!(!m.precomputes().is_empty());
        let g = scene();
        assert_eq!(
            m.precompute(&g).len(),
            m.vec4s_per_triangle() * g.triangle_count()
        );
    }
    assert!(Method::Watertight.requires_f64() && Method::MtF64.requires_f64());
    assert!(!Method::WatertightNoF64.requires_f64() && !Method::Mt97.requires_f64());
}

#[test]
fn every_method_on_list_and_bvh_matches_the_f64_reference_through_the_cast_pass() {
    let ctx = GpuContext::new()
        .unwrap_or_else(|e| panic!("no GPU adapter (GPU tests fail, not skip): {e}"));
    let g = scene();
    let cam = camera();
    let reference = ReferenceFrame::render(&g, &cam, 0.0, f64::INFINITY, 2e-6);
    for &m in Method::ALL {
        if !m.available(&ctx.device) {
            continue;
        }
        // Both paths, pinned: the BVH must give the list's bits.
        let frames: Vec<_> = [Accel::None, Accel::Bvh]
            .into_iter()
            .map(|accel| {
                let mut r = Renderer::with_context(
                    GpuContext::new().unwrap(),
                    RayCasterOptions::default().with_method(m),
                )
                .unwrap()
                .with_upload_options(UploadOptions::with_accel(accel));
                let s = r.upload(&g).unwrap();
                r.render(&s, &cam, &RenderOptions::default()).unwrap()
            })
            .collect();
        let (f, bvh) = (&frames[0], &frames[1]);
        assert_eq!(f.ids, bvh.ids, "{}: BVH ids", m.name());
        assert_eq!(
            bytemuck::cast_slice::<f32, u32>(&f.t),
            bytemuck::cast_slice::<f32, u32>(&bvh.t),
            "{}: BVH t",
            m.name()
        );
        assert_eq!(f.uv, bvh.uv, "{}: BVH uv", m.name());
        let mut compared = 0;
        for i in 0..f.pixel_count() {
            if reference.near_edge[i] {
                continue;
            }
            compared += 1;
            match reference.hits[i] {
                None => assert_eq!(f.ids[i], MISS_ID, "{}: pixel {i} hit", m.name()),
                Some(h) if m == Method::Mt97Cull && f.ids[i] == MISS_ID => {
                    panic!("{}: pixel {i} misses the front face {}", m.name(), h.id)
                }
                Some(h) => {
                    assert_eq!(f.ids[i], h.id, "{}: pixel {i} id", m.name());
                    assert!(
                        (f.t[i] as f64 - h.t).abs() <= 1e-5 * h.t,
                        "{}: pixel {i} t {} vs {}",
                        m.name(),
                        f.t[i],
                        h.t
                    );
                    assert!(
                        (f.uv[i][0] as f64 - h.u).abs() <= 1e-4
                            && (f.uv[i][1] as f64 - h.v).abs() <= 1e-4,
                        "{}: pixel {i} uv",
                        m.name()
                    );
                }
            }
        }
        assert!(compared > f.pixel_count() * 9 / 10);
    }
}

#[test]
fn gpu_matches_the_cpu_mirror_per_pixel() {
    let ctx = GpuContext::new()
        .unwrap_or_else(|e| panic!("no GPU adapter (GPU tests fail, not skip): {e}"));
    let g = scene();
    let cam = camera();
    let rays: Vec<Ray32> = crate::common::gpu::pixel_rays32(&cam);
    for &m in Method::ALL {
        if !m.available(&ctx.device) {
            continue;
        }
        let counter = RayCounter::new(&ctx.device, m).unwrap();
        let s = GpuScene::upload_for(&ctx.device, &ctx.queue, &g, m).unwrap();
        let gpu = counter
            .run(&ctx.device, &ctx.queue, &s, &rays, 0.0, f32::INFINITY)
            .unwrap();
        let cpu = count_cpu::<Plain>(m, &g, &rays, 0.0, f32::INFINITY);
        let same = gpu
            .iter()
            .zip(&cpu)
            .filter(|(a, b)| a.id == b.id && a.count == b.count)
            .count();
        let bits = gpu.iter().zip(&cpu).filter(|(a, b)| a == b).count();
        eprintln!(
            "{}: {same}/{} same classification, {bits} bit-identical",
            m.name(),
            rays.len()
        );
        assert!(
            same * 100 >= rays.len() * 99,
            "{}: only {same}/{} pixels agree",
            m.name(),
            rays.len()
        );
    }
}

#[test]
fn culling_honours_mirrored_instances() {
    let ctx = GpuContext::new()
        .unwrap_or_else(|e| panic!("no GPU adapter (GPU tests fail, not skip): {e}"));
    // One triangle, counter-clockwise seen from +z; the ray comes from -z (its back).
    let mut g = Geometry::new(
        vec![
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2]],
    );
    let rays = [Ray32 {
        orig: Vec3::new(0.5, 0.25, -1.0),
        dir: Vec3::Z,
    }];
    let counter = RayCounter::new(&ctx.device, Method::Mt97Cull).unwrap();
    let s = GpuScene::upload_for(&ctx.device, &ctx.queue, &g, Method::Mt97Cull).unwrap();
    assert_eq!(
        counter
            .run(&ctx.device, &ctx.queue, &s, &rays, 0.0, f32::INFINITY)
            .unwrap()[0]
            .id,
        MISS_ID
    );
    g.mirrored = vec![true];
    let s = GpuScene::upload_for(&ctx.device, &ctx.queue, &g, Method::Mt97Cull).unwrap();
    assert_eq!(
        counter
            .run(&ctx.device, &ctx.queue, &s, &rays, 0.0, f32::INFINITY)
            .unwrap()[0]
            .id,
        0
    );
}

#[test]
fn scene_and_caster_methods_must_match() {
    let mut r = Renderer::new(RayCasterOptions::default().with_method(Method::BaldwinWeber))
        .unwrap_or_else(|e| panic!("no GPU adapter (GPU tests fail, not skip): {e}"));
    let g = scene();
    let plain = GpuScene::upload(r.device(), r.queue(), &g).unwrap();
    let e = r
        .render(&plain, &camera(), &RenderOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("upload_for"), "{e}");
}

#[test]
fn f64_methods_need_shader_f64() {
    // A device created without SHADER_F64 refuses the f64 methods with a clear error.
    let ctx = GpuContext::new()
        .unwrap_or_else(|e| panic!("no GPU adapter (GPU tests fail, not skip): {e}"));
    let (device, _queue) = pollster::block_on(
        ctx.adapter
            .request_device(&wgpu::DeviceDescriptor::default()),
    )
    .unwrap();
    for m in [Method::Watertight, Method::MtF64] {
        assert!(!m.available(&device));
        let e = tuvcast::RayCaster::new(&device, RayCasterOptions::default().with_method(m))
            .err()
            .unwrap();
        assert!(matches!(e, tuvcast::Error::MissingFeature(_)), "{e}");
        assert!(e.to_string().contains("SHADER_F64"), "{e}");
    }
    assert!(Method::WatertightNoF64.available(&device));
}
