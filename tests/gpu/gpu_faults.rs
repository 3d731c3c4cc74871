//! GPU faults: scenes and images beyond the device's limits, uncaptured errors, and work split
//! across submissions. Runs on lavapipe in CI; fails (never skips) without an adapter.

use glam::{DMat4, DVec3, Vec3};
use tuvcast::gpu::scene::{pack, TRIANGLE_BYTES, VERTEX_BYTES};
use tuvcast::{Camera, Error, Geometry, GpuContext, RenderOptions, Renderer};

fn context(limits: impl FnOnce(&wgpu::Limits) -> wgpu::Limits) -> GpuContext {
    GpuContext::with_limits(limits).unwrap_or_else(|e| {
        panic!("cannot create a GPU device (GPU tests fail, not skip, without an adapter): {e}")
    })
}

fn default_renderer() -> Renderer {
    let ctx = context(tuvcast::gpu::context::wanted_limits);
    Renderer::with_context(ctx, Default::default()).unwrap()
}

fn grid(n: usize) -> Geometry {
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for i in 0..n {
        let x = i as f32 * 0.01;
        let b = positions.len() as u32;
        positions.extend([
            Vec3::new(x, 0.0, 0.0),
            Vec3::new(x + 0.5, 0.0, 0.0),
            Vec3::new(x, 1.0, 0.0),
        ]);
        triangles.push([b, b + 1, b + 2]);
    }
    Geometry::new(positions, triangles)
}

fn camera(w: u32, h: u32) -> Camera {
    let c2w = tuvcast::look_at(
        DVec3::new(0.5, 0.5, 3.0),
        DVec3::new(0.5, 0.5, 0.0),
        DVec3::Y,
    )
    .unwrap();
    Camera::perspective_vfov(w, h, 40.0, c2w).unwrap()
}

#[test]
fn pack_refuses_buffers_beyond_the_binding_limit_before_allocating() {
    let limits = wgpu::Limits {
        max_storage_buffer_binding_size: 1024,
        ..wgpu::Limits::default()
    };
    let g = grid(100); // 300 vertices × 16 B = 4800 B
    match pack(&g, &limits) {
        Err(Error::DeviceLimit(m)) => assert!(
            m.contains("vertex buffer needs 4800 bytes") && m.contains("1024"),
            "{m}"
        ),
        other => panic!("expected DeviceLimit, got {other:?}"),
    }
    let p = pack(&grid(10), &limits).unwrap();
    assert_eq!(p.vertex_buffer_bytes(), 30 * VERTEX_BYTES);
    assert_eq!(p.triangle_buffer_bytes(), 10 * TRIANGLE_BYTES);
    // Bad indices and non-finite positions are refused by the same function.
    let mut bad = grid(2);
    bad.triangles[1][2] = 6;
    assert!(matches!(
        pack(&bad, &limits),
        Err(Error::InvalidArgument(_))
    ));
    let mut bad = grid(2);
    bad.positions[3].y = f32::NAN;
    assert!(matches!(
        pack(&bad, &limits),
        Err(Error::InvalidArgument(_))
    ));
}

#[test]
fn upload_beyond_max_storage_buffer_binding_size_is_a_device_limit_error() {
    // A device that allows 64 KiB per storage binding; a scene needing 160 KB of vertices.
    let ctx = context(|a| wgpu::Limits {
        max_storage_buffer_binding_size: 1 << 16,
        ..tuvcast::gpu::context::wanted_limits(a)
    });
    assert_eq!(ctx.device.limits().max_storage_buffer_binding_size, 1 << 16);
    let big = grid(10_000 / 3);
    let e = tuvcast::GpuScene::upload(&ctx.device, &ctx.queue, &big)
        .err()
        .expect("must fail");
    assert!(matches!(e, Error::DeviceLimit(_)), "{e}");
    assert!(e.to_string().contains("65536"), "{e}");
    // update() on a scene that fits refuses the same way and keeps the old scene usable.
    let small = grid(4);
    let mut scene = tuvcast::GpuScene::upload(&ctx.device, &ctx.queue, &small).unwrap();
    assert!(matches!(
        scene.update(&ctx.device, &ctx.queue, &big),
        Err(Error::DeviceLimit(_))
    ));
    assert_eq!(scene.triangle_count(), 4);
    let mut r = Renderer::with_context(ctx, Default::default()).unwrap();
    let f = r
        .render(&scene, &camera(32, 24), &RenderOptions::default())
        .unwrap();
    assert!(f.hit_count() > 0);
}

#[test]
fn image_beyond_max_texture_dimension_is_a_clear_error() {
    let ctx = context(|a| wgpu::Limits {
        max_texture_dimension_2d: 256,
        ..tuvcast::gpu::context::wanted_limits(a)
    });
    let mut r = Renderer::with_context(ctx, Default::default()).unwrap();
    let scene = r.upload(&grid(4)).unwrap();
    let e = r
        .render(&scene, &camera(257, 8), &RenderOptions::default())
        .unwrap_err();
    assert!(matches!(e, Error::DeviceLimit(_)), "{e}");
    assert!(
        e.to_string().contains("257x8") && e.to_string().contains("256"),
        "{e}"
    );
    // The renderer is still usable afterwards.
    assert_eq!(
        r.render(&scene, &camera(256, 8), &RenderOptions::default())
            .unwrap()
            .width,
        256
    );
}

