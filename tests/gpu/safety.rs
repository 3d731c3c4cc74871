//! The holes through which safe calls could put out-of-range data in front of the trusted
//! (unchecked) shaders, each closed: a BVH of another geometry or a malformed one is refused
//! at upload; a pass prepared before `GpuScene::update` refuses to encode with its stale bind
//! groups, and once prepared again gives the fresh upload's answer; the count pass refuses
//! BVH scenes (split or not); a multi-mip target is an `Error`, not a wgpu validation error.
//! Each test pins the accel it means. Runs on lavapipe; fails (never skips) without an adapter.

use glam::DVec3;
use tuvcast::accel::{BuildConfig, Bvh, BvhError, CheckedBvh};
use tuvcast::gpu::kit::{copy_rows, read_pod, read_rows};
use tuvcast::gpu::pass::create_targets;
use tuvcast::lab::count::{Ray32, RayCounter};
use tuvcast::procedural::{icosphere, random_soup};
use tuvcast::{
    Accel, Camera, Error, Geometry, GpuContext, GpuScene, Method, RayBatch, RayCaster,
    RayCasterOptions, RayDesc, RayHit, RenderOptions, Targets, UploadOptions,
};

fn ctx() -> GpuContext {
    GpuContext::new()
        .unwrap_or_else(|e| panic!("no GPU (GPU tests fail, not skip, without an adapter): {e}"))
}

fn upload(ctx: &GpuContext, g: &Geometry, accel: Accel) -> GpuScene {
    let opts = UploadOptions::with_accel(accel);
    GpuScene::upload_accel(&ctx.device, &ctx.queue, g, &opts, Method::default()).unwrap()
}

fn camera(w: u32, h: u32) -> Camera {
    let c2w = tuvcast::look_at(DVec3::new(0.4, 0.7, 3.0), DVec3::ZERO, DVec3::Y).unwrap();
    Camera::perspective_vfov(w, h, 45.0, c2w).unwrap()
}

#[test]
fn a_bvh_of_another_geometry_is_refused_at_upload() {
    let ctx = ctx();
    let g = random_soup(64, 11, 0.3);
    // As many triangles, 300 more vertices: the upload checked only the triangle count, and
    // `load_pos` would have read up to index 491 of a 192-vertex buffer.
    let mut other = g.clone();
    other.positions.splice(0..0, vec![glam::Vec3::ZERO; 300]);
    for t in &mut other.triangles {
        *t = t.map(|i| i + 300);
    }
    let bvh = Bvh::build(&other, &BuildConfig::default()).unwrap();
    let err = GpuScene::upload_bvh(&ctx.device, &ctx.queue, &g, &bvh).err();
    assert!(
        matches!(
            err,
            Some(Error::InvalidBvh(BvhError::VertexOutOfRange {
                vertices: 192,
                ..
            }))
        ),
        "{err:?}"
    );
    // Its own geometry's BVH uploads.
    let own = Bvh::build(&g, &BuildConfig::default()).unwrap();
    let s = GpuScene::upload_bvh(&ctx.device, &ctx.queue, &g, &own).unwrap();
    assert_eq!(s.accel(), Accel::Bvh);
}

#[test]
fn a_malformed_bvh_is_refused_at_upload() {
    let ctx = ctx();
    let g = random_soup(64, 12, 0.3);
    let good = Bvh::build(&g, &BuildConfig::default())
        .unwrap()
        .into_parts();
    let inner = good.nodes.iter().position(|n| !n.is_leaf()).unwrap();
    let leaf = good.nodes.iter().rposition(|n| n.is_leaf()).unwrap();
    let mut out_of_range = good.clone();
    out_of_range.nodes[inner].index = 1 << 20;
    let mut cycle = good.clone();
    cycle.nodes[inner].index = 0;
    let mut past_end = good.clone();
    past_end.nodes[leaf].count += 3;
    let mut lying = good.clone();
    lying.depth = 0;
    for (what, parts) in [
        ("child out of range", out_of_range),
        ("cycle", cycle),
        ("leaf past the end", past_end),
        ("lying depth", lying),
    ] {
        let bvh = Bvh::from_parts(parts);
        let err = GpuScene::upload_bvh(&ctx.device, &ctx.queue, &g, &bvh).err();
        assert!(matches!(err, Some(Error::InvalidBvh(_))), "{what}: {err:?}");
    }
    // The checked path: a proof made once uploads as the plain call does.
    let bvh = Bvh::from_parts(good);
    let checked = CheckedBvh::new(&bvh, &g).unwrap();
    GpuScene::upload_checked_bvh(&ctx.device, &ctx.queue, &checked, Method::default()).unwrap();
}

