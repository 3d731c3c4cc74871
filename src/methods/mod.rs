//! CPU mirrors of the WGSL intersection methods (`shaders/<name>.wgsl`), in f32 doing the same
//! operations in the same order, plus each method's per-triangle precomputation
//! ([`crate::Method::precompute`]).
//!
//! KEEP IN SYNC with the shaders: each function names its WGSL twin. The mirrors are generic
//! over [`Arith`], so the accuracy suite can ask whether the device fuses multiply-adds:
//! [`Plain`] rounds every product and sum (what the WGSL says), [`Fused`] evaluates `dot`,
//! `cross` and `a - s*b` with single-rounding `mul_add` where a compiler that contracts would
//! (explicit WGSL `fma` is `mul_add` in both).

pub mod method;

pub use method::Method;

use glam::{DVec3, Vec3};

use crate::scene::Geometry;

/// How the mirror rounds the products inside `dot`, `cross` and `a - s*b`.
pub trait Arith {
    fn dot(a: Vec3, b: Vec3) -> f32;
    fn cross(a: Vec3, b: Vec3) -> Vec3;
    /// `a - s * b`.
    fn sub_mul(a: f32, s: f32, b: f32) -> f32;
    /// `a * b - c * d` where the WGSL writes it plainly.
    fn diff_prod(a: f32, b: f32, c: f32, d: f32) -> f32;
}

/// Every operation rounded separately.
pub struct Plain;
/// Products contracted into fused multiply-adds.
pub struct Fused;

impl Arith for Plain {
    fn dot(a: Vec3, b: Vec3) -> f32 {
        a.x * b.x + a.y * b.y + a.z * b.z
    }
    fn cross(a: Vec3, b: Vec3) -> Vec3 {
        Vec3::new(
            a.y * b.z - a.z * b.y,
            a.z * b.x - a.x * b.z,
            a.x * b.y - a.y * b.x,
        )
    }
    fn sub_mul(a: f32, s: f32, b: f32) -> f32 {
        a - s * b
    }
    fn diff_prod(a: f32, b: f32, c: f32, d: f32) -> f32 {
        a * b - c * d
    }
}

impl Arith for Fused {
    fn dot(a: Vec3, b: Vec3) -> f32 {
        a.z.mul_add(b.z, a.y.mul_add(b.y, a.x * b.x))
    }
    fn cross(a: Vec3, b: Vec3) -> Vec3 {
        Vec3::new(
            a.y.mul_add(b.z, -(a.z * b.y)),
            a.z.mul_add(b.x, -(a.x * b.z)),
            a.x.mul_add(b.y, -(a.y * b.x)),
        )
    }
    fn sub_mul(a: f32, s: f32, b: f32) -> f32 {
        (-s).mul_add(b, a)
    }
    fn diff_prod(a: f32, b: f32, c: f32, d: f32) -> f32 {
        a.mul_add(b, -(c * d))
    }
}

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
        Method::Mt97 => mt97::<A>(orig, dir, a, b, c),
        Method::Mt97Cull => mt97_cull::<A>(orig, dir, a, b, c, tri.mirrored),
        Method::Watertight => watertight::<A>(orig, dir, a, b, c, true),
        Method::WatertightNoF64 => watertight::<A>(orig, dir, a, b, c, false),
        Method::BaldwinWeber => baldwin_weber::<A>(orig, dir, tri.data),
        Method::HavelHerout => havel_herout::<A>(orig, dir, tri.data),
        Method::MtF64 => mt_f64(orig, dir, a, b, c),
    }
}

