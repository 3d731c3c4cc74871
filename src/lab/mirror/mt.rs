//! The Möller–Trumbore mirrors: MT97 double-sided and culling in f32, and the f64 variant
//! (on [`crate::lab::reference::mt64`], the one f64 Möller–Trumbore).

use glam::Vec3;

use super::{Arith, Isect, Plain};
use crate::lab::reference::mt64;

/// Double-sided Möller–Trumbore in f32, rounding as `A` says: the arithmetic the f32 tests
/// share. `parallel(det, e1, e2)` says which determinants count as no hit.
#[inline]
pub fn mt32<A: Arith>(
    orig: Vec3,
    dir: Vec3,
    [a, b, c]: [Vec3; 3],
    parallel: impl Fn(f32, Vec3, Vec3) -> bool,
) -> Option<Isect> {
    let e1 = b - a;
    let e2 = c - a;
    let pv = A::cross(dir, e2);
    let det = A::dot(e1, pv);
    if parallel(det, e1, e2) {
        return None;
    }
    let inv_det = 1.0 / det;
    let tv = orig - a;
    let u = A::dot(tv, pv) * inv_det;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let qv = A::cross(tv, e1);
    let v = A::dot(dir, qv) * inv_det;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some(Isect {
        t: A::dot(e2, qv) * inv_det,
        u,
        v,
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