#[test]
fn image_pixel_limit_is_checked_before_allocating() {
    let mut r = default_renderer();
    let scene = r.upload(&grid(4)).unwrap();
    r.set_max_image_pixels(32 * 24);
    assert!(r
        .render(&scene, &camera(32, 24), &RenderOptions::default())
        .is_ok());
    match r.render(&scene, &camera(33, 24), &RenderOptions::default()) {
        Err(Error::LimitExceeded { value, limit, .. }) => {
            assert_eq!((value, limit), (33 * 24, 32 * 24))
        }
        other => panic!("expected LimitExceeded, got {other:?}"),
    }
}

#[test]
fn uncaptured_gpu_errors_become_an_error_on_the_next_render_not_a_panic() {
    let mut r = default_renderer();
    let scene = r.upload(&grid(4)).unwrap();
    let cam = camera(16, 16);
    let good = r.render(&scene, &cam, &RenderOptions::default()).unwrap();
    // A validation error outside any error scope: MAP_READ may not be combined with STORAGE.
    // wgpu's default handler would panic here.
    let _bad = r.device().create_buffer(&wgpu::BufferDescriptor {
        label: Some("invalid on purpose"),
        size: 16,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    let e = r
        .render(&scene, &cam, &RenderOptions::default())
        .unwrap_err();
    assert!(matches!(e, Error::Gpu(_)), "{e}");
    assert!(e.to_string().contains("uncaptured"), "{e}");
    // Reported once; the next render works and gives the same picture.
    let again = r.render(&scene, &cam, &RenderOptions::default()).unwrap();
    assert_eq!(again.ids, good.ids);
    // A fault recorded by hand (as an embedder might) goes the same way.
    r.context().faults.report("injected fault");
    let e = r
        .render(&scene, &cam, &RenderOptions::default())
        .unwrap_err();
    assert!(e.to_string().contains("injected fault"), "{e}");
}

#[test]
fn a_large_render_is_split_into_several_submissions_with_the_same_result() {
    let g = grid(300);
    let cam = camera(96, 64);
    let mut r = default_renderer();
    let scene = r.upload(&g).unwrap();
    let whole = r.render(&scene, &cam, &RenderOptions::default()).unwrap();
    assert_eq!(r.last_stats().submissions, 1);
    // 96 × 64 × 300 = 1.8M tests; at most 200k per submission, over small dispatches.
    // The plain list: its chunks and tiles are what is under test (the default `auto` would
    // take the BVH, which has no triangle chunks).
    let opts = tuvcast::RayCasterOptions::default()
        .with_max_chunk(100)
        .with_max_tests_per_dispatch(64 * 64 * 100);
    let mut r = Renderer::with_context(context(tuvcast::gpu::context::wanted_limits), opts)
        .unwrap()
        .with_upload_options(tuvcast::UploadOptions::with_accel(tuvcast::Accel::None));
    let scene = r.upload(&g).unwrap();
    r.set_tests_per_submit(200_000);
    let split = r.render(&scene, &cam, &RenderOptions::default()).unwrap();
    let s = r.last_stats();
    // 2 tiles × (3 chunks + a resolve); each cast dispatch (64 × 64 × 100 = 409,600 tests) is
    // over the budget on its own, so it gets a submission to itself.
    assert_eq!(s.dispatches, 8, "{s:?}");
    assert_eq!(s.submissions, 8, "{s:?}");
    assert_eq!(s.tests, 96 * 64 * 300);
    assert_eq!(split.ids, whole.ids);
    assert_eq!(split.t, whole.t);
    assert!(whole.hit_count() > 0);
}

#[test]
fn identity_camera_matrix_is_invertible_sanity() {
    // Guards the helper above: a finite, invertible cam_to_world is accepted.
    assert!(Camera::new(
        4,
        4,
        tuvcast::Projection::from_vfov(4, 4, 1.0),
        DMat4::IDENTITY
    )
    .is_ok());
}

#[test]
fn a_lost_device_gives_errors_not_panics() {
    let mut r = default_renderer();
    let scene = r.upload(&grid(4)).unwrap();
    let cam = camera(16, 16);
    r.render(&scene, &cam, &RenderOptions::default()).unwrap();
    // `destroy` loses the device as a driver reset would, and fires the device-lost callback.
    r.device().destroy();
    let _ = r.device().poll(wgpu::PollType::wait_indefinitely());
    for _ in 0..2 {
        let e = r
            .render(&scene, &cam, &RenderOptions::default())
            .unwrap_err();
        assert!(matches!(e, Error::Gpu(_)), "{e}");
        assert!(e.to_string().contains("lost"), "{e}");
    }
    let e = r
        .upload(&grid(4))
        .err()
        .expect("upload on a lost device must fail");
    assert!(matches!(e, Error::Gpu(_)), "{e}");
}

/// `Scene::default()` (what a glTF file with no scene loads as) holds the closing total of its
/// triangle-id table like every other scene, so it uploads, and renders as all misses, on every
/// accel mode; a derived Default once left the table empty and the upload panicked.
#[test]
fn the_default_empty_scene_uploads_and_renders_all_misses_on_every_accel() {
    use tuvcast::accel::Accel;
    let scene = tuvcast::Scene::default();
    assert_eq!(scene.first_triangle(0), 0);
    for accel in [Accel::None, Accel::Bvh, Accel::TwoLevel, Accel::Auto] {
        let mut r = default_renderer();
        let mut upload = tuvcast::UploadOptions::default();
        upload.accel = accel;
        r.set_upload_options(upload);
        let gpu = r
            .upload_scene(&scene)
            .unwrap_or_else(|e| panic!("{accel:?}: {e}"));
        let frame = r
            .render(&gpu, &camera(8, 6), &RenderOptions::default())
            .unwrap();
        assert_eq!(frame.hit_count(), 0, "{accel:?}");
    }
}
