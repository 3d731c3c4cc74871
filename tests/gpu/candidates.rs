//! The lab's candidates for the default method (issue 10; `tuvcast::lab::candidates`,
//! shaders/lab/) do what docs/methods.md says each does, run through the product's passes:
//! the scale sweep through the default path (`Accel::Auto`, a BVH here), grazing rays and
//! shared edges through the count pass (stability suites 2 and 1), and each candidate's GPU
//! results against its CPU mirror. GPU tests fail, not skip, without an adapter.

use glam::DVec3;
use tuvcast::lab::candidates::Candidate;
use tuvcast::lab::count::{Ray32, RayCounter};
use tuvcast::lab::mirror::DeviceArith;
use tuvcast::lab::stability::{self, Case};
use tuvcast::shaders::Intersector;
use tuvcast::{
    procedural, Accel, Camera, Frame, GpuContext, GpuScene, Method, RayCaster, RayCasterOptions,
    Renderer, UploadOptions, MISS_ID,
};

use crate::scale_sweep::{exponents, render, scaled, H, W};

fn context() -> GpuContext {
    GpuContext::new().unwrap_or_else(|e| panic!("no GPU adapter (GPU tests fail, not skip): {e}"))
}

/// A renderer whose `intersect()` is `x`, uploading with `Accel::Auto` (the default path).
fn renderer(x: Intersector) -> Renderer {
    let ctx = context();
    let caster = RayCaster::with_intersector(&ctx.device, RayCasterOptions::default(), x).unwrap();
    Renderer::with_caster(ctx, caster).with_upload_options(UploadOptions::with_accel(Accel::Auto))
}

/// Pixels of `f` that are not `f0` scaled by 2^k: (mask or id, t bits, uv bits).
fn sweep_diff(f0: &Frame, f: &Frame, k: i32) -> (usize, usize, usize) {
    let s = 2f32.powi(k);
    let mut d = (0, 0, 0);
    for i in 0..f0.pixel_count() {
        if f.ids[i] != f0.ids[i] {
            d.0 += 1;
        } else if f0.ids[i] != MISS_ID {
            d.1 += usize::from(f.t[i].to_bits() != (f0.t[i] * s).to_bits());
            d.2 += usize::from(f.uv[i].map(f32::to_bits) != f0.uv[i].map(f32::to_bits));
        }
    }
    d
}

/// The scale sweep of tests/gpu/scale_sweep.rs for `x` through the BVH: per k, the
/// differences to k = 0.
fn sweep(x: Intersector) -> Vec<(i32, (usize, usize, usize))> {
    let base = procedural::icosphere(3);
    let mut r = renderer(x);
    let f0 = render(&mut r, &base, 0, Accel::Bvh);
    assert!(f0.hit_count() > 0, "{}: the sphere is in view", x.name());
    exponents()
        .map(|k| (k, sweep_diff(&f0, &render(&mut r, &base, k, Accel::Bvh), k)))
        .collect()
}

/// The pixels whose nearest triangle differs between the scene at 2^0 and at 2^k, as the CPU
/// mirror of `x` says when it rounds as the device does (`arith`, from its FMA probe): every
/// triangle against each scaled scene's own camera rays, as the sweep renders them.
fn mirror_id_changes(x: Candidate, arith: DeviceArith, k: i32) -> usize {
    let base = procedural::icosphere(3);
    let ids = |k: i32| -> Vec<u32> {
        let g = scaled(&base, k);
        let cam = Camera::framing(&g.bounds(), W, H).unwrap();
        let rays = crate::common::gpu::pixel_rays32(&cam);
        let out = arith.count_cpu()(x.into(), &g, &rays, 0.0, f32::INFINITY);
        out.iter().map(|o| o.id).collect()
    };
    let (a, b) = (ids(0), ids(k));
    a.iter().zip(&b).filter(|(p, q)| p != q).count()
}

