//! Many views in one call (`Renderer::render_many`, `RayCaster::prepare_views`): view k
//! equals a single render of camera k bit for bit (the same kernels and parameters, so no
//! tolerance), for the flat BVH, two levels and the plain list with the default kernel, past
//! batch boundaries (a small batch forced through `Renderer::set_max_views_per_batch`), with
//! budgets that force the continuation (what Mesa 22.3 needs; `scripts/test.sh` runs this
//! binary there too), embedded into caller-owned layered targets, and the refusals.
//! GPU tests fail, not skip, without an adapter.

use glam::DVec3;
use tuvcast::gpu::budget::MIN_BVH_BUDGET;
use tuvcast::gpu::kit::{copy_rows, read_rows};
use tuvcast::gpu::pass::{create_instance_target, create_layered_targets, create_targets};
use tuvcast::lab::instanced::{sphere_field, Arrangement, FieldSpec};
use tuvcast::{
    Accel, BvhKernel, Camera, Error, Frame, GpuContext, Projection, RayCaster, RayCasterOptions,
    RenderOptions, Renderer, Scene, Targets, UploadOptions,
};

const W: u32 = 40;
const H: u32 = 30;

fn default_scene() -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/default.glb");
    tuvcast::load(&path, &Default::default()).unwrap()
}

fn instanced_scene() -> Scene {
    sphere_field(&FieldSpec::new(27, 320)).scene().unwrap()
}

/// Seven cameras around `scene` in every camera form: look-at from several sides (one from
/// below, one close), pinhole intrinsics with an off-centre principal point, orthographic.
fn cameras(scene: &Scene) -> Vec<Camera> {
    let b = scene.bounds();
    let (c, r) = (b.center(), (b.max - b.min).length().max(1e-3));
    let look = |d: DVec3, k: f64| {
        let pose = tuvcast::look_at(c + d.normalize() * r * k, c, DVec3::Y).unwrap();
        Camera::new(W, H, Projection::from_vfov(W, H, 50f64.to_radians()), pose).unwrap()
    };
    let pose = tuvcast::look_at(c + DVec3::new(0.3, 0.4, 1.0) * r, c, DVec3::Y).unwrap();
    let (fx, cx, cy) = (45.0, 17.0, 16.5);
    vec![
        Camera::framing(&b, W, H).unwrap(),
        look(DVec3::new(1.0, 0.5, 1.0), 1.2),
        look(DVec3::new(-1.0, 0.2, 0.3), 1.5),
        look(DVec3::new(0.2, -1.0, 0.4), 1.3),
        look(DVec3::new(0.0, 0.1, -1.0), 0.6),
        Camera::new(W, H, Projection::Perspective { fx, fy: fx, cx, cy }, pose).unwrap(),
        Camera::new(
            W,
            H,
            Projection::Orthographic {
                width: r * W as f64 / H as f64,
                height: r,
            },
            pose,
        )
        .unwrap(),
    ]
}

fn renderer(opts: RayCasterOptions, accel: Accel) -> Renderer {
    Renderer::new(opts)
        .unwrap_or_else(|e| panic!("no GPU (GPU tests fail, not skip, without an adapter): {e}"))
        .with_upload_options(UploadOptions::with_accel(accel))
}

/// That `a` and `b` hold the same bits everywhere.
fn same_bits(label: &str, a: &Frame, b: &Frame) {
    assert_eq!((a.width, a.height), (b.width, b.height), "{label}: size");
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(a.ids, b.ids, "{label}: ids");
    assert_eq!(bits(&a.t), bits(&b.t), "{label}: t");
    assert_eq!(bits(&a.z), bits(&b.z), "{label}: z");
    let uv = |f: &Frame| bits(bytemuck::cast_slice::<[f32; 2], f32>(&f.uv));
    assert_eq!(uv(a), uv(b), "{label}: uv");
}

