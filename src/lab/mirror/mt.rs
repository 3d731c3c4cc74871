//! The Möller–Trumbore mirrors: the default with no fixed epsilon, MT97 double-sided and
//! culling in f32, and the f64 variant
//! (on [`crate::lab::reference::mt64`], the one f64 Möller–Trumbore).

use glam::Vec3;

use super::{Arith, Isect, Plain};
use crate::lab::reference::mt64;

/// Double-sided Möller–Trumbore in f32, rounding as `A` says: the arithmetic the f32 tests
/// share. `parallel(det, e1, e2)` says which determinants count as no hit. The bounds are
/// positive comparisons, so a NaN u or v is no hit (shaders/mt.wgsl's form; MT97's WGSL
/// negates them, which differs only where an intermediate overflows).
#[inline]
pub fn mt32<A: Arith>(
    orig: Vec3,
    dir: Vec3,
    [a, b, c]: [Vec3; 3],
    parallel: impl Fn(f32, Vec3, Vec3) -> bool,
) -> Option<Isect> {
    mt32_edges::<A>(dir, [b - a, c - a, orig - a], parallel, 0.0)
}

/// [`mt32`] from the edges `e1 = b - a`, `e2 = c - a` and `tv = orig - a`, with the bounds
/// widened by `w` (0: the inclusive bounds; shaders/mt.wgsl `mt_inside`).
#[inline]
fn mt32_edges<A: Arith>(
    dir: Vec3,
    [e1, e2, tv]: [Vec3; 3],
    parallel: impl Fn(f32, Vec3, Vec3) -> bool,
    w: f32,
) -> Option<Isect> {
    let pv = A::cross(dir, e2);
    let det = A::dot(e1, pv);
    if parallel(det, e1, e2) {
        return None;
    }
    let inv_det = 1.0 / det;
    let u = A::dot(tv, pv) * inv_det;
    if !(-w..=1.0 + w).contains(&u) {
        return None;
    }
    let qv = A::cross(tv, e1);
    let v = A::dot(dir, qv) * inv_det;
    if !(v >= -w && u + v <= 1.0 + w) {
        return None;
    }
    Some(Isect {
        t: A::dot(e2, qv) * inv_det,
        u,
        v,
    })
}

/// KEEP IN SYNC with shaders/mt.wgsl `mt_pow2_scale`: `(s, 1/s)`, the power of two that maps
/// `m`'s binade to [1, 2), exponents clamped so that both are normal.
pub fn pow2_scale(m: f32) -> (f32, f32) {
    let eb = ((m.to_bits() >> 23) & 0xff).clamp(1, 253);
    (f32::from_bits((254 - eb) << 23), f32::from_bits(eb << 23))
}

