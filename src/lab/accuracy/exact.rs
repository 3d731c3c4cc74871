//! The exact reference: which triangles a ray hits, by exact predicates (the `robust` crate),
//! and how many distinct surface crossings those are. See [`super`] for the rules.

use glam::DVec3;
use rayon::prelude::*;

use crate::lab::count::Ray32;
use crate::lab::reference::mt64;
use crate::scene::Geometry;

/// One triangle the exact reference says the ray hits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactHit {
    pub id: u32,
    /// The ray meets the triangle's front face (counter-clockwise seen from the origin; the
    /// other way for a mirrored instance), which is what a culling method keeps.
    pub front: bool,
    pub t: f64,
    pub u: f64,
    pub v: f64,
}

fn c3(v: DVec3) -> robust::Coord3D<f64> {
    robust::Coord3D {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn degenerate(a: DVec3, b: DVec3, c: DVec3) -> bool {
    let o2 = |p: DVec3, q: DVec3, r: DVec3, i: usize, j: usize| {
        robust::orient2d(
            robust::Coord { x: p[i], y: p[j] },
            robust::Coord { x: q[i], y: q[j] },
            robust::Coord { x: r[i], y: r[j] },
        )
    };
    o2(a, b, c, 0, 1) == 0.0 && o2(a, b, c, 1, 2) == 0.0 && o2(a, b, c, 2, 0) == 0.0
}

/// Every triangle of `geom` that `ray` hits with `t_min < t < t_max`, by exact predicates
/// (see the module docs).
pub fn exact_hits(geom: &Geometry, ray: &Ray32, t_min: f64, t_max: f64) -> Vec<ExactHit> {
    let o = ray.orig.as_dvec3();
    let d = ray.dir.as_dvec3();
    let zero = c3(DVec3::ZERO);
    let mut out = Vec::new();
    for id in 0..geom.triangle_count() {
        let [a, b, c] = geom.triangle(id).map(|p| p.as_dvec3());
        let (pa, pb, pc) = (a - o, b - o, c - o);
        let s = [
            robust::orient3d(c3(d), c3(pa), c3(pb), zero),
            robust::orient3d(c3(d), c3(pb), c3(pc), zero),
            robust::orient3d(c3(d), c3(pc), c3(pa), zero),
        ];
        let inside = (s.iter().all(|&x| x >= 0.0) || s.iter().all(|&x| x <= 0.0))
            && s.iter().any(|&x| x != 0.0);
        if !inside || degenerate(a, b, c) {
            continue;
        }
        // Exact sign of t: sign((A − o)·n) · sign(d·n), and d·n = Σ s has the sign of any
        // nonzero s.
        let side = robust::orient3d(c3(a), c3(b), c3(c), c3(o));
        let dn = s.iter().copied().find(|&x| x != 0.0).unwrap();
        let t_sign = side * dn;
        // f64 t, u, v (Möller–Trumbore without its parallel and bounds tests, which never
        // returns None: the predicates above decided).
        let Some((t, u, v)) = mt64(o, d, [a, b, c], |_, _, _| false, false) else {
            continue;
        };
        // robust's orient3d(p, q, r, s) is (p − s)·((q − s) × (r − s)), so `side` = (A − o)·n
        // and t = side / (d·n) has the exact sign `t_sign`. With t_min = 0 that sign decides;
        // otherwise the f64 t is compared.
        let t_ok = if t_min == 0.0 {
            t_sign > 0.0
        } else {
            t > t_min
        };
        if t_ok && t < t_max {
            let mirrored = geom.mirrored.get(id).copied().unwrap_or(false);
            // Σ s = d·n; front face where d·n < 0.
            out.push(ExactHit {
                id: id as u32,
                front: (dn < 0.0) != mirrored,
                t,
                u,
                v,
            });
        }
    }
    out
}

/// Distinct surface crossings among `hits`: hits whose t agree to 1e-9 (relative) are one
/// crossing (a shared edge or vertex).
pub fn crossings(hits: &[ExactHit]) -> usize {
    let mut t: Vec<f64> = hits.iter().map(|h| h.t).collect();
    t.sort_by(f64::total_cmp);
    let mut n = 0;
    let mut start = f64::NAN;
    for x in t {
        if !(n > 0 && (x - start).abs() <= 1e-9 * x.abs().max(start.abs()).max(1e-30)) {
            n += 1;
            start = x;
        }
    }
    n
}

/// The reference for every ray, in parallel.
pub fn exact_all(geom: &Geometry, rays: &[Ray32], t_min: f64, t_max: f64) -> Vec<Vec<ExactHit>> {
    rays.par_iter()
        .map(|r| exact_hits(geom, r, t_min, t_max))
        .collect()
}
