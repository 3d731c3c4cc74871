//! The BVH's step budget and its continuation (src/gpu/plan.rs, "the budget"): a BVH walk
//! stops after a budget of loop iterations per dispatch (Debian 12's Mesa 22.3 ends every loop
//! of an invocation after 65,535) and indirect continuation dispatches finish it, stackless,
//! with the same answer. Every test pins the accel, the kernel and the path it means.
//!
//! Tolerances: between paths none (bit for bit: the nearest hit under the acceptance rule does
//! not depend on the traversal order). Against f64: ids only, at pixels where the f64 answer is
//! unambiguous for f32 (see `unambiguous`).

use glam::{DVec3, Vec3};
use tuvcast::gpu::plan::{walk_budget, MIN_BVH_BUDGET};
use tuvcast::lab::reference::mt_f64;
use tuvcast::{
    procedural, Accel, BvhKernel, Camera, Frame, Geometry, Method, RayCasterOptions, RayDesc,
    RayHit, RenderOptions, Renderer, MISS_ID,
};

const W: u32 = 48;
const H: u32 = 32;

/// 70,000 triangles that each span the whole view and the whole depth range z in [0, 1], in
/// random tilts: every node's box holds the whole depth range, so no box is ever pruned and
/// each ray walks the whole tree (about 105,000 steps, above Mesa 22.3's 65,535).
fn deep_stack(n: u32) -> Geometry {
    let mut rng = procedural::SplitMix64(11);
    let mut pos = Vec::with_capacity(3 * n as usize);
    let mut tris = Vec::with_capacity(n as usize);
    let mut r = |s: f32| (rng.next_f32() - 0.5) * s;
    for i in 0..n {
        pos.extend([
            Vec3::new(-2.0 + r(0.2), -2.0 + r(0.2), 0.0),
            Vec3::new(2.0 + r(0.2), -2.0 + r(0.2), 1.0),
            Vec3::new(r(0.2), 2.0 + r(0.2), 0.5 + r(1.0)),
        ]);
        tris.push([3 * i, 3 * i + 1, 3 * i + 2]);
    }
    Geometry::new(pos, tris)
}

fn cam() -> Camera {
    let c2w = tuvcast::look_at(
        DVec3::new(0.1, 0.05, 3.0),
        DVec3::new(0.0, 0.0, 0.5),
        DVec3::Y,
    )
    .unwrap();
    Camera::perspective_vfov(W, H, 40.0, c2w).unwrap()
}

fn renderer(accel: Accel, kernel: BvhKernel, bvh_budget: u32) -> Renderer {
    Renderer::new(
        RayCasterOptions::default()
            .with_method(Method::Mt)
            .with_bvh_kernel(kernel)
            .with_bvh_budget(bvh_budget),
    )
    .unwrap_or_else(|e| {
        panic!("cannot create the renderer (GPU tests fail, not skip, without an adapter): {e}")
    })
    .with_upload_options(tuvcast::UploadOptions::with_accel(accel))
}

fn render(geom: &Geometry, accel: Accel, kernel: BvhKernel, budget: u32) -> Frame {
    let mut r = renderer(accel, kernel, budget);
    let s = r.upload(geom).unwrap();
    assert_eq!(s.accel(), accel);
    r.render(&s, &cam(), &RenderOptions::default()).unwrap()
}

/// Ids, t, (u, v) and z equal bit for bit; returns the hit pixels.
fn same(label: &str, a: &Frame, b: &Frame) -> usize {
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let wrong = a.ids.iter().zip(&b.ids).filter(|(x, y)| x != y).count();
    assert_eq!(wrong, 0, "{label}: {wrong} of {} ids differ", a.ids.len());
    assert_eq!(bits(&a.t), bits(&b.t), "{label}: t");
    assert_eq!(bits(&a.z), bits(&b.z), "{label}: z");
    let uv = |f: &Frame| {
        f.uv.iter()
            .flat_map(|p| p.map(f32::to_bits))
            .collect::<Vec<_>>()
    };
    assert_eq!(uv(a), uv(b), "{label}: uv");
    a.ids.iter().filter(|&&i| i != MISS_ID).count()
}

/// The kernels this device runs (the subgroup one needs `SUBGROUP`).
fn kernels(r: &Renderer) -> Vec<BvhKernel> {
    let sub = r.device().features().contains(wgpu::Features::SUBGROUP);
    BvhKernel::ALL
        .iter()
        .copied()
        .filter(|k| sub || *k != BvhKernel::Subgroup)
        .collect()
}