/// Depth bits and ids of one view through the embedded pass.
fn cast(ctx: &GpuContext, caster: &mut RayCaster, scene: &GpuScene, cam: &Camera) -> Vec<u32> {
    let (d, q) = (&ctx.device, &ctx.queue);
    let (w, h) = (cam.width(), cam.height());
    let [depth, bary, ids] = create_targets(d, w, h, wgpu::TextureUsages::COPY_SRC);
    let targets = Targets::new(&depth, &bary, &ids);
    caster
        .prepare(d, q, scene, cam, &targets, &RenderOptions::default())
        .unwrap();
    let mut out = Vec::new();
    for tex in [&depth, &ids] {
        let mut enc = d.create_command_encoder(&Default::default());
        caster.encode(&mut enc).unwrap();
        let buf = copy_rows(d, &mut enc, tex, 4);
        q.submit([enc.finish()]);
        out.extend(bytemuck::cast_slice::<u8, u32>(&read_rows(d, &buf, w, h, 4).unwrap()).to_vec());
    }
    out
}

/// prepare → update (more vertices and triangles: the buffers grow) → encode used the old bind
/// group: old, smaller positions with new indices. Now encode refuses, and after prepare
/// again the updated scene gives the fresh upload's answer bit for bit.
#[test]
fn a_caster_prepared_before_update_refuses_then_matches_a_fresh_upload() {
    let ctx = ctx();
    let (d, q) = (&ctx.device, &ctx.queue);
    let (small, big) = (icosphere(1), icosphere(3));
    let cam = camera(32, 24);
    for accel in [Accel::None, Accel::Bvh] {
        let mut caster = RayCaster::new(d, Default::default()).unwrap();
        let mut scene = upload(&ctx, &small, accel);
        let before = cast(&ctx, &mut caster, &scene, &cam);
        assert_eq!(scene.generation(), 0);
        scene.update(d, q, &big).unwrap();
        assert_eq!(scene.generation(), 1);
        let mut enc = d.create_command_encoder(&Default::default());
        let err = caster.encode(&mut enc).err();
        assert!(
            matches!(err, Some(Error::InvalidArgument(ref m)) if m.contains("prepare again")),
            "{accel:?}: {err:?}"
        );
        let updated = cast(&ctx, &mut caster, &scene, &cam);
        let fresh = cast(&ctx, &mut caster, &upload(&ctx, &big, accel), &cam);
        assert_eq!(updated, fresh, "{accel:?}: updated vs fresh upload");
        assert_ne!(
            updated, before,
            "{accel:?}: the views differ, so the test can tell"
        );
    }
}