#[test]
fn candidate_a_loses_t_bits_at_2_pow_minus_40_through_the_bvh_and_b_c_hold() {
    // A is mt without the power-of-two normalisation: t's numerator e2·(tv×e1) grows like
    // length³, ~2^-120 at 2^-40, where f32 is subnormal (below 2^-126 it keeps fewer bits).
    // Where the device keeps subnormals (Mesa 25, 22.3), only t changes there. Where it
    // flushes subnormal results to zero (Mesa 26 lavapipe; WGSL allows it), that numerator
    // becomes 0 on some pixels, t = 0 fails t > t_min, and the ray takes the sphere's back
    // face or misses: ids change too. The mirror that rounds as the device does (its FMA probe
    // chooses; on Mesa 26 it flushes, src/lab/mirror/arith.rs) must agree with the device's
    // count pass bit for bit on these rays, and it says which of the two cases this is.
    let arith = {
        let ctx = context();
        stability::device_arith(&ctx.device, &ctx.queue).unwrap()
    };
    let tiny = scaled(&procedural::icosphere(3), -40);
    let cam = Camera::framing(&tiny.bounds(), W, H).unwrap();
    let rays = crate::common::gpu::pixel_rays32(&cam);
    let gpu_count = {
        let ctx = context();
        let s = GpuScene::upload_for(&ctx.device, &ctx.queue, &tiny, Method::Mt).unwrap();
        let counter = RayCounter::new(&ctx.device, Candidate::MtNoScale).unwrap();
        counter
            .run(&ctx.device, &ctx.queue, &s, &rays, 0.0, f32::INFINITY)
            .unwrap()
    };
    let cpu_count = arith.count_cpu()(
        Candidate::MtNoScale.into(),
        &tiny,
        &rays,
        0.0,
        f32::INFINITY,
    );
    let same = gpu_count
        .iter()
        .zip(&cpu_count)
        .filter(|(g, c)| g == c)
        .count();
    assert_eq!(
        same,
        rays.len(),
        "A at 2^-40: the count pass against the {} mirror, bit for bit",
        arith.name()
    );
    let predicted = mirror_id_changes(Candidate::MtNoScale, arith, -40);
    for (k, (ids, t, uv)) in sweep(Candidate::MtNoScale.into()) {
        eprintln!("mt-noscale 2^{k}: id/mask {ids}, t {t}, uv {uv}");
        if k == -40 {
            eprintln!(
                "mt-noscale 2^-40: the {} mirror (all triangles) predicts {predicted} id changes",
                arith.name()
            );
            assert!(t > 0, "A must lose t bits at 2^-40");
            if predicted == 0 {
                assert_eq!(ids, 0, "A at 2^-40 keeps its ids where subnormals are kept");
            } else {
                assert!(
                    ids > 0,
                    "A at 2^-40 loses the flushed hits in the render too"
                );
            }
            assert_eq!(
                uv, 0,
                "A at 2^-40: u, v of the pixels that keep their triangle"
            );
        } else {
            assert_eq!((ids, t, uv), (0, 0, 0), "A at 2^{k}");
        }
    }
    // B and C work in mt's normalised frame and are exactly scale-invariant.
    for c in [Candidate::MtRelEps, Candidate::MtWide] {
        for (k, d) in sweep(c.into()) {
            assert_eq!(d, (0, 0, 0), "{} at 2^{k}: id/mask, t, uv", c.name());
        }
    }
    // And the product default, through the same helper, for comparison.
    for (k, d) in sweep(Method::Mt.into()) {
        assert_eq!(d, (0, 0, 0), "mt at 2^{k}");
    }
}

/// `x`'s GPU metrics (holes, other-triangle hits, ...) on every case of `cases`, pooled.
fn suite_metrics(
    ctx: &GpuContext,
    x: impl Into<Intersector>,
    cases: &[Case],
) -> tuvcast::lab::accuracy::Metrics {
    let counter = RayCounter::new(&ctx.device, x).unwrap();
    let mut pool = stability::Pool::default();
    for case in cases {
        let ex = stability::reference(case);
        let r = stability::run_case(&ctx.device, &ctx.queue, &counter, case, &ex).unwrap();
        pool.add(case, &ex, r);
    }
    let sum = pool.summary(false);
    sum.per_suite[0].1.clone()
}

