//! The embeddable pass on lavapipe: the example's frame (own raster + tuvcast in the same
//! encoder + composite), target validation, odd sizes, and buffer reuse.

use glam::DVec3;
#[path = "../../examples/embed/support.rs"]
mod support;

use support::{run_embed, scene_camera, texture};
use tuvcast::gpu::pass::{create_targets, BARY_FORMAT, DEPTH_FORMAT, IDS_FORMAT};
use tuvcast::lab::reference::ReferenceFrame;
use tuvcast::{
    Camera, Error, GpuContext, GpuScene, RayCaster, RenderOptions, Renderer, Targets, MISS_ID,
};

fn ctx() -> GpuContext {
    GpuContext::new()
        .unwrap_or_else(|e| panic!("no GPU (GPU tests fail, not skip, without an adapter): {e}"))
}

fn asset(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets")
        .join(name)
}

/// The example's composite shows tuvcast's depth shade exactly where tuvcast hit and the
/// application's raster everywhere else; tuvcast's depth target equals the Renderer's frame.
#[test]
fn example_frame_composites_tuvcast_over_the_raster() {
    let ctx = ctx();
    let scene = tuvcast::load(&asset("default.glb"), &Default::default()).unwrap();
    let camera = scene_camera(&scene, 96, 64).unwrap();
    let out = run_embed(&ctx.device, &ctx.queue, &scene, &camera).unwrap();
    assert_eq!((out.width, out.height), (96, 64));

    let mut r = Renderer::new(Default::default()).unwrap();
    let s = r.upload(&scene.geometry()).unwrap();
    let frame = r.render(&s, &camera, &RenderOptions::default()).unwrap();
    assert_eq!(
        bytemuck::cast_slice::<f32, u32>(&out.depth),
        bytemuck::cast_slice::<f32, u32>(&frame.t),
        "the pass in the application's encoder gives the Renderer's depth bit for bit"
    );

    let (mut hits, mut misses) = (0, 0);
    let mut raster_colours = std::collections::HashSet::new();
    for i in 0..frame.pixel_count() {
        let px = &out.composite[4 * i..4 * i + 4];
        if frame.ids[i] != MISS_ID {
            hits += 1;
            let g = (out.shade(frame.t[i]) * 255.0).round() as i32;
            for &c in &px[..3] {
                assert!(
                    (c as i32 - g).abs() <= 1,
                    "pixel {i}: composite {px:?}, want grey {g}"
                );
            }
            assert_eq!(px[3], 255);
        } else {
            misses += 1;
            assert_eq!(
                px,
                &out.raster[4 * i..4 * i + 4],
                "pixel {i}: a miss shows the raster"
            );
            raster_colours.insert(px.to_vec());
        }
    }
    assert!(hits > 1000 && misses > 500, "hits {hits}, misses {misses}");
    // The raster (two triangles over a clear colour, depth-tested) shows through in many colours.
    assert!(
        raster_colours.len() > 50,
        "{} raster colours",
        raster_colours.len()
    );
    // Near hits are brighter than far ones.
    let (near_i, far_i) = (0..frame.pixel_count())
        .filter(|&i| frame.ids[i] != MISS_ID)
        .fold((None::<usize>, None::<usize>), |(n, f), i| {
            let better = |o: Option<usize>, less: bool| match o {
                Some(j) if (frame.t[i] < frame.t[j]) != less => Some(j),
                _ => Some(i),
            };
            (better(n, true), better(f, false))
        });
    assert!(out.composite[4 * near_i.unwrap()] > out.composite[4 * far_i.unwrap()]);
}

fn cam(w: u32, h: u32) -> Camera {
    let c2w = tuvcast::look_at(DVec3::new(1.0, 1.2, 2.5), DVec3::ZERO, DVec3::Y).unwrap();
    Camera::perspective_vfov(w, h, 45.0, c2w).unwrap()
}

