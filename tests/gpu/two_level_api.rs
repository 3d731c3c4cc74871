//! Two levels through the library's other paths: instances moved in place
//! (`GpuScene::set_instance_transforms`) against fresh uploads, frame by frame, through one
//! embedded `RayCaster` prepared once; ray batches (`Renderer::cast_rays`) against the flat
//! BVH; the continuation's rounds past the plan's own; and the refusals.
//! GPU tests fail, not skip, without an adapter.

use glam::{DMat4, DQuat, DVec3, Vec3};
use tuvcast::gpu::kit::{copy_rows, read_rows};
use tuvcast::gpu::pass::create_targets;
use tuvcast::lab::instanced::{sphere_field, Arrangement, FieldSpec};
use tuvcast::{
    Accel, Camera, GpuContext, GpuScene, Method, RayCaster, RayCasterOptions, RayDesc,
    RenderOptions, Scene, Targets, UploadOptions, MISS_ID,
};

use crate::common::gpu::renderer;
use crate::two_level::{diff, render, T_REL};

const W: u32 = 64;
const H: u32 = 48;

fn ctx() -> GpuContext {
    GpuContext::new()
        .unwrap_or_else(|e| panic!("no GPU (GPU tests fail, not skip, without an adapter): {e}"))
}

fn upload(ctx: &GpuContext, scene: &Scene) -> GpuScene {
    let opts = UploadOptions::with_accel(Accel::TwoLevel);
    GpuScene::upload_scene(&ctx.device, &ctx.queue, scene, &opts, Method::default()).unwrap()
}

/// Frame `f`'s transforms: every instance turned about its own axis and moved along x by an
/// amount that depends on its id and the frame.
fn frame_worlds(scene: &Scene, f: usize) -> Vec<DMat4> {
    let first: Vec<DMat4> = (scene.instance_ranges().iter())
        .map(|r| scene.instances()[r.start].world)
        .collect();
    (first.iter().enumerate())
        .map(|(i, w)| {
            let a = 0.3 * f as f64 + 0.01 * i as f64;
            let turn = DMat4::from_quat(DQuat::from_axis_angle(
                DVec3::new(1.0, 2.0, 3.0).normalize(),
                a,
            ));
            DMat4::from_translation(DVec3::new(0.2 * f as f64, 0.0, 0.0)) * *w * turn
        })
        .collect()
}

/// `scene` with instance `i` at `worlds[i]` (every primitive of the instance).
fn moved(scene: &Scene, worlds: &[DMat4]) -> Scene {
    let (meshes, mut instances, cameras) = scene.clone().into_parts();
    for i in &mut instances {
        i.world = worlds[i.id as usize];
    }
    Scene::new(meshes, instances, cameras).unwrap()
}

/// `textures` (4-byte texels) after one embedded cast of the prepared `caster`.
fn cast(ctx: &GpuContext, caster: &RayCaster, textures: &[&wgpu::Texture]) -> Vec<Vec<u8>> {
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    caster.encode(&mut enc).unwrap();
    assert!(caster.is_complete(), "this small scene needs one round");
    let bufs: Vec<_> = (textures.iter())
        .map(|t| copy_rows(&ctx.device, &mut enc, t, 4))
        .collect();
    ctx.queue.submit([enc.finish()]);
    (bufs.iter())
        .map(|b| read_rows(&ctx.device, b, W, H, 4).unwrap())
        .collect()
}

/// The embedded tests' scene: 30 spheres on a grid, every fourth mirrored, its camera, and
/// targets that can be read back.
fn mirrored_field() -> (GpuContext, Scene, Camera, [wgpu::Texture; 3]) {
    let ctx = ctx();
    let layout = sphere_field(&FieldSpec::new(30, 320).with_mirror_every(4));
    let scene = layout.scene().unwrap();
    let cam = layout.camera(W, H).unwrap();
    let targets = create_targets(&ctx.device, W, H, wgpu::TextureUsages::COPY_SRC);
    (ctx, scene, cam, targets)
}