/// Per pixel, the f64 nearest id where it is unambiguous for f32: the nearest t is at least
/// `SEP` (relative) before the next triangle's along the ray (f32 Möller–Trumbore's t is good
/// to a few 1e-7 relative here), and the ray is not within `SEP` (barycentric) of the nearest
/// triangle's boundary. `None` elsewhere.
fn unambiguous(geom: &Geometry, camera: &Camera) -> Vec<Option<u32>> {
    const SEP: f64 = 1e-5;
    let mut out = Vec::new();
    for row in 0..camera.height() {
        for col in 0..camera.width() {
            let ray = camera.pixel_ray(col, row);
            let mut best: Option<(f64, f64, f64, u32)> = None;
            let mut second = f64::INFINITY;
            for id in 0..geom.triangle_count() {
                let [a, b, c] = geom.triangle(id).map(|p| p.as_dvec3());
                if let Some((t, u, v)) = mt_f64(&ray, a, b, c) {
                    if t <= 0.0 {
                        continue;
                    }
                    match best {
                        Some((bt, ..)) if t >= bt => second = second.min(t),
                        _ => {
                            if let Some((bt, ..)) = best {
                                second = second.min(bt);
                            }
                            best = Some((t, u, v, id as u32));
                        }
                    }
                }
            }
            out.push(match best {
                None => None,
                Some((t, u, v, id)) => {
                    let inside = u > SEP && v > SEP && 1.0 - u - v > SEP;
                    (inside && second - t > SEP * t).then_some(id)
                }
            });
        }
    }
    out
}

/// The deep-stack scene through Accel::Bvh with EVERY kernel (the first pass runs out of
/// budget on every ray, the continuation finishes it) agrees bit for bit with the chunked
/// plain list (Accel::None), and both with the f64 reference where that is unambiguous.
#[test]
fn deep_stack_every_bvh_kernel_matches_the_chunked_list_and_f64() {
    let geom = deep_stack(70_000);
    let budget = tuvcast::gpu::plan::DEFAULT_BVH_BUDGET;
    let list = render(&geom, Accel::None, BvhKernel::Quad, budget);
    let r = renderer(Accel::Bvh, BvhKernel::Quad, budget);
    for kernel in kernels(&r) {
        let bvh = render(&geom, Accel::Bvh, kernel, budget);
        let hits = same(&format!("deep stack / {kernel:?}"), &list, &bvh);
        assert!(hits > 900, "{hits} hits");
    }
    let reference = unambiguous(&geom, &cam());
    let mut checked = 0;
    for (i, want) in reference.iter().enumerate() {
        if let Some(id) = want {
            assert_eq!(list.ids[i], *id, "pixel {i}: GPU vs f64 nearest id");
            checked += 1;
        }
    }
    assert!(checked > 200, "only {checked} unambiguous pixels");
}

/// The pixels' rays as a ray batch.
fn pixel_rays(camera: &Camera) -> Vec<RayDesc> {
    let mut v = Vec::new();
    for row in 0..camera.height() {
        for col in 0..camera.width() {
            let r = camera.pixel_ray(col, row);
            let o = r.origin.as_vec3().to_array();
            v.push(RayDesc::new(o, r.dir.as_vec3().to_array()));
        }
    }
    v
}

fn cast(geom: &Geometry, accel: Accel, budget: u32, rays: &[RayDesc]) -> Vec<RayHit> {
    let mut r = renderer(accel, BvhKernel::Quad, budget);
    let s = r.upload(geom).unwrap();
    assert_eq!(s.accel(), accel);
    r.cast_rays(&s, rays).unwrap().hits
}

fn same_hits(label: &str, a: &[RayHit], b: &[RayHit]) -> usize {
    let wrong = a.iter().zip(b).filter(|(x, y)| x.id != y.id).count();
    assert_eq!(wrong, 0, "{label}: {wrong} of {} ids differ", a.len());
    assert_eq!(
        bytemuck::cast_slice::<RayHit, u32>(a),
        bytemuck::cast_slice::<RayHit, u32>(b),
        "{label}: hits"
    );
    a.iter().filter(|h| h.is_hit()).count()
}

/// The deep-stack scene as a ray batch through Accel::Bvh (first pass and continuation of
/// `cast_rays_bvh.wgsl`) equals the chunked plain list bit for bit, normals included.
#[test]
fn deep_stack_ray_batch_bvh_matches_the_chunked_list() {
    let geom = deep_stack(70_000);
    let mut rays = pixel_rays(&cam());
    rays[7].dir = [0.0; 3]; // an invalid ray is final in the first pass
    let budget = tuvcast::gpu::plan::DEFAULT_BVH_BUDGET;
    let list = cast(&geom, Accel::None, budget, &rays);
    let bvh = cast(&geom, Accel::Bvh, budget, &rays);
    let hits = same_hits("deep stack rays", &list, &bvh);
    assert!(hits > 900, "{hits} hits");
    assert!(bvh[7].is_invalid());
}