#[test]
fn a_ray_batch_prepared_before_update_refuses_then_matches_a_fresh_upload() {
    let ctx = ctx();
    let (d, q) = (&ctx.device, &ctx.queue);
    let (small, big) = (icosphere(1), icosphere(3));
    let cam = camera(16, 12);
    let rays: Vec<RayDesc> = (0..cam.height())
        .flat_map(|r| (0..cam.width()).map(move |c| (c, r)))
        .map(|(c, r)| {
            let ray = cam.pixel_ray(c, r);
            RayDesc {
                origin: ray.origin.as_vec3().to_array(),
                t_min: 0.0,
                dir: ray.dir.as_vec3().to_array(),
                t_max: f32::INFINITY,
            }
        })
        .collect();
    let n = rays.len() as u32;
    use wgpu::BufferUsages as U;
    let bytes = n as u64 * std::mem::size_of::<RayHit>() as u64;
    let buf = |usage| {
        d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("test"),
            size: bytes,
            usage,
            mapped_at_creation: false,
        })
    };
    let (ray_buf, hit_buf, back) = (
        buf(U::STORAGE | U::COPY_DST),
        buf(U::STORAGE | U::COPY_SRC),
        buf(U::MAP_READ | U::COPY_DST),
    );
    q.write_buffer(&ray_buf, 0, bytemuck::cast_slice(&rays));
    let run = |batch: &mut RayBatch, scene: &GpuScene| -> Vec<RayHit> {
        batch.prepare(d, q, scene, &ray_buf, n, &hit_buf).unwrap();
        let mut enc = d.create_command_encoder(&Default::default());
        batch.encode(&mut enc).unwrap();
        enc.copy_buffer_to_buffer(&hit_buf, 0, &back, 0, bytes);
        q.submit([enc.finish()]);
        read_pod(d, &back, n as usize).unwrap()
    };
    for accel in [Accel::None, Accel::Bvh] {
        let mut batch = RayBatch::new(d, Default::default()).unwrap();
        let mut scene = upload(&ctx, &small, accel);
        let before = run(&mut batch, &scene);
        scene.update(d, q, &big).unwrap();
        let mut enc = d.create_command_encoder(&Default::default());
        let err = batch.encode(&mut enc).err();
        assert!(
            matches!(err, Some(Error::InvalidArgument(_))),
            "{accel:?}: {err:?}"
        );
        let updated = run(&mut batch, &scene);
        let fresh = run(&mut batch, &upload(&ctx, &big, accel));
        assert_eq!(updated, fresh, "{accel:?}: updated vs fresh upload");
        assert_ne!(
            updated, before,
            "{accel:?}: the answers differ, so the test can tell"
        );
    }
}

/// The count pass tests every triangle of the plain list and knows nothing of the BVH's
/// bindings or its reordering; on a BVH scene it would bind only the first triangle binding
/// and report reordered ids, so it refuses one, whether its triangles fit one binding or are
/// split over two (a 4 KiB binding holds 256 triangles; the icosphere has 320 on 162 vertices,
/// and leaves of 16 keep the nodes within their three bindings).
#[test]
fn the_count_pass_refuses_bvh_scenes_even_split_ones() {
    let g = icosphere(2);
    let rays = [Ray32 {
        orig: glam::Vec3::new(0.0123, 0.0456, 5.0),
        dir: glam::Vec3::NEG_Z,
    }];
    let mut opts = UploadOptions::with_accel(Accel::Bvh);
    opts.bvh_build.max_leaf = 16;
    for small in [false, true] {
        let ctx = GpuContext::with_limits(|a| {
            let mut l = tuvcast::gpu::context::wanted_limits(a);
            if small {
                l.max_storage_buffer_binding_size = 4096;
            }
            l
        })
        .unwrap();
        let (d, q) = (&ctx.device, &ctx.queue);
        let counter = RayCounter::new(d, Method::default()).unwrap();
        let bvh = GpuScene::upload_accel(d, q, &g, &opts, Method::default()).unwrap();
        let err = counter.run(d, q, &bvh, &rays, 0.0, f32::INFINITY).err();
        assert!(
            matches!(err, Some(Error::InvalidArgument(_))),
            "small bindings {small}: {err:?}"
        );
        // The plain list it does count (with small bindings the list does not fit one).
        if !small {
            let list = upload(&ctx, &g, Accel::None);
            let out = counter.run(d, q, &list, &rays, 0.0, f32::INFINITY).unwrap();
            assert_eq!(
                (out.len(), out[0].count),
                (1, 2),
                "the ray crosses the sphere twice"
            );
        }
    }
}

