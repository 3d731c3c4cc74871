//! Scale invariance of the default path (issue 10): an icosphere and its automatic camera
//! scaled by 2^k, k = -40 … 40, rendered with the default method through `Accel::Auto` (a BVH
//! here) and through the plain list. Scaling by a power of two is exact in f32 and f64, so a
//! method with no fixed-magnitude constant gives the same hit mask, ids and (u, v) bits at every
//! k, and t scaled exactly: `t_k == t_0 · 2^k` bit for bit. MT97's absolute epsilon fails this
//! (its sphere at 2^-10 renders empty), which the test shows too. GPU tests fail, not skip,
//! without an adapter.

use crate::common::gpu::renderer;
use glam::DVec3;
use tuvcast::{
    procedural, Accel, BvhKernel, Camera, Frame, Geometry, Method, Projection, RayCasterOptions,
    Renderer, UploadOptions,
};

pub(crate) const W: u32 = 96;
pub(crate) const H: u32 = 72;

/// The icosphere scaled by 2^k (exact: a power of two only moves exponents).
pub(crate) fn scaled(g: &Geometry, k: i32) -> Geometry {
    let s = 2f32.powi(k);
    Geometry::new(
        g.positions.iter().map(|p| *p * s).collect(),
        g.triangles.clone(),
    )
}

/// Renders the scene scaled by 2^k through its own automatic camera (`Camera::framing`, whose
/// eye must scale exactly too).
pub(crate) fn render(r: &mut Renderer, base: &Geometry, k: i32, want: Accel) -> Frame {
    let g = scaled(base, k);
    let cam = Camera::framing(&g.bounds(), W, H).unwrap();
    let s = r.upload(&g).unwrap();
    assert_eq!(s.accel(), want);
    r.render(&s, &cam, &Default::default()).unwrap()
}

/// Asserts that `f` is `f0` with t scaled by 2^k, bit for bit.
fn assert_scaled(label: &str, f0: &Frame, f: &Frame, k: i32) {
    let s = 2f32.powi(k);
    for i in 0..f0.pixel_count() {
        let px = (i % W as usize, i / W as usize);
        assert_eq!(f.ids[i], f0.ids[i], "{label} 2^{k}: id at {px:?}");
        if f0.ids[i] == tuvcast::MISS_ID {
            continue;
        }
        assert_eq!(
            f.t[i].to_bits(),
            (f0.t[i] * s).to_bits(),
            "{label} 2^{k}: t at {px:?}: {} vs {} · 2^{k}",
            f.t[i],
            f0.t[i]
        );
        assert_eq!(
            (f.uv[i][0].to_bits(), f.uv[i][1].to_bits()),
            (f0.uv[i][0].to_bits(), f0.uv[i][1].to_bits()),
            "{label} 2^{k}: uv at {px:?}"
        );
    }
}

pub(crate) fn exponents() -> impl Iterator<Item = i32> {
    (-40..=40).step_by(8).chain([-10, -1, 1, 10])
}

#[test]
fn default_path_is_scale_invariant_from_2_pow_minus_40_to_2_pow_40() {
    let base = procedural::icosphere(3);
    assert_eq!(Method::default(), Method::Mt);
    for (label, accel, want) in [
        ("auto (bvh)", Accel::Auto, Accel::Bvh),
        ("none", Accel::None, Accel::None),
    ] {
        let mut r = renderer(Method::default(), accel);
        let f0 = render(&mut r, &base, 0, want);
        let n = f0.hit_count();
        assert!(
            n > W as usize * H as usize / 8,
            "{label}: the sphere is in view ({n} hits)"
        );
        for k in exponents() {
            assert_scaled(label, &f0, &render(&mut r, &base, k, want), k);
        }
    }
}

#[test]
fn mt97_loses_the_millimetre_sphere_that_the_default_keeps() {
    // The finding of issue 10: MT97's 1e-6 on det (∝ edge²) refuses every triangle of the
    // sphere at 2^-10; the default, with no fixed epsilon, renders it like the one at 2^0.
    let base = procedural::icosphere(3);
    let mut mt97 = renderer(Method::Mt97, Accel::Auto);
    assert!(render(&mut mt97, &base, 0, Accel::Bvh).hit_count() > 0);
    assert_eq!(render(&mut mt97, &base, -10, Accel::Bvh).hit_count(), 0);
    let mut mt = renderer(Method::Mt, Accel::Auto);
    assert_eq!(
        render(&mut mt, &base, -10, Accel::Bvh).hit_count(),
        render(&mut mt, &base, 0, Accel::Bvh).hit_count()
    );
}