/// With the smallest budget the first pass finishes no ray that enters the root (its walk
/// budget is 0 for llvmpipe's 8 or 16 lanes), so every hit comes from many continuation dispatches; the image, through
/// every kernel, and a ray batch still equal the default budget's one-pass answers bit for bit.
#[test]
fn tiny_budget_forces_continuations_and_keeps_the_one_pass_answer() {
    for lanes in [0, 8, 16] {
        assert_eq!(walk_budget(MIN_BVH_BUDGET, lanes), 0);
    }
    let geom = procedural::uv_sphere_about(3_000);
    let budget = tuvcast::gpu::plan::DEFAULT_BVH_BUDGET;
    let r = renderer(Accel::Bvh, BvhKernel::Quad, budget);
    for kernel in kernels(&r) {
        let mut tiny = renderer(Accel::Bvh, kernel, MIN_BVH_BUDGET);
        let s = tiny.upload(&geom).unwrap();
        let many = tiny
            .render(&s, &cam_sphere(), &RenderOptions::default())
            .unwrap();
        let one_sphere = {
            let mut r = renderer(Accel::Bvh, kernel, budget);
            let s = r.upload(&geom).unwrap();
            r.render(&s, &cam_sphere(), &RenderOptions::default())
                .unwrap()
        };
        // Many continuations were recorded (two dispatches each).
        assert!(
            tiny.last_stats().dispatches > 20,
            "{}",
            tiny.last_stats().dispatches
        );
        let hits = same(&format!("tiny budget / {kernel:?}"), &one_sphere, &many);
        assert!(hits > 500, "{hits} hits");
    }
    let rays = pixel_rays(&cam_sphere());
    let one = cast(&geom, Accel::Bvh, budget, &rays);
    let many = cast(&geom, Accel::Bvh, MIN_BVH_BUDGET, &rays);
    let hits = same_hits("tiny budget rays", &one, &many);
    assert!(hits > 500, "{hits} hits");
}

fn cam_sphere() -> Camera {
    let c2w = tuvcast::look_at(DVec3::new(0.4, 0.3, 2.6), DVec3::ZERO, DVec3::Y).unwrap();
    Camera::perspective_vfov(W, H, 50.0, c2w).unwrap()
}

/// A budget outside MIN_BVH_BUDGET..=MAX_BVH_BUDGET is refused with an error.
#[test]
fn budgets_out_of_range_are_refused() {
    for bad in [0, MIN_BVH_BUDGET - 1, 65_535] {
        let e = Renderer::new(RayCasterOptions::default().with_bvh_budget(bad));
        assert!(e.is_err(), "{bad}");
    }
}

/// A packet block side other than 1, 2 or 4 is refused with an error (the WGSL's arrays
/// hold 4x4 rays, and the budget's overshoot assumes at most that many).
#[test]
fn packet_sides_other_than_1_2_4_are_refused() {
    for bad in [0, 3, 5, 8] {
        let opts = RayCasterOptions::default()
            .with_bvh_kernel(BvhKernel::Packet)
            .with_packet_side(bad);
        assert!(Renderer::new(opts).is_err(), "{bad}");
    }
}

/// The wide kernels' first pass (`Wide`, `WideQuad`: `wide_walk.wgsl`, Accel::Bvh) walks the
/// 4-wide nodes itself: with the default budget it finishes every ray of a 3,000-triangle
/// sphere, so the arm dispatch after the first-pass dispatches arms no continuation (a wide
/// array the kernel could not use would leave every ray to the continuation, with the same
/// answers, and arm it). The scene carries its wide nodes.
#[test]
fn wide_kernels_first_pass_finishes_without_the_continuation() {
    use tuvcast::gpu::pass::create_targets;
    use tuvcast::gpu::plan::Kernel;
    use tuvcast::{RayCaster, Targets};
    let geom = procedural::uv_sphere_about(3_000);
    let budget = tuvcast::gpu::plan::DEFAULT_BVH_BUDGET;
    let r = renderer(Accel::Bvh, BvhKernel::Wide, budget);
    let (d, q) = (r.device(), r.queue());
    let scene = r.upload(&geom).unwrap();
    assert_eq!(scene.accel(), Accel::Bvh);
    let wide = scene.bvh_info().unwrap().wide_nodes;
    assert!(wide > 100, "{wide} wide nodes");
    for kernel in [BvhKernel::Wide, BvhKernel::WideQuad] {
        let opts = RayCasterOptions::default().with_bvh_kernel(kernel);
        let mut caster = RayCaster::new(d, opts).unwrap();
        let t = create_targets(d, W, H, wgpu::TextureUsages::empty());
        let targets = Targets::new(&t[0], &t[1], &t[2]);
        let plan = caster
            .prepare(
                d,
                q,
                &scene,
                &cam_sphere(),
                &targets,
                &RenderOptions::default(),
            )
            .unwrap();
        let arm = (plan.dispatches().iter())
            .position(|x| x.kernel != Kernel::Bvh)
            .unwrap();
        assert!(arm > 0 && plan.dispatches()[arm].kernel == Kernel::Arm);
        let mut enc = d.create_command_encoder(&Default::default());
        caster.encode_range(&mut enc, 0..arm + 1, None).unwrap();
        caster.copy_pending(&mut enc);
        q.submit([enc.finish()]);
        let pending = caster.read_pending(d).unwrap();
        assert!(!pending, "{kernel:?}: the first pass left rays unfinished");
    }
}