#[test]
fn moved_instances_render_like_fresh_uploads_through_one_prepared_caster() {
    let (ctx, scene, cam, targets) = mirrored_field();
    let t = Targets::new(&targets[0], &targets[1], &targets[2]);
    let opts = RenderOptions::default();
    let mut moving = upload(&ctx, &scene);
    let mut caster = RayCaster::new(&ctx.device, RayCasterOptions::default()).unwrap();
    // Prepared once: the moves keep its bind groups valid (no new `prepare`).
    caster
        .prepare(&ctx.device, &ctx.queue, &moving, &cam, &t, &opts)
        .unwrap();
    let gen = moving.generation();
    let mut fresh_caster = RayCaster::new(&ctx.device, RayCasterOptions::default()).unwrap();
    let mut changed = 0;
    let mut last = None;
    for f in 0..5 {
        let worlds = frame_worlds(&scene, f);
        moving.set_instance_transforms(&ctx.queue, &worlds).unwrap();
        let got = cast(&ctx, &caster, &[&targets[0], &targets[2]]);
        let fresh = upload(&ctx, &moved(&scene, &worlds));
        fresh_caster
            .prepare(&ctx.device, &ctx.queue, &fresh, &cam, &t, &opts)
            .unwrap();
        let want = cast(&ctx, &fresh_caster, &[&targets[0], &targets[2]]);
        assert_eq!(
            got, want,
            "frame {f}: moved in place vs uploaded fresh, bit for bit"
        );
        let ids: &[u32] = bytemuck::cast_slice(&got[1]);
        assert!(
            ids.iter().filter(|&&i| i != MISS_ID).count() > 200,
            "frame {f}"
        );
        changed += usize::from(last.as_ref() != Some(&got));
        last = Some(got);
    }
    assert_eq!(changed, 5, "every frame moved something");
    assert_eq!(moving.generation(), gen, "moves bump no generation");
}

#[test]
fn set_instance_transforms_refuses_bad_input_and_keeps_the_scene() {
    let ctx = ctx();
    let layout = sphere_field(&FieldSpec::new(8, 80));
    let scene = layout.scene().unwrap();
    let mut gpu = upload(&ctx, &scene);
    let before = gpu.two_level().unwrap().top().to_vec();
    let n = scene.instance_count();
    let mut worlds = frame_worlds(&scene, 1);
    let e = gpu
        .set_instance_transforms(&ctx.queue, &worlds[..n - 1])
        .unwrap_err();
    assert!(
        e.to_string().contains("7 transforms for 8 instances"),
        "{e}"
    );
    worlds[3] = DMat4::from_scale(DVec3::new(1.0, 0.0, 1.0));
    let e = gpu
        .set_instance_transforms(&ctx.queue, &worlds)
        .unwrap_err();
    assert!(e.to_string().contains("instance 3"), "{e}");
    worlds[3] = DMat4::from_translation(DVec3::splat(f64::NAN));
    assert!(gpu.set_instance_transforms(&ctx.queue, &worlds).is_err());
    assert_eq!(
        gpu.two_level().unwrap().top(),
        &before[..],
        "nothing changed"
    );
    // A flat scene has no instances to move.
    let mut r = renderer(Method::default(), Accel::Bvh);
    let mut flat = r.upload_scene(&scene).unwrap();
    let e = flat
        .set_instance_transforms(r.queue(), &worlds)
        .unwrap_err();
    assert!(e.to_string().contains("two-level"), "{e}");
    let _ = &mut r;
}

