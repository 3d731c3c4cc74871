//! The f64 references of the all-hits queries ([`crate::gpu::rays::hits`]): every hit of a ray
//! ([`all_hits_f64`]: any hit is "not empty", count its length, the list itself), and the
//! generalised winding number ([`winding_number`]) that occupancy is checked against.
//!
//! The hits use [`mt_f64`] (the nearest-hit reference's f64 Möller–Trumbore, edges inclusive),
//! so a ray through a shared edge is counted by both triangles there: tests exclude such rays
//! with [`super::reference::near_edge`], or know their answer exactly (a ray through a convex
//! closed mesh crosses it twice).

use glam::DVec3;

use super::reference::{mt_f64, Hit64};
use crate::camera::Ray;
use crate::scene::Geometry;

/// Every hit of `ray` over all triangles with `t_min < t < t_max`, sorted by (t, id) (the
/// list's order), t in units of `ray.dir`.
pub fn all_hits_f64(geom: &Geometry, ray: &Ray, t_min: f64, t_max: f64) -> Vec<Hit64> {
    let mut out: Vec<Hit64> = (0..geom.triangle_count())
        .filter_map(|id| {
            let [a, b, c] = geom.triangle(id).map(|p| p.as_dvec3());
            let (t, u, v) = mt_f64(ray, a, b, c)?;
            (t > t_min && t < t_max).then_some(Hit64 {
                t,
                u,
                v,
                id: id as u32,
            })
        })
        .collect();
    out.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.id.cmp(&b.id)));
    out
}

/// The generalised winding number of `geom` at `p` (Jacobson et al. 2013): the solid angle
/// of every triangle seen from `p` (Van Oosterom–Strackee), summed, over 4π. 1 inside and 0
/// outside a closed, outward-oriented mesh; between them where the mesh has holes. In f64:
/// exact enough away from the surface, where tests take their points.
pub fn winding_number(geom: &Geometry, p: DVec3) -> f64 {
    let mut sum = 0.0;
    for id in 0..geom.triangle_count() {
        let [a, b, c] = geom.triangle(id).map(|q| q.as_dvec3() - p);
        let (la, lb, lc) = (a.length(), b.length(), c.length());
        let num = a.dot(b.cross(c));
        let den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
        sum += 2.0 * num.atan2(den);
    }
    sum / (4.0 * std::f64::consts::PI)
}

/// The distance from `p` to the nearest vertex, edge or face of `geom` (brute force, f64): how
/// far a test point is from where inside/outside is ill-posed.
pub fn surface_distance(geom: &Geometry, p: DVec3) -> f64 {
    (0..geom.triangle_count())
        .map(|id| {
            let [a, b, c] = geom.triangle(id).map(|q| q.as_dvec3());
            point_triangle_distance(p, a, b, c)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The distance from `p` to triangle abc: to its plane where p projects inside, else to the
/// nearest of its edges.
fn point_triangle_distance(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let n = (b - a).cross(c - a);
    let seg = |s: DVec3, e: DVec3| {
        let d = e - s;
        let t = ((p - s).dot(d) / d.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
        (p - (s + d * t)).length()
    };
    let edges = seg(a, b).min(seg(b, c)).min(seg(c, a));
    if n.length_squared() == 0.0 {
        return edges;
    }
    let inside = [(a, b), (b, c), (c, a)]
        .iter()
        .all(|&(s, e)| (e - s).cross(p - s).dot(n) >= 0.0);
    if inside {
        (p - a).dot(n).abs() / n.length()
    } else {
        edges
    }
}
