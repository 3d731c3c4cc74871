//! CPU mirrors of the WGSL intersection methods (`shaders/<name>.wgsl`), in f32 doing the same
//! operations in the same order, one file per family: [`mod@mt`], [`mod@watertight`], [`planes`],
//! and the lab's candidates for the default ([`candidates`]); [`Tested`] dispatches to either.
//!
//! KEEP IN SYNC with the shaders: each function names its WGSL twin. The mirrors are generic
//! over [`Arith`] ([`arith`]), so the accuracy suite can ask whether the device fuses
//! multiply-adds. [`count_cpu()`] mirrors the whole count pass (`shaders/cast_count.wgsl`).

pub mod arith;
pub mod candidates;
pub mod count_cpu;
pub mod mt;
pub mod planes;
pub mod tested;
pub mod watertight;

pub use arith::{Arith, DeviceArith, Fused, NativeFma, Plain};
pub use count_cpu::{count_cpu, CountCpu};
pub use mt::{
    mt, mt32, mt97, mt97_cull, mt97_f32, mt_det_rel, mt_f32, mt_f64, mt_scaled, pow2_scale,
};
pub use planes::{baldwin_weber, havel_herout};
pub use tested::Tested;
pub use watertight::{edge_exact_sign, prod_err, watertight};

use glam::Vec3;

use crate::methods::Method;

/// One ray/triangle test's result (WGSL `Isect` with `hit == true`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Isect {
    pub t: f32,
    pub u: f32,
    pub v: f32,
}

/// The inputs of one test, as the WGSL `intersect(orig, dir, tri, a, b, c)` receives them,
/// plus what the method may read through `tri`: the mirrored flag and its `tri_data` slice.
#[derive(Clone, Copy, Debug)]
pub struct TriInput<'a> {
    pub a: Vec3,
    pub b: Vec3,
    pub c: Vec3,
    pub mirrored: bool,
    pub data: &'a [[f32; 4]],
}

/// The CPU mirror of `method`'s WGSL test.
pub fn intersect<A: Arith>(method: Method, orig: Vec3, dir: Vec3, tri: &TriInput) -> Option<Isect> {
    let (a, b, c) = (tri.a, tri.b, tri.c);
    match method {
        Method::Mt => mt::<A>(orig, dir, a, b, c),
        Method::Mt97 => mt97::<A>(orig, dir, a, b, c),
        Method::Mt97Cull => mt97_cull::<A>(orig, dir, a, b, c, tri.mirrored),
        Method::Watertight => watertight::<A>(orig, dir, a, b, c, true),
        Method::WatertightNoF64 => watertight::<A>(orig, dir, a, b, c, false),
        Method::BaldwinWeber => baldwin_weber::<A>(orig, dir, tri.data),
        Method::HavelHerout => havel_herout::<A>(orig, dir, tri.data),
        Method::MtF64 => mt_f64(orig, dir, a, b, c),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::precompute;
    use glam::DVec3;

    fn tri<'a>(data: &'a [[f32; 4]]) -> TriInput<'a> {
        TriInput {
            a: Vec3::ZERO,
            b: Vec3::new(2.0, 0.0, 0.0),
            c: Vec3::new(0.0, 1.0, 0.0),
            mirrored: false,
            data,
        }
    }

    #[test]
    fn every_method_agrees_on_a_plain_hit() {
        let t = tri(&[]);
        let bw = precompute::baldwin_weber(t.a.as_dvec3(), t.b.as_dvec3(), t.c.as_dvec3());
        let hh = precompute::havel_herout(t.a.as_dvec3(), t.b.as_dvec3(), t.c.as_dvec3());
        // Seen from +z the triangle is counter-clockwise: a front face.
        let (o, d) = (Vec3::new(0.5, 0.25, 1.0), Vec3::new(0.0, 0.0, -1.0));
        for &m in Method::ALL {
            let data: &[[f32; 4]] = match m {
                Method::BaldwinWeber => &bw,
                Method::HavelHerout => &hh,
                _ => &[],
            };
            let h = intersect::<Plain>(m, o, d, &TriInput { data, ..t })
                .unwrap_or_else(|| panic!("{m:?} misses"));
            assert!(
                (h.t - 1.0).abs() < 1e-6 && (h.u - 0.25).abs() < 1e-6 && (h.v - 0.25).abs() < 1e-6,
                "{m:?}: {h:?}"
            );
        }
        // From behind, only the culling method misses; mirrored, it hits again.
        let (o2, d2) = (Vec3::new(0.5, 0.25, -1.0), Vec3::new(0.0, 0.0, 1.0));
        assert!(intersect::<Plain>(Method::Mt97Cull, o2, d2, &t).is_none());
        assert!(intersect::<Plain>(
            Method::Mt97Cull,
            o2,
            d2,
            &TriInput {
                mirrored: true,
                ..t
            }
        )
        .is_some());
        assert!(intersect::<Plain>(
            Method::Mt97Cull,
            o,
            d,
            &TriInput {
                mirrored: true,
                ..t
            }
        )
        .is_none());
    }

    #[test]
    fn degenerate_triangles_get_never_hit_data() {
        let (a, b) = (DVec3::ZERO, DVec3::X);
        let bw = precompute::baldwin_weber(a, b, 2.0 * b);
        let hh = precompute::havel_herout(a, b, b);
        let (o, d) = (Vec3::new(0.5, 0.0, 1.0), Vec3::new(0.0, 0.0, -1.0));
        assert!(baldwin_weber::<Plain>(o, d, &bw).is_none());
        assert!(havel_herout::<Plain>(o, d, &hh).is_none());
    }

    #[test]
    fn edge_sign_is_exact_where_the_products_round_equal() {
        // a*b = 1 - 2^-46 rounds to 1 = c*d: the plain difference is 0, the exact one negative.
        let (a, b) = (1.0f32 + f32::EPSILON, 1.0f32 - f32::EPSILON);
        assert_eq!(a * b - 1.0, 0.0);
        assert!(edge_exact_sign(a, b, 1.0, 1.0) < 0.0);
        assert!(edge_exact_sign(1.0, 1.0, a, b) > 0.0);
        assert_eq!(edge_exact_sign(3.0, 5.0, 5.0, 3.0), 0.0);
        let e = prod_err(a, b, a * b) as f64;
        assert_eq!(e, a as f64 * b as f64 - (a * b) as f64);
    }
}
