//! The watertight mirrors (Woop–Benthin–Wald 2013): the shear and scale per ray, the edge
//! functions with the paper's f64 fallback or with exact-sign products in f32 (Dekker's
//! split), and the conservative t bound.

use glam::Vec3;

use super::{Arith, Isect};

fn gamma(n: f32) -> f32 {
    const EPS: f32 = 5.960_464_5e-8;
    (n * EPS) / (1.0 - n * EPS)
}

/// Dekker's exact rounding error `a*b - p` of `p = fl(a*b)`, on a mask split.
/// KEEP IN SYNC with `wt_prod_err` in shaders/watertight_nof64.wgsl.
pub fn prod_err(a: f32, b: f32, p: f32) -> f32 {
    let ah = f32::from_bits(a.to_bits() & 0xffff_f000);
    let al = a - ah;
    let bh = f32::from_bits(b.to_bits() & 0xffff_f000);
    let bl = b - bh;
    (((ah * bh - p) + ah * bl) + al * bh) + al * bl
}

/// `a*b - c*d` with the exact sign, 0 only where exactly 0 (barring under/overflow).
/// KEEP IN SYNC with `wt_edge` in shaders/watertight_nof64.wgsl.
pub fn edge_exact_sign(a: f32, b: f32, c: f32, d: f32) -> f32 {
    let p = a * b;
    let q = c * d;
    if p != q {
        return p - q;
    }
    prod_err(a, b, p) - prod_err(c, d, q)
}

/// KEEP IN SYNC with shaders/watertight_common.wgsl + watertight.wgsl (`f64_fallback`) or
/// watertight_nof64.wgsl, with the override `ties_once` at its default (false: a tie is inside
/// for both neighbours); the all-hits queries' `true` is checked on the GPU against exact
/// answers instead (tests/gpu/hits.rs).
pub fn watertight<A: Arith>(
    orig: Vec3,
    dir: Vec3,
    a: Vec3,
    b: Vec3,
    c: Vec3,
    f64_fallback: bool,
) -> Option<Isect> {
    // wt_ray
    let ad = dir.abs();
    let mut kz = 0usize;
    if ad.y > ad.x {
        kz = 1;
    }
    if ad.z > ad.x.max(ad.y) {
        kz = 2;
    }
    let mut kx = (kz + 1) % 3;
    let mut ky = (kx + 1) % 3;
    if dir[kz] < 0.0 {
        std::mem::swap(&mut kx, &mut ky);
    }
    let s = Vec3::new(dir[kx] / dir[kz], dir[ky] / dir[kz], 1.0 / dir[kz]);
    // wt_vertex
    let vert = |p: Vec3| {
        Vec3::new(
            A::sub_mul(p[kx], s.x, p[kz]),
            A::sub_mul(p[ky], s.y, p[kz]),
            s.z * p[kz],
        )
    };
    let pa = vert(a - orig);
    let pb = vert(b - orig);
    let pc = vert(c - orig);
    let (e0, e1, e2) = if f64_fallback {
        let mut e = (
            A::diff_prod(pc.x, pb.y, pc.y, pb.x),
            A::diff_prod(pa.x, pc.y, pa.y, pc.x),
            A::diff_prod(pb.x, pa.y, pb.y, pa.x),
        );
        if e.0 == 0.0 || e.1 == 0.0 || e.2 == 0.0 {
            let (ax, ay, bx, by, cx, cy) = (
                pa.x as f64,
                pa.y as f64,
                pb.x as f64,
                pb.y as f64,
                pc.x as f64,
                pc.y as f64,
            );
            e = (
                (cx * by - cy * bx) as f32,
                (ax * cy - ay * cx) as f32,
                (bx * ay - by * ax) as f32,
            );
        }
        e
    } else {
        (
            edge_exact_sign(pc.x, pb.y, pc.y, pb.x),
            edge_exact_sign(pa.x, pc.y, pa.y, pc.x),
            edge_exact_sign(pb.x, pa.y, pb.y, pa.x),
        )
    };
    // wt_finish
    if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0) {
        return None;
    }
    let det = e0 + e1 + e2;
    if det == 0.0 {
        return None;
    }
    let tt = e0 * pa.z + e1 * pb.z + e2 * pc.z;
    if (det < 0.0 && tt >= 0.0) || (det > 0.0 && tt <= 0.0) {
        return None;
    }
    let inv_det = 1.0 / det;
    let t = tt * inv_det;
    let max_zt = pa.z.abs().max(pb.z.abs().max(pc.z.abs()));
    let delta_z = gamma(3.0) * max_zt;
    let max_xt = pa.x.abs().max(pb.x.abs().max(pc.x.abs()));
    let max_yt = pa.y.abs().max(pb.y.abs().max(pc.y.abs()));
    let delta_x = gamma(5.0) * (max_xt + max_zt);
    let delta_y = gamma(5.0) * (max_yt + max_zt);
    let delta_e = 2.0 * (gamma(2.0) * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
    let max_e = e0.abs().max(e1.abs().max(e2.abs()));
    let delta_t =
        3.0 * (gamma(3.0) * max_e * max_zt + delta_e * max_zt + delta_z * max_e) * inv_det.abs();
    if t <= delta_t {
        return None;
    }
    Some(Isect {
        t,
        u: e1 * inv_det,
        v: e2 * inv_det,
    })
}