#[test]
fn candidate_b_refuses_grazing_hits_that_mt_takes() {
    // B's threshold is on det/(max|e1|·max|e2|), about the sine of the ray's angle to the
    // plane: the grazing suite's rays at 1e-7 rad are refused, which mt (det != 0) takes.
    let ctx = context();
    let cases = stability::grazing();
    let mt = suite_metrics(&ctx, Method::Mt, &cases);
    let b = suite_metrics(&ctx, Candidate::MtRelEps, &cases);
    eprintln!("grazing holes: mt {}, mt-rel-eps {}", mt.holes, b.holes);
    assert!(b.holes > mt.holes, "B {} vs mt {}", b.holes, mt.holes);
}

#[test]
fn candidate_c_hits_the_other_triangle_at_shared_edges_more_often_than_mt() {
    // C's bounds are widened by 2^-20, so neighbours overlap: fewer holes on rays aimed at
    // shared edges and vertices, but more nearest hits on the triangle the reference does not
    // hit (the neighbour across the edge).
    let ctx = context();
    let cases = stability::watertight();
    let mt = suite_metrics(&ctx, Method::Mt, &cases);
    let c = suite_metrics(&ctx, Candidate::MtWide, &cases);
    eprintln!(
        "suite 1: mt holes {} other-tri {}; mt-wide holes {} other-tri {}",
        mt.holes, mt.other_triangle, c.holes, c.other_triangle
    );
    assert!(c.holes < mt.holes);
    assert!(c.other_triangle > mt.other_triangle);
}

#[test]
fn each_candidate_matches_its_cpu_mirror_bit_for_bit() {
    // The count pass (every triangle, all hits) on the icosphere's camera rays against the
    // mirror that rounds as the device does (its FMA probe chooses: plain f32 on Mesa 25, whose
    // fma rounds twice; native fma on Mesa 26; docs/methods.md). Tolerance: none; nearest hit,
    // hit count and t, u, v bits are all compared.
    let ctx = context();
    let arith = stability::device_arith(&ctx.device, &ctx.queue).unwrap();
    let g = procedural::icosphere(2);
    let c2w = tuvcast::look_at(DVec3::new(0.4, 0.5, 2.4), DVec3::ZERO, DVec3::Y).unwrap();
    let cam = Camera::perspective_vfov(48, 36, 50.0, c2w).unwrap();
    let rays: Vec<Ray32> = crate::common::gpu::pixel_rays32(&cam);
    let s = GpuScene::upload_for(&ctx.device, &ctx.queue, &g, Method::Mt).unwrap();
    for &c in Candidate::ALL {
        let counter = RayCounter::new(&ctx.device, c).unwrap();
        let gpu = counter
            .run(&ctx.device, &ctx.queue, &s, &rays, 0.0, f32::INFINITY)
            .unwrap();
        let cpu = arith.count_cpu()(c.into(), &g, &rays, 0.0, f32::INFINITY);
        let bits = gpu.iter().zip(&cpu).filter(|(a, b)| a == b).count();
        assert!(gpu.iter().any(|o| o.id != MISS_ID), "{}: hits", c.name());
        assert_eq!(bits, rays.len(), "{}: bit-identical rays", c.name());
    }
}

#[test]
fn candidates_are_not_product_methods() {
    for &c in Candidate::ALL {
        assert_eq!(Method::from_name(c.name()), None, "{}", c.name());
        assert_eq!(Candidate::from_name(c.name()), Some(c));
        assert_eq!(c.intersector().data_method(), Method::Mt);
    }
    // A caster refuses a candidate with options that name other scene data.
    let ctx = context();
    let opts = RayCasterOptions::default().with_method(Method::BaldwinWeber);
    assert!(RayCaster::with_intersector(&ctx.device, opts, Candidate::MtWide.into()).is_err());
}