/// Random rays from inside and around the scene's box in every direction, through two levels
/// and the flat BVH: the same hits and ids (except within an edge tolerance), t to T_REL, and
/// world-space normals that agree (the two-level one is the object normal moved by the
/// inverse transpose and the determinant's sign, the flat one the world edges' cross product).
#[test]
fn ray_batches_through_two_levels_match_the_flat_bvh() {
    let layout = sphere_field(
        &FieldSpec::new(40, 320)
            .with_arrangement(Arrangement::Random)
            .with_mirror_every(3),
    );
    let scene = layout.scene().unwrap();
    let b = layout.bounds();
    let (lo, hi) = (b.min.as_vec3(), b.max.as_vec3());
    let mut rng = tuvcast::procedural::SplitMix64(7);
    let mut u = || rng.next_f32();
    let rays: Vec<RayDesc> = (0..20_000)
        .map(|_| {
            let o = lo + (hi - lo) * Vec3::new(u(), u(), u()) * 1.2 - (hi - lo) * 0.1;
            let d = Vec3::new(u() - 0.5, u() - 0.5, u() - 0.5);
            RayDesc::new(o.to_array(), d.to_array())
        })
        .collect();
    let cast = |accel| {
        let mut r = renderer(Method::default(), accel);
        let gpu = r.upload_scene(&scene).unwrap();
        assert_eq!(gpu.accel(), accel);
        r.cast_rays(&gpu, &rays).unwrap().hits
    };
    let (flat, two) = (cast(Accel::Bvh), cast(Accel::TwoLevel));
    let (mut hits, mut near) = (0, 0);
    for (i, (a, b)) in flat.iter().zip(&two).enumerate() {
        if a.id != b.id {
            let edge = |h: &tuvcast::RayHit| {
                h.id != MISS_ID && h.u.min(h.v).min(1.0 - h.u - h.v) < 1.0 / 4096.0
            };
            assert!(edge(a) || edge(b), "ray {i}: {a:?} vs {b:?}");
            near += 1;
            continue;
        }
        if a.id == MISS_ID {
            continue;
        }
        hits += 1;
        // The rounding scales with the magnitudes involved, the origin's and the hit's, not
        // with t alone (a ray from inside the scene may hit at a tiny t).
        let dl = Vec3::from(rays[i].dir).length();
        let scale = Vec3::from(rays[i].origin).length() + a.t * dl;
        let dt = (a.t - b.t).abs() * dl;
        assert!(dt <= T_REL * scale, "ray {i}: t {} vs {}", a.t, b.t);
        let (na, nb) = (Vec3::from(a.normal), Vec3::from(b.normal));
        assert!(na.dot(nb) > 1.0 - 1e-5, "ray {i}: normal {na} vs {nb}");
    }
    assert!(hits > 2000, "{hits} hits");
    // The same batch at the smallest budget, one continuation dispatch per round: every ray
    // goes through the stackless continuation, in rounds, and gets the stack walk's answer
    // bit for bit (the nearest hit under one rule does not depend on the visiting order).
    let mut r = rounds_renderer();
    let gpu = r.upload_scene(&scene).unwrap();
    let rounds = r.cast_rays(&gpu, &rays).unwrap().hits;
    assert!(rounds == two, "rounds of the continuation change no hit");
    assert!(near < 20, "{near} near-edge differences");
}

/// A two-level renderer at the smallest budget with one continuation dispatch per round: every
/// ray goes through the stackless continuation, most of them in several rounds.
fn rounds_renderer() -> tuvcast::Renderer {
    let tiny = RayCasterOptions::default()
        .with_bvh_budget(tuvcast::gpu::budget::MIN_BVH_BUDGET)
        .with_two_level_round(1);
    tuvcast::Renderer::new(tiny)
        .unwrap()
        .with_upload_options(UploadOptions::with_accel(Accel::TwoLevel))
}