#[test]
fn bad_targets_are_errors_not_panics() {
    let ctx = ctx();
    let (d, q) = (&ctx.device, &ctx.queue);
    let scene = GpuScene::upload(d, q, &tuvcast::procedural::icosphere(1)).unwrap();
    let mut caster = RayCaster::new(d, Default::default()).unwrap();
    let camera = cam(16, 8);
    let good = create_targets(d, 16, 8, wgpu::TextureUsages::empty());
    let scope = d.push_error_scope(wgpu::ErrorFilter::Validation);
    use wgpu::TextureUsages as U;
    let wrong_format = [
        wgpu::TextureFormat::Rgba32Float,
        wgpu::TextureFormat::R32Float,
        wgpu::TextureFormat::R32Sint,
    ];
    let wants = [DEPTH_FORMAT, BARY_FORMAT, IDS_FORMAT];
    for slot in 0..3 {
        // A wrong format (each of them a valid storage format, so only tuvcast can object).
        let bad = texture(
            d,
            "test target",
            16,
            8,
            wrong_format[slot],
            U::STORAGE_BINDING,
        );
        // The right format without STORAGE_BINDING.
        let no_storage = texture(
            d,
            "test target",
            16,
            8,
            wants[slot],
            U::TEXTURE_BINDING | U::COPY_SRC,
        );
        // The right format at another size.
        let other_size = texture(d, "test target", 17, 8, wants[slot], U::STORAGE_BINDING);
        for (what, tex) in [
            ("format", &bad),
            ("STORAGE_BINDING", &no_storage),
            ("sizes differ", &other_size),
        ] {
            let mut t = [&good[0], &good[1], &good[2]];
            t[slot] = tex;
            let targets = Targets::new(t[0], t[1], t[2]);
            match caster.prepare(d, q, &scene, &camera, &targets, &RenderOptions::default()) {
                Err(Error::InvalidArgument(m)) => assert!(m.contains(what), "slot {slot}: {m}"),
                Err(e) => panic!("slot {slot} {what}: wrong error {e}"),
                Ok(_) => panic!("slot {slot} {what}: accepted"),
            }
        }
    }
    // A camera of another size than the targets.
    let targets = Targets::new(&good[0], &good[1], &good[2]);
    let e = caster
        .prepare(
            d,
            q,
            &scene,
            &cam(8, 16),
            &targets,
            &RenderOptions::default(),
        )
        .unwrap_err();
    assert!(matches!(e, Error::InvalidArgument(_)), "{e}");
    // Encode before any successful prepare is an error too.
    let fresh = RayCaster::new(d, Default::default()).unwrap();
    let mut enc = d.create_command_encoder(&Default::default());
    assert!(fresh.encode(&mut enc).is_err());
    // And the good targets work.
    caster
        .prepare(d, q, &scene, &camera, &targets, &RenderOptions::default())
        .unwrap();
    assert!(
        pollster::block_on(scope.pop()).is_none(),
        "no wgpu validation error was raised"
    );
}

/// Any size works: 1×1, 333×7, 7×333 and 17×1, each checked against the f64 reference.
#[test]
fn odd_target_sizes() {
    let g = tuvcast::procedural::icosphere(2);
    let mut r = Renderer::new(Default::default()).unwrap();
    let s = r.upload(&g).unwrap();
    for (w, h) in [(1, 1), (333, 7), (7, 333), (17, 1)] {
        let c2w = tuvcast::look_at(DVec3::new(0.3, 0.2, 3.0), DVec3::ZERO, DVec3::Y).unwrap();
        let camera = Camera::perspective_vfov(w, h, 30.0, c2w).unwrap();
        let f = r.render(&s, &camera, &RenderOptions::default()).unwrap();
        assert_eq!((f.width, f.height, f.ids.len()), (w, h, (w * h) as usize));
        let reference = ReferenceFrame::render(&g, &camera, 0.0, f64::INFINITY, 2e-6);
        let mut hits = 0;
        for i in 0..f.pixel_count() {
            if reference.near_edge[i] {
                continue;
            }
            match reference.hits[i] {
                None => assert_eq!(f.ids[i], MISS_ID, "{w}x{h} pixel {i}"),
                Some(hh) => {
                    hits += 1;
                    assert_eq!(f.ids[i], hh.id, "{w}x{h} pixel {i}");
                    assert!(
                        (f.t[i] as f64 - hh.t).abs() <= 1e-5 * hh.t,
                        "{w}x{h} pixel {i}"
                    );
                }
            }
        }
        assert!(hits > 0, "{w}x{h}: the sphere is in the middle of the view");
    }
}

