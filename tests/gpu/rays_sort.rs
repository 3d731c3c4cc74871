//! Sorting host ray batches (`RaySort`, `RayCasterOptions::ray_sort`) changes no answer: every
//! ray is cast on its own, so `Renderer::cast_rays` with the rays reordered and the hits
//! scattered back must give, bit for bit, what the caller's order gives. Checked on an
//! incoherent batch (random origins in and around the box, random directions) and a coherent
//! one (a camera's primary rays, row by row), on every accel: the plain list, the flat BVH and
//! two levels, and two levels at the smallest budget with one continuation dispatch per round
//! (every ray through the continuation, in rounds). Tolerance: none (bit-identical), since the
//! same ray meets the same kernel whatever its neighbours. GPU tests fail, not skip, without an
//! adapter.

use glam::Vec3;
use tuvcast::lab::instanced::{sphere_field, Arrangement, FieldSpec};
use tuvcast::procedural::SplitMix64;
use tuvcast::{Accel, RayCasterOptions, RayDesc, RayHit, RaySort, Renderer, UploadOptions};

fn bits(h: &[RayHit]) -> &[u32] {
    bytemuck::cast_slice(h)
}

fn cast(
    opts: RayCasterOptions,
    accel: Accel,
    scene: &tuvcast::Scene,
    rays: &[RayDesc],
) -> Vec<RayHit> {
    let mut r = Renderer::new(opts)
        .unwrap_or_else(|e| panic!("no GPU (GPU tests fail, not skip, without an adapter): {e}"))
        .with_upload_options(UploadOptions::with_accel(accel));
    let gpu = r.upload_scene(scene).unwrap();
    assert_eq!(gpu.accel(), accel, "the accel the test pins");
    r.cast_rays(&gpu, rays).unwrap().hits
}

#[test]
fn sorted_batches_equal_the_callers_order_on_list_bvh_and_two_levels() {
    let layout = sphere_field(
        &FieldSpec::new(24, 320)
            .with_arrangement(Arrangement::Random)
            .with_mirror_every(3),
    );
    let scene = layout.scene().unwrap();
    let b = layout.bounds();
    let (lo, hi) = (b.min.as_vec3(), b.max.as_vec3());
    let mut rng = SplitMix64(11);
    let mut u = || rng.next_f32();
    let incoherent: Vec<RayDesc> = (0..12_000)
        .map(|_| {
            let o = lo + (hi - lo) * Vec3::new(u(), u(), u()) * 1.2 - (hi - lo) * 0.1;
            let d = Vec3::new(u() - 0.5, u() - 0.5, u() - 0.5);
            RayDesc::new(o.to_array(), d.to_array())
        })
        .collect();
    let cam = layout.camera(96, 64).unwrap();
    let coherent: Vec<RayDesc> = (0..cam.height())
        .flat_map(|y| (0..cam.width()).map(move |x| (x, y)))
        .map(|(x, y)| {
            let r = cam.pixel_ray(x, y);
            RayDesc::new(r.origin.as_vec3().to_array(), r.dir.as_vec3().to_array())
        })
        .collect();
    let tiny = RayCasterOptions::default()
        .with_bvh_budget(tuvcast::gpu::budget::MIN_BVH_BUDGET)
        .with_two_level_round(1);
    let cases = [
        ("list", RayCasterOptions::default(), Accel::None),
        ("flat BVH", RayCasterOptions::default(), Accel::Bvh),
        ("two levels", RayCasterOptions::default(), Accel::TwoLevel),
        ("two levels, rounds", tiny, Accel::TwoLevel),
    ];
    for (batch, rays) in [("incoherent", &incoherent), ("coherent", &coherent)] {
        for (name, opts, accel) in cases {
            let off = cast(opts.with_ray_sort(RaySort::Off), accel, &scene, rays);
            let on = cast(opts.with_ray_sort(RaySort::On), accel, &scene, rays);
            assert!(
                off.iter().any(|h| h.is_hit()),
                "{batch} {name}: no hits at all"
            );
            assert!(
                bits(&off) == bits(&on),
                "{batch} rays, {name}: sorting changed a hit"
            );
        }
    }
}
