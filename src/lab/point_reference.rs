//! The point queries' exact-enough references in f64 (src/gpu/points/, docs/query.md): the
//! closest point of a triangle by Ericson's Voronoi regions, the brute-force nearest triangle
//! of a geometry, and the generalised winding number (Jacobson et al. 2013) that decides
//! inside/outside for the signed distance's tests.
//!
//! Ties: the brute force keeps the smaller id on an exactly equal f64 distance, as the GPU does
//! in f32; the tests compare ids only where the two nearest distances are apart by more than
//! their stated tolerance.

use glam::DVec3;

use crate::scene::Geometry;

/// The closest point of triangle (a, b, c) to p in f64: the point and (u, v) (weights of b and
/// c), by Ericson's RTCD 5.1.5, the same regions as `shaders/point_closest.wgsl`, plus the
/// region index (0 face, 1..=3 vertices a, b, c, 4..=6 edges ab, bc, ca).
pub fn closest_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> (DVec3, f64, f64, u32) {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, 0.0, 0.0, 1);
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return (b, 1.0, 0.0, 2);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let w = d1 / (d1 - d3);
        return (a + w * ab, w, 0.0, 4);
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return (c, 0.0, 1.0, 3);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + w * ac, 0.0, w, 6);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + w * (c - b), 1.0 - w, w, 5);
    }
    let sum = va + vb + vc;
    if sum <= 0.0 {
        // No area: the nearer of the segments ab and bc.
        let seg = |x: DVec3, y: DVec3| {
            let e = y - x;
            let t = if e.length_squared() > 0.0 {
                ((p - x).dot(e) / e.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (x + t * e, t)
        };
        let (q0, t0) = seg(a, b);
        let (q1, t1) = seg(b, c);
        return if (p - q1).length() < (p - q0).length() {
            (q1, 1.0 - t1, t1, 5)
        } else {
            (q0, t0, 0.0, 4)
        };
    }
    let (v, w) = (vb / sum, vc / sum);
    (a + v * ab + w * ac, v, w, 0)
}

/// The nearest triangle of `g` to `p`, by brute force in f64.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NearestF64 {
    pub dist: f64,
    pub point: DVec3,
    pub id: u32,
    pub u: f64,
    pub v: f64,
    pub region: u32,
    /// The distance of the second-nearest triangle (+inf with fewer than two): how far the
    /// answer is from a tie.
    pub second: f64,
}

/// [`NearestF64`] of `p` over every triangle of `g`; `None` for an empty geometry.
pub fn nearest(g: &Geometry, p: DVec3) -> Option<NearestF64> {
    let mut best: Option<NearestF64> = None;
    let mut second = f64::INFINITY;
    for id in 0..g.triangle_count() {
        let [a, b, c] = g.triangle(id).map(|v| v.as_dvec3());
        let (q, u, v, region) = closest_on_triangle(p, a, b, c);
        let dist = (p - q).length();
        match &best {
            Some(bst) if dist >= bst.dist => second = second.min(dist),
            _ => {
                if let Some(bst) = &best {
                    second = second.min(bst.dist);
                }
                best = Some(NearestF64 {
                    dist,
                    point: q,
                    id: id as u32,
                    u,
                    v,
                    region,
                    second: f64::INFINITY,
                });
            }
        }
    }
    best.map(|b| NearestF64 { second, ..b })
}

/// The generalised winding number (one definition, with the occupancy references).
pub use super::hits::winding_number;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regions_of_one_triangle() {
        let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::Y);
        let at = |p: DVec3| closest_on_triangle(p, a, b, c);
        assert_eq!(at(DVec3::new(0.25, 0.25, 1.0)).3, 0);
        assert_eq!(at(DVec3::new(-1.0, -1.0, 0.0)), (a, 0.0, 0.0, 1));
        assert_eq!(at(DVec3::new(2.0, -0.5, 0.0)).3, 2);
        assert_eq!(at(DVec3::new(-0.5, 2.0, 0.0)).3, 3);
        assert_eq!(at(DVec3::new(0.5, -1.0, 0.0)).0, DVec3::new(0.5, 0.0, 0.0));
        assert_eq!(at(DVec3::new(1.0, 1.0, 0.0)).3, 5);
        assert_eq!(at(DVec3::new(-1.0, 0.5, 0.0)).3, 6);
    }

    #[test]
    fn winding_number_of_an_icosphere() {
        let g = crate::procedural::icosphere(1);
        assert!((winding_number(&g, DVec3::ZERO) - 1.0).abs() < 1e-9);
        assert!(winding_number(&g, DVec3::new(2.0, 0.1, 0.0)).abs() < 1e-9);
    }
}