/// render_many of `cams` against one render per camera, on one renderer (batches of `batch`).
fn check_many(label: &str, r: &mut Renderer, scene: &Scene, batch: u32) {
    let gpu = r.upload_scene(scene).unwrap();
    let cams = cameras(scene);
    let opts = RenderOptions::default();
    let singles: Vec<Frame> = (cams.iter())
        .map(|c| r.render(&gpu, c, &opts).unwrap())
        .collect();
    r.set_max_views_per_batch(batch);
    let stack = r.render_many(&gpu, &cams, &opts).unwrap();
    assert_eq!((stack.views, stack.height, stack.width()), (7, H, W));
    assert!(stack.all.hit_count() > 0, "{label}: nothing hit");
    for (k, single) in singles.iter().enumerate() {
        same_bits(&format!("{label}, view {k}"), &stack.view(k as u32), single);
    }
}

#[test]
fn every_view_equals_its_single_render_bit_for_bit_in_every_accel() {
    let (plain, inst) = (default_scene(), instanced_scene());
    for (accel, scene) in [
        (Accel::None, &plain),
        (Accel::Bvh, &plain),
        (Accel::TwoLevel, &inst),
        (Accel::Bvh, &inst),
    ] {
        let opts = RayCasterOptions::default();
        assert_eq!(opts.bvh_kernel, BvhKernel::WideQuad, "the default kernel");
        let mut r = renderer(opts, accel);
        // One batch of all seven, then batches of 3, 3, 1 (past two boundaries).
        for batch in [u32::MAX, 3] {
            check_many(&format!("{accel:?}, batch {batch}"), &mut r, scene, batch);
        }
    }
}

/// The smallest budget leaves every ray to the continuation (as Mesa 22.3's loop limit does),
/// and one continuation round per plan in two levels leaves rays to more rounds
/// (`RayCaster::is_complete` false): every view still equals its single render.
#[test]
fn continuations_and_extra_rounds_keep_every_view_bit_for_bit() {
    let opts = RayCasterOptions::default()
        .with_bvh_budget(MIN_BVH_BUDGET)
        .with_two_level_round(1);
    let mut r = renderer(opts, Accel::Bvh);
    check_many("flat, tiny budget", &mut r, &default_scene(), 2);
    let mut r = renderer(opts, Accel::TwoLevel);
    // Random overlapping spheres: rays that meet several instances need several rounds (the
    // scene of two_level_api's rounds test).
    let spec = FieldSpec::new(64, 1280).with_arrangement(Arrangement::Random);
    check_many(
        "two-level, tiny budget",
        &mut r,
        &sphere_field(&spec).scene().unwrap(),
        2,
    );
    assert!(
        r.last_stats().continuation_rounds > 0,
        "{:?}",
        r.last_stats()
    );
}