/// KEEP IN SYNC with shaders/mt97.wgsl.
pub fn mt97<A: Arith>(orig: Vec3, dir: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<Isect> {
    const EPSILON: f32 = 0.000001;
    let e1 = b - a;
    let e2 = c - a;
    let pv = A::cross(dir, e2);
    let det = A::dot(e1, pv);
    if det.abs() < EPSILON {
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
/// watertight_nof64.wgsl.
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
        t.mul_add_if::<A>(dir.x, orig.x),
        t.mul_add_if::<A>(dir.y, orig.y),
        t.mul_add_if::<A>(dir.z, orig.z),
    );
    let u = A::dot(xyz(r0), p) + r0[3];
    let v = A::dot(xyz(r1), p) + r1[3];
    (u >= 0.0 && v >= 0.0 && u + v <= 1.0).then_some(Isect { t, u, v })
}

/// `self * b + c`, fused under [`Fused`].
trait MulAddIf {
    fn mul_add_if<A: Arith>(self, b: f32, c: f32) -> f32;
}
impl MulAddIf for f32 {
    fn mul_add_if<A: Arith>(self, b: f32, c: f32) -> f32 {
        // sub_mul(c, -self, b) = c + self * b, with the same rounding choice as A.
        A::sub_mul(c, -self, b)
    }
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
        tt.mul_add_if::<A>(dir.x, det * orig.x),
        tt.mul_add_if::<A>(dir.y, det * orig.y),
        tt.mul_add_if::<A>(dir.z, det * orig.z),
    );
    let u = det.mul_add_if::<A>(p1[3], A::dot(p, xyz(p1)));
    let v = det.mul_add_if::<A>(p2[3], A::dot(p, xyz(p2)));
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

/// KEEP IN SYNC with shaders/mt_f64.wgsl (f64 throughout, so no [`Arith`] choice).
pub fn mt_f64(orig: Vec3, dir: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<Isect> {
    let o = orig.as_dvec3();
    let d = dir.as_dvec3();
    let a64 = a.as_dvec3();
    let e1 = b.as_dvec3() - a64;
    let e2 = c.as_dvec3() - a64;
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    if det * det <= 1e-24 * e1.dot(e1) * e2.dot(e2) {
        return None;
    }
    let inv_det = 1.0 / det;
    let tv = o - a64;
    let u = tv.dot(pv) * inv_det;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let qv = tv.cross(e1);
    let v = d.dot(qv) * inv_det;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some(Isect {
        t: (e2.dot(qv) * inv_det) as f32,
        u: u as f32,
        v: v as f32,
    })
}

/// [`crate::Method::precompute`].
pub fn precompute(method: Method, g: &Geometry) -> Vec<[f32; 4]> {
    let f: fn(DVec3, DVec3, DVec3) -> [[f32; 4]; 3] = match method {
        Method::BaldwinWeber => baldwin_weber_precompute,
        Method::HavelHerout => havel_herout_precompute,
        _ => return Vec::new(),
    };
    let mut out = Vec::with_capacity(3 * g.triangle_count());
    for i in 0..g.triangle_count() {
        let [a, b, c] = g.triangle(i).map(|p| p.as_dvec3());
        out.extend(f(a, b, c));
    }
    out
}

fn row(v: DVec3, w: f64) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, w as f32]
}

fn all_finite(rows: &[[f32; 4]; 3]) -> bool {
    rows.iter().flatten().all(|x| x.is_finite())
}

/// Baldwin–Weber's transform rows (see shaders/baldwin_weber.wgsl), in f64 rounded once.
/// With f the free unit axis (where |n| is largest): rows (e2 × f)/n_f, (f × e1)/n_f and
/// n/n_f, each with offset -row·A. KEEP IN SYNC with shaders/baldwin_weber.wgsl.
pub fn baldwin_weber_precompute(a: DVec3, b: DVec3, c: DVec3) -> [[f32; 4]; 3] {
    const DEGENERATE: [[f32; 4]; 3] = [[0.0; 4], [0.0; 4], [0.0, 0.0, 0.0, 1.0]];
    let e1 = b - a;
    let e2 = c - a;
    let n = e1.cross(e2);
    let an = n.abs();
    let k = if an.x > an.y && an.x > an.z {
        0
    } else if an.y > an.z {
        1
    } else {
        2
    };
    if n[k] == 0.0 {
        return DEGENERATE;
    }
    let mut f = DVec3::ZERO;
    f[k] = 1.0;
    let r0 = e2.cross(f) / n[k];
    let r1 = f.cross(e1) / n[k];
    let r2 = n / n[k];
    let rows = [
        row(r0, -r0.dot(a)),
        row(r1, -r1.dot(a)),
        row(r2, -r2.dot(a)),
    ];
    if all_finite(&rows) {
        rows
    } else {
        DEGENERATE
    }
}

/// Havel–Herout's planes (see shaders/havel_herout.wgsl), in f64 rounded once.
/// KEEP IN SYNC with shaders/havel_herout.wgsl.
pub fn havel_herout_precompute(a: DVec3, b: DVec3, c: DVec3) -> [[f32; 4]; 3] {
    let e1 = b - a;
    let e2 = c - a;
    let n = e1.cross(e2);
    let nn = n.dot(n);
    if nn == 0.0 {
        return [[0.0; 4]; 3];
    }
    let n1 = e2.cross(n) / nn;
    let n2 = n.cross(e1) / nn;
    let rows = [row(n, n.dot(a)), row(n1, -n1.dot(a)), row(n2, -n2.dot(a))];
    if all_finite(&rows) && rows[0][..3].iter().any(|&x| x != 0.0) {
        rows
    } else {
        [[0.0; 4]; 3]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let bw = baldwin_weber_precompute(t.a.as_dvec3(), t.b.as_dvec3(), t.c.as_dvec3());
        let hh = havel_herout_precompute(t.a.as_dvec3(), t.b.as_dvec3(), t.c.as_dvec3());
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
        let bw = baldwin_weber_precompute(a, b, 2.0 * b);
        let hh = havel_herout_precompute(a, b, b);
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