/// Scratch and scene buffers are reused: the same size again does not grow them, and a
/// smaller size after a larger one reuses the larger buffers.
#[test]
fn resize_and_reupload_reuse_buffers() {
    let ctx = ctx();
    let (d, q) = (&ctx.device, &ctx.queue);
    let mut scene = GpuScene::upload(d, q, &tuvcast::procedural::icosphere(2)).unwrap();
    let mut caster = RayCaster::new(d, Default::default()).unwrap();
    assert_eq!(caster.scratch_bytes(), 0);
    let prepare = |caster: &mut RayCaster, scene: &GpuScene, w: u32, h: u32| {
        let t = create_targets(d, w, h, wgpu::TextureUsages::empty());
        let targets = Targets::new(&t[0], &t[1], &t[2]);
        caster
            .prepare(d, q, scene, &cam(w, h), &targets, &RenderOptions::default())
            .unwrap();
        let mut enc = d.create_command_encoder(&Default::default());
        caster.encode(&mut enc).unwrap();
        q.submit([enc.finish()]);
        caster.scratch_bytes()
    };
    let at_64 = prepare(&mut caster, &scene, 64, 48);
    assert!(
        at_64 >= 64 * 48 * 16,
        "hits buffer of 16 bytes per pixel: {at_64}"
    );
    for _ in 0..5 {
        assert_eq!(
            prepare(&mut caster, &scene, 64, 48),
            at_64,
            "same size again"
        );
    }
    let at_128 = prepare(&mut caster, &scene, 128, 96);
    assert!(at_128 > at_64);
    assert_eq!(
        prepare(&mut caster, &scene, 32, 24),
        at_128,
        "shrinking reuses"
    );
    assert_eq!(prepare(&mut caster, &scene, 64, 48), at_128);
    assert_eq!(prepare(&mut caster, &scene, 128, 96), at_128);

    // Scene re-upload: same or smaller geometry keeps the buffers; larger grows them once.
    let cap = scene.capacity_bytes();
    for _ in 0..3 {
        scene
            .update(d, q, &tuvcast::procedural::icosphere(2))
            .unwrap();
        assert_eq!(scene.capacity_bytes(), cap);
    }
    scene
        .update(d, q, &tuvcast::procedural::icosphere(1))
        .unwrap();
    assert_eq!(scene.capacity_bytes(), cap);
    scene
        .update(d, q, &tuvcast::procedural::icosphere(3))
        .unwrap();
    let grown = scene.capacity_bytes();
    assert!(grown > cap);
    scene
        .update(d, q, &tuvcast::procedural::icosphere(2))
        .unwrap();
    assert_eq!(scene.capacity_bytes(), grown);
    // The caster still renders the re-uploaded scene (bind groups rebuilt by prepare).
    prepare(&mut caster, &scene, 64, 48);
    d.poll(wgpu::PollType::wait_indefinitely()).unwrap();
}

#[test]
fn from_scene_uploads_the_flattened_geometry() {
    let ctx = ctx();
    let scene = tuvcast::load(&asset("transforms.gltf"), &Default::default()).unwrap();
    let s = GpuScene::from_scene(&ctx.device, &ctx.queue, &scene).unwrap();
    assert_eq!(s.triangle_count() as usize, scene.triangle_count());
    assert_eq!(s.vertex_count() as usize, scene.vertex_count());
}