/// The embeddable form: `prepare_views` into caller-owned layered targets (with an instance
/// target), `encode_views` into the caller's encoder; layer k equals a single prepare of
/// camera k into `Targets`.
#[test]
fn embedded_views_fill_each_layer_as_a_single_view_fills_its_targets() {
    let ctx = GpuContext::new()
        .unwrap_or_else(|e| panic!("no GPU (GPU tests fail, not skip, without an adapter): {e}"));
    let (dev, queue) = (&ctx.device, &ctx.queue);
    let scene = instanced_scene();
    let up = UploadOptions::with_accel(Accel::TwoLevel);
    let gpu = tuvcast::GpuScene::upload_scene(dev, queue, &scene, &up, Default::default()).unwrap();
    let cams = cameras(&scene);
    let n = cams.len() as u32;
    let usage = wgpu::TextureUsages::COPY_SRC;
    let layered = create_layered_targets(dev, W, H, n, usage);
    let inst_layers = create_layered_targets(dev, W, H, n, usage);
    let [d, b, i] = &layered;
    let targets = Targets::new(d, b, i).with_instance(&inst_layers[2]);
    let mut caster = RayCaster::new(dev, RayCasterOptions::default()).unwrap();
    let opts = RenderOptions::default();
    caster
        .prepare_views(dev, queue, &gpu, &cams, &targets, &opts)
        .unwrap();
    assert_eq!(caster.view_count(), cams.len());
    assert!(caster.views_complete());
    let mut enc = dev.create_command_encoder(&Default::default());
    caster.encode_views(&mut enc).unwrap();
    queue.submit([enc.finish()]);
    let mut single = RayCaster::new(dev, RayCasterOptions::default()).unwrap();
    let one = create_targets(dev, W, H, usage);
    let one_inst = create_instance_target(dev, W, H, usage);
    let t1 = Targets::new(&one[0], &one[1], &one[2]).with_instance(&one_inst);
    for (k, cam) in cams.iter().enumerate() {
        single.prepare(dev, queue, &gpu, cam, &t1, &opts).unwrap();
        let mut enc = dev.create_command_encoder(&Default::default());
        single.encode(&mut enc).unwrap();
        let want: Vec<_> = [&one[0], &one[1], &one[2], &one_inst]
            .iter()
            .zip([4, 8, 4, 4])
            .map(|(t, bpp)| copy_rows(dev, &mut enc, t, bpp))
            .collect();
        let got: Vec<_> = [d, b, i, &inst_layers[2]]
            .iter()
            .zip([4u32, 8, 4, 4])
            .map(|(t, bpp)| copy_layer(dev, &mut enc, t, k as u32, bpp))
            .collect();
        queue.submit([enc.finish()]);
        for (j, ((w, g), bpp)) in want.iter().zip(&got).zip([4, 8, 4, 4]).enumerate() {
            let w = read_rows(dev, w, W, H, bpp).unwrap();
            let g = read_rows(dev, g, W, H, bpp).unwrap();
            assert!(w == g, "view {k}, target {j} differs");
        }
    }
}

/// Layer `k` of `tex` into a new readback buffer (rows padded as `read_rows` reads them).
fn copy_layer(
    dev: &wgpu::Device,
    enc: &mut wgpu::CommandEncoder,
    tex: &wgpu::Texture,
    k: u32,
    bpp: u32,
) -> wgpu::Buffer {
    let row = tuvcast::gpu::kit::padded_row_bytes(tex.width(), bpp);
    let buf = tuvcast::gpu::kit::create(
        dev,
        "test layer",
        row as u64 * tex.height() as u64,
        wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
    );
    enc.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture: tex,
            mip_level: 0,
            origin: wgpu::Origin3d { x: 0, y: 0, z: k },
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buf,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(tex.height()),
            },
        },
        wgpu::Extent3d {
            width: tex.width(),
            height: tex.height(),
            depth_or_array_layers: 1,
        },
    );
    buf
}

#[test]
fn mixed_sizes_no_cameras_and_too_few_layers_are_refused() {
    let mut r = renderer(RayCasterOptions::default(), Accel::Bvh);
    let scene = default_scene();
    let gpu = r.upload_scene(&scene).unwrap();
    let opts = RenderOptions::default();
    let mut cams = cameras(&scene);
    cams.push(cams[0].with_size(W + 1, H).unwrap());
    let e = r.render_many(&gpu, &cams, &opts).unwrap_err();
    assert!(
        matches!(&e, Error::InvalidArgument(m) if m.contains("camera 7")),
        "{e}"
    );
    let e = r.render_many(&gpu, &[], &opts).unwrap_err();
    assert!(matches!(e, Error::InvalidArgument(_)), "{e}");

    let ctx = r.context();
    let t = create_layered_targets(&ctx.device, W, H, 2, wgpu::TextureUsages::empty());
    let targets = Targets::new(&t[0], &t[1], &t[2]);
    let mut caster = RayCaster::new(&ctx.device, RayCasterOptions::default()).unwrap();
    let three = &cams[..3];
    let e =
        (caster.prepare_views(&ctx.device, &ctx.queue, &gpu, three, &targets, &opts)).unwrap_err();
    assert!(
        matches!(&e, Error::InvalidArgument(m) if m.contains("at least 3 layers")),
        "{e}"
    );
    assert_eq!(caster.view_count(), 0);
}
