//! The mirrors of the methods that read precomputed planes from `tri_data` instead of the
//! vertices ([`crate::methods::precompute`]): Baldwin–Weber and Havel–Herout.

use glam::Vec3;

use super::{Arith, Isect};

fn xyz(v: [f32; 4]) -> Vec3 {
    Vec3::new(v[0], v[1], v[2])
}

/// KEEP IN SYNC with shaders/baldwin_weber.wgsl.
pub fn baldwin_weber<A: Arith>(orig: Vec3, dir: Vec3, data: &[[f32; 4]]) -> Option<Isect> {
    let (r0, r1, r2) = (data[0], data[1], data[2]);
    let trans_s = A::dot(xyz(r2), orig) + r2[3];
    let trans_d = A::dot(xyz(r2), dir);
    if trans_d == 0.0 {
        return None;
    }
    let t = -trans_s / trans_d;
    let p = Vec3::new(
        A::mul_add(t, dir.x, orig.x),
        A::mul_add(t, dir.y, orig.y),
        A::mul_add(t, dir.z, orig.z),
    );
    let u = A::dot(xyz(r0), p) + r0[3];
    let v = A::dot(xyz(r1), p) + r1[3];
    (u >= 0.0 && v >= 0.0 && u + v <= 1.0).then_some(Isect { t, u, v })
}

/// KEEP IN SYNC with shaders/havel_herout.wgsl.
pub fn havel_herout<A: Arith>(orig: Vec3, dir: Vec3, data: &[[f32; 4]]) -> Option<Isect> {
    let (pl, p1, p2) = (data[0], data[1], data[2]);
    let det = A::dot(xyz(pl), dir);
    if det == 0.0 {
        return None;
    }
    let tt = pl[3] - A::dot(xyz(pl), orig);
    let p = Vec3::new(
        A::mul_add(tt, dir.x, det * orig.x),
        A::mul_add(tt, dir.y, det * orig.y),
        A::mul_add(tt, dir.z, det * orig.z),
    );
    let u = A::mul_add(det, p1[3], A::dot(p, xyz(p1)));
    let v = A::mul_add(det, p2[3], A::dot(p, xyz(p2)));
    let w = det - u - v;
    if (u >= 0.0 && v >= 0.0 && w >= 0.0) || (u <= 0.0 && v <= 0.0 && w <= 0.0) {
        let inv_det = 1.0 / det;
        return Some(Isect {
            t: tt * inv_det,
            u: u * inv_det,
            v: v * inv_det,
        });
    }
    None
}