/// The packet kernel's frustum test at every scale: through `BvhKernel::Packet` (4x4 blocks)
/// and the plain list, the same icosphere and soup scaled by 2^k, seen through a pinhole (one
/// origin per block) and an orthographic camera (a slab of origins per block), give the same
/// ids, t and (u, v) bit for bit. A frustum test that skipped a box some ray's own slab test
/// takes (a margin with a fixed magnitude, too small at 2^40 or too large at 2^-40) would show
/// here as a missing or different hit.
#[test]
fn packet_kernel_matches_the_list_from_2_pow_minus_40_to_2_pow_40() {
    let m = Method::default();
    let mut list = renderer(m, Accel::None);
    let mut packet = Renderer::new(
        RayCasterOptions::default()
            .with_method(m)
            .with_bvh_kernel(BvhKernel::Packet),
    )
    .unwrap()
    .with_upload_options(UploadOptions::with_accel(Accel::Bvh));
    let scenes = [
        ("icosphere", procedural::icosphere(3)),
        ("soup", procedural::random_soup(3_000, 5, 0.2)),
    ];
    for (name, base) in &scenes {
        for k in exponents() {
            let g = scaled(base, k);
            let b = g.bounds();
            let s = 2f64.powi(k);
            let c2w = tuvcast::look_at(
                b.center() + DVec3::new(0.3, 0.2, 3.0) * s,
                b.center(),
                DVec3::Y,
            )
            .unwrap();
            let ortho = Projection::Orthographic {
                width: 2.4 * s,
                height: 1.8 * s,
            };
            for (view, cam) in [
                ("pinhole", Camera::framing(&b, W, H).unwrap()),
                ("ortho", Camera::new(W, H, ortho, c2w).unwrap()),
            ] {
                let sl = list.upload(&g).unwrap();
                let sp = packet.upload(&g).unwrap();
                let a = list.render(&sl, &cam, &Default::default()).unwrap();
                let p = packet.render(&sp, &cam, &Default::default()).unwrap();
                let label = format!("{name} {view} 2^{k}");
                assert_eq!(a.ids, p.ids, "{label}: ids");
                assert_eq!(
                    bytemuck::cast_slice::<f32, u32>(&a.t),
                    bytemuck::cast_slice::<f32, u32>(&p.t),
                    "{label}: t"
                );
                let uv = |f: &Frame| {
                    f.uv.iter()
                        .flat_map(|x| x.map(f32::to_bits))
                        .collect::<Vec<_>>()
                };
                assert_eq!(uv(&a), uv(&p), "{label}: uv");
                assert!(
                    a.hit_count() > (W * H / 10) as usize,
                    "{label}: {} hits",
                    a.hit_count()
                );
            }
        }
    }
}

/// The 4-wide kernels' quantized boxes at every scale: through `BvhKernel::Wide` and
/// `BvhKernel::WideQuad` the icosphere scaled by 2^k gives the k = 0 frame with t scaled by
/// 2^k, bit for bit, and at k = 0 the plain list's frame. A grid step with a fixed magnitude
/// (instead of a power of two taken from each node's extent) would round the boxes differently
/// at some scale, and an inward-rounded plane would drop a hit.
#[test]
fn wide_kernels_are_scale_invariant_from_2_pow_minus_40_to_2_pow_40() {
    let m = Method::default();
    let base = procedural::icosphere(3);
    let mut list = renderer(m, Accel::None);
    let listed = render(&mut list, &base, 0, Accel::None);
    for kernel in [BvhKernel::Wide, BvhKernel::WideQuad] {
        let mut wide = Renderer::new(
            RayCasterOptions::default()
                .with_method(m)
                .with_bvh_kernel(kernel),
        )
        .unwrap()
        .with_upload_options(UploadOptions::with_accel(Accel::Bvh));
        let label = format!("{kernel:?}");
        let f0 = render(&mut wide, &base, 0, Accel::Bvh);
        assert_scaled(&format!("{label} vs list"), &listed, &f0, 0);
        assert!(f0.hit_count() > W as usize * H as usize / 8);
        for k in exponents() {
            assert_scaled(&label, &f0, &render(&mut wide, &base, k, Accel::Bvh), k);
        }
    }
}