/// KEEP IN SYNC with shaders/mt.wgsl: MT97's arithmetic with no fixed epsilon, refusing only
/// `det == 0` (and, through the positive comparisons of [`mt32`], a NaN u or v: what an
/// overflowing `1/det` gives).
/// The edges and `orig - a` are scaled by [`pow2_scale`] of the largest edge component (exact),
/// t scaled back by its inverse (exact): MT97's bits wherever MT97 stays in the normal range.
pub fn mt<A: Arith>(orig: Vec3, dir: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<Isect> {
    mt_scaled::<A>(orig, dir, [a, b, c], |det, _, _| det == 0.0, 0.0)
}

/// KEEP IN SYNC with shaders/mt.wgsl `mt_frame` and `mt_values`: [`mt32`] in mt's normalised
/// frame (`parallel` sees the scaled edges), bounds widened by `w`, t scaled back. [`mt`] and
/// the lab candidates ([`super::candidates`]) differ only in `parallel` and `w`.
pub fn mt_scaled<A: Arith>(
    orig: Vec3,
    dir: Vec3,
    [a, b, c]: [Vec3; 3],
    parallel: impl Fn(f32, Vec3, Vec3) -> bool,
    w: f32,
) -> Option<Isect> {
    let (e1, e2) = (b - a, c - a);
    let (s, inv_s) = pow2_scale(e1.abs().max_element().max(e2.abs().max_element()));
    let scaled = [e1 * s, e2 * s, (orig - a) * s];
    let h = mt32_edges::<A>(dir, scaled, parallel, w)?;
    Some(Isect {
        t: h.t * inv_s,
        ..h
    })
}

/// KEEP IN SYNC with shaders/mt97.wgsl: the paper's fixed epsilon on the determinant.
pub fn mt97<A: Arith>(orig: Vec3, dir: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<Isect> {
    const EPSILON: f32 = 0.000001;
    mt32::<A>(orig, dir, [a, b, c], |det, _, _| det.abs() < EPSILON)
}

/// Möller–Trumbore in f32 that rejects a determinant only where it is below its own rounding
/// error (about 3·ε·|e1|·|e2|·|d|; the threshold is 1e-6 ≈ 8·ε relative), as `(t, u, v)`: a
/// triangle test for checking CPU BVH traversal against the brute-force loop
/// ([`crate::accel::TriangleTest`]). Such a det says nothing about the ray: on a zero-area
/// triangle it comes out as noise and the test would "hit" at the ray origin, in no box, where
/// no BVH can agree with the loop; MT97's absolute epsilon does not exclude that at larger
/// coordinates. NaN determinants are rejected too.
pub fn mt_det_rel(tri: &[Vec3; 3], orig: Vec3, dir: Vec3) -> Option<(f32, f32, f32)> {
    const DET_REL: f32 = 1e-6;
    let noise = |det: f32, e1: Vec3, e2: Vec3| {
        det.abs()
            .partial_cmp(&(DET_REL * e1.length() * e2.length() * dir.length()))
            != Some(std::cmp::Ordering::Greater)
    };
    mt32::<Plain>(orig, dir, *tri, noise).map(|h| (h.t, h.u, h.v))
}

/// [`mt`] (the default method) rounding as the WGSL says, as `(t, u, v)`: the triangle test
/// of the CPU BVH traversal ([`crate::accel::TriangleTest`]) where it must agree with the
/// GPU's default.
pub fn mt_f32(orig: Vec3, dir: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<(f32, f32, f32)> {
    mt::<Plain>(orig, dir, a, b, c).map(|h| (h.t, h.u, h.v))
}

/// [`mt97`] rounding as the WGSL says, as `(t, u, v)`: the triangle test of the CPU BVH
/// traversal ([`crate::accel::TriangleTest`]) where it must agree with the GPU's.
pub fn mt97_f32(orig: Vec3, dir: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<(f32, f32, f32)> {
    mt97::<Plain>(orig, dir, a, b, c).map(|h| (h.t, h.u, h.v))
}

/// KEEP IN SYNC with shaders/mt97_cull.wgsl.
pub fn mt97_cull<A: Arith>(
    orig: Vec3,
    dir: Vec3,
    a: Vec3,
    b: Vec3,
    c: Vec3,
    mirrored: bool,
) -> Option<Isect> {
    const EPSILON: f32 = 0.000001;
    let s = if mirrored { -1.0f32 } else { 1.0 };
    let e1 = b - a;
    let e2 = c - a;
    let pv = A::cross(dir, e2);
    let det = s * A::dot(e1, pv);
    if det < EPSILON {
        return None;
    }
    let tv = orig - a;
    let u = s * A::dot(tv, pv);
    if u < 0.0 || u > det {
        return None;
    }
    let qv = A::cross(tv, e1);
    let v = s * A::dot(dir, qv);
    if v < 0.0 || u + v > det {
        return None;
    }
    let inv_det = 1.0 / det;
    Some(Isect {
        t: s * A::dot(e2, qv) * inv_det,
        u: u * inv_det,
        v: v * inv_det,
    })
}

/// KEEP IN SYNC with shaders/mt_f64.wgsl (f64 throughout, so no [`Arith`] choice): the shader
/// rejects a determinant below 1e-12 of the edges' lengths.
pub fn mt_f64(orig: Vec3, dir: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<Isect> {
    let parallel =
        |det: f64, e1: glam::DVec3, e2: glam::DVec3| det * det <= 1e-24 * e1.dot(e1) * e2.dot(e2);
    let tri = [a, b, c].map(|p| p.as_dvec3());
    let (t, u, v) = mt64(orig.as_dvec3(), dir.as_dvec3(), tri, parallel, true)?;
    Some(Isect {
        t: t as f32,
        u: u as f32,
        v: v as f32,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pow2_scale_maps_the_binade_to_one_and_stays_normal() {
        for m in [
            1.0f32,
            1.5,
            3.0,
            1e-30,
            1e30,
            f32::MIN_POSITIVE,
            f32::MAX,
            0.0,
            1e-45,
        ] {
            let (s, inv) = pow2_scale(m);
            assert!(
                s.is_normal() && inv.is_normal() && s * inv == 1.0,
                "{m}: {s} {inv}"
            );
            if m.is_normal() && m < 1e38 && m > 1e-37 {
                assert!((1.0..2.0).contains(&(m * s)), "{m}: {}", m * s);
            }
        }
    }

    #[test]
    fn mt_is_mt97_where_mt97_hits_and_scales_exactly_where_it_does_not() {
        let (a, b, c) = (
            Vec3::ZERO,
            Vec3::new(2.0, 0.1, 0.0),
            Vec3::new(0.3, 1.0, 0.2),
        );
        let d = Vec3::new(0.1, 0.05, -1.0).normalize();
        let o = Vec3::new(0.7, 0.3, 3.0);
        let h97 = mt97::<Plain>(o, d, a, b, c).unwrap();
        assert_eq!(mt::<Plain>(o, d, a, b, c), Some(h97));
        for k in [-40, -20, -10, 10, 40] {
            let s = 2f32.powi(k);
            let h = mt::<Plain>(o * s, d, a * s, b * s, c * s).unwrap();
            assert_eq!((h.u, h.v, h.t), (h97.u, h97.v, h97.t * s), "2^{k}");
        }
        // MT97's epsilon drops the same triangle at a quarter of a millimetre (det ≈ 5e-7).
        let s = 2f32.powi(-12);
        assert!(mt97::<Plain>(o * s, d, a * s, b * s, c * s).is_none());
    }
}