/// Rounds of one continuation dispatch at the smallest budget (so that every ray needs the
/// continuation, and those that meet a few instances need several rounds): `Renderer` reads
/// the pending flag back and records rounds until every ray finishes, and the answer is the
/// flat BVH's.
#[test]
fn two_level_continuation_rounds_finish_every_ray() {
    let layout = sphere_field(&FieldSpec::new(64, 1280).with_arrangement(Arrangement::Random));
    let scene = layout.scene().unwrap();
    let cam: Camera = layout.camera(W, H).unwrap();
    let mut r = rounds_renderer();
    let gpu = r.upload_scene(&scene).unwrap();
    let two = r.render(&gpu, &cam, &RenderOptions::default()).unwrap();
    let rounds = r.last_stats().continuation_rounds;
    assert!(
        rounds >= 1,
        "{rounds} extra continuation rounds: the test needs some"
    );
    let flat = render(Method::default(), Accel::Bvh, &scene, &cam);
    let d = diff(&flat, &two);
    assert_eq!(d.far_from_edges, 0, "{d:?}");
    assert!(two.hit_count() > 200, "{} hits", two.hit_count());
    let once = render(Method::default(), Accel::TwoLevel, &scene, &cam);
    assert_eq!(
        (&once.t, &once.ids),
        (&two.t, &two.ids),
        "the stack walk's answer, bit for bit"
    );
}

/// The optional instance target of the embedded pass: each pixel's instance id, as the host
/// maps the pixel's triangle id (`ids::SourceIds`), for the flat BVH and for two levels; a
/// wrong format is refused; a scene uploaded from a bare geometry is one instance.
#[test]
fn instance_target_holds_each_pixels_instance_on_flat_and_two_level_scenes() {
    use tuvcast::gpu::pass::create_instance_target;
    let (ctx, scene, cam, targets) = mirrored_field();
    let inst = create_instance_target(&ctx.device, W, H, wgpu::TextureUsages::COPY_SRC);
    let t = Targets::new(&targets[0], &targets[1], &targets[2]).with_instance(&inst);
    let opts = RenderOptions::default();
    let mut caster = RayCaster::new(&ctx.device, RayCasterOptions::default()).unwrap();
    let read = |caster: &RayCaster| {
        let [ids, got] = cast(&ctx, caster, &[&targets[2], &inst])
            .try_into()
            .unwrap();
        let u32s = |b: Vec<u8>| -> Vec<u32> { bytemuck::cast_slice(&b).to_vec() };
        (u32s(ids), u32s(got))
    };
    for accel in [Accel::Bvh, Accel::TwoLevel] {
        let up = UploadOptions::with_accel(accel);
        let gpu = GpuScene::upload_scene(&ctx.device, &ctx.queue, &scene, &up, Method::default())
            .unwrap();
        caster
            .prepare(&ctx.device, &ctx.queue, &gpu, &cam, &t, &opts)
            .unwrap();
        let (ids, got) = read(&caster);
        let want = tuvcast::ids::SourceIds::of(&scene, &ids).instance;
        assert_eq!(got, want, "{accel:?}");
        let seen: std::collections::HashSet<_> = got.iter().filter(|&&i| i != MISS_ID).collect();
        assert!(seen.len() > 10, "{accel:?}: {} instances seen", seen.len());
    }
    // A bare geometry is one instance: 0 wherever a ray hits.
    let gpu = GpuScene::upload(&ctx.device, &ctx.queue, &scene.geometry()).unwrap();
    caster
        .prepare(&ctx.device, &ctx.queue, &gpu, &cam, &t, &opts)
        .unwrap();
    let (ids, got) = read(&caster);
    for (i, g) in ids.iter().zip(&got) {
        assert_eq!(*g, if *i == MISS_ID { MISS_ID } else { 0 });
    }
    // The instance target is held to the same rules as the others.
    let wrong = &targets[0];
    let bad = Targets::new(&targets[0], &targets[1], &targets[2]).with_instance(wrong);
    let e = caster
        .prepare(&ctx.device, &ctx.queue, &gpu, &cam, &bad, &opts)
        .unwrap_err();
    assert!(e.to_string().contains("instance target has format"), "{e}");
}