/// The scene's BVH stays one built on its own geometry, the way it was asked for: `update`
/// rebuilds it with the upload's build configuration (leaves of 1 here), not the default.
#[test]
fn update_rebuilds_the_bvh_with_the_uploads_build_config() {
    let ctx = ctx();
    let (d, q) = (&ctx.device, &ctx.queue);
    let mut opts = UploadOptions::with_accel(Accel::Bvh);
    opts.bvh_build.max_leaf = 1;
    let g = icosphere(2);
    let mut scene = GpuScene::upload_accel(d, q, &g, &opts, Method::default()).unwrap();
    let leaves = |s: &GpuScene| s.bvh_info().unwrap().leaf_count;
    assert_eq!(leaves(&scene), g.triangle_count(), "one triangle per leaf");
    scene.update(d, q, &icosphere(3)).unwrap();
    assert_eq!(leaves(&scene), icosphere(3).triangle_count());
}

/// A hand-built geometry whose `mirrored` is shorter than its triangle list: the BVH upload
/// reordered the flags with `Bvh::reorder`, which indexed past the short list and panicked.
/// Now an absent flag is false (as the plain upload always packed it), with the method that
/// reads the flags (mt97-cull) and without.
#[test]
fn a_short_mirrored_list_uploads_as_unmirrored() {
    let ctx = ctx();
    let (d, q) = (&ctx.device, &ctx.queue);
    let mut g = icosphere(2);
    let full = g.clone();
    g.mirrored.truncate(7);
    let cam = camera(24, 16);
    for method in [Method::default(), Method::Mt97Cull] {
        let mut caster =
            RayCaster::new(d, RayCasterOptions::default().with_method(method)).unwrap();
        let opts = UploadOptions::with_accel(Accel::Bvh);
        let short = GpuScene::upload_accel(d, q, &g, &opts, method).unwrap();
        let whole = GpuScene::upload_accel(d, q, &full, &opts, method).unwrap();
        assert_eq!(
            cast(&ctx, &mut caster, &short, &cam),
            cast(&ctx, &mut caster, &whole, &cam),
            "{method:?}"
        );
    }
}

#[test]
fn a_multi_mip_target_is_an_error_not_a_wgpu_validation_error() {
    let ctx = ctx();
    let d = &ctx.device;
    let scene = upload(&ctx, &icosphere(1), Accel::None);
    let mut caster = RayCaster::new(d, Default::default()).unwrap();
    let [depth, bary, ids] = create_targets(d, 16, 8, wgpu::TextureUsages::empty());
    let scope = d.push_error_scope(wgpu::ErrorFilter::Validation);
    let mips = d.create_texture(&wgpu::TextureDescriptor {
        label: Some("two mips"),
        size: wgpu::Extent3d {
            width: 16,
            height: 8,
            depth_or_array_layers: 1,
        },
        mip_level_count: 2,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: tuvcast::gpu::pass::IDS_FORMAT,
        usage: wgpu::TextureUsages::STORAGE_BINDING,
        view_formats: &[],
    });
    for (slot, targets) in [
        Targets::new(&depth, &bary, &mips),
        Targets::new(&mips, &bary, &ids),
    ]
    .iter()
    .enumerate()
    {
        let err = targets.validate().err();
        assert!(
            matches!(err, Some(Error::InvalidArgument(ref m)) if slot == 1 || m.contains("mip")),
            "slot {slot}: {err:?}"
        );
        let r = caster.prepare(
            d,
            &ctx.queue,
            &scene,
            &camera(16, 8),
            targets,
            &RenderOptions::default(),
        );
        assert!(matches!(r, Err(Error::InvalidArgument(_))), "slot {slot}");
    }
    let uncaught = pollster::block_on(scope.pop());
    assert!(uncaught.is_none(), "wgpu saw: {uncaught:?}");
}
