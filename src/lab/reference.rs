//! The f64 reference: the same camera and Möller–Trumbore in f64, used by the tests to check
//! the GPU per pixel ([`ReferenceFrame`], [`nearest_f64`], [`near_edge`]). [`mt64`] is the one
//! f64 Möller–Trumbore: the f64 mirror of `shaders/mt_f64.wgsl` and the exact reference's t, u
//! and v use it too. (The f32 mirror of the shader's arithmetic is [`super::mirror`].)

use glam::DVec3;

use crate::camera::{Camera, Ray};
use crate::frame::{Frame, MISS_ID};
use crate::scene::Geometry;

/// An f64 intersection: ray distance and barycentrics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit64 {
    pub t: f64,
    pub u: f64,
    pub v: f64,
    pub id: u32,
}

/// Double-sided Möller–Trumbore in f64, edges inclusive: the arithmetic every f64 test here
/// shares. `parallel(det, e1, e2)` says which determinants count as a ray parallel to the
/// triangle (no hit). With `bounded` false, u and v are not range-checked (for a caller that
/// decided inside or outside another way).
#[inline]
pub fn mt64(
    origin: DVec3,
    dir: DVec3,
    [a, b, c]: [DVec3; 3],
    parallel: impl Fn(f64, DVec3, DVec3) -> bool,
    bounded: bool,
) -> Option<(f64, f64, f64)> {
    let e1 = b - a;
    let e2 = c - a;
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if parallel(det, e1, e2) {
        return None;
    }
    let inv = 1.0 / det;
    let s = origin - a;
    let u = s.dot(p) * inv;
    if bounded && !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) * inv;
    if bounded && (v < 0.0 || u + v > 1.0) {
        return None;
    }
    Some((e2.dot(q) * inv, u, v))
}

/// Double-sided Möller–Trumbore in f64 with no epsilon (a hit needs det ≠ 0): the accuracy
/// reference. Edges are inclusive.
pub fn mt_f64(ray: &Ray, a: DVec3, b: DVec3, c: DVec3) -> Option<(f64, f64, f64)> {
    let parallel = |det: f64, _, _| det == 0.0 || !det.is_finite();
    mt64(ray.origin, ray.dir, [a, b, c], parallel, true)
}

/// Nearest hit of `ray` over all triangles with `t_min < t < t_max`, ties to the smaller id
/// (the GPU's order).
pub fn nearest_f64(geom: &Geometry, ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit64> {
    let mut best: Option<Hit64> = None;
    for id in 0..geom.triangle_count() {
        let [a, b, c] = geom.triangle(id).map(|p| p.as_dvec3());
        if let Some((t, u, v)) = mt_f64(ray, a, b, c) {
            if t > t_min && t < t_max && best.is_none_or(|h| t < h.t) {
                best = Some(Hit64 {
                    t,
                    u,
                    v,
                    id: id as u32,
                });
            }
        }
    }
    best
}

/// Whether `ray` passes within `delta` (world units, in the triangle's plane) of the boundary
/// of any triangle it meets at `t_min < t < t_max`, or of one it just misses. Pixels where
/// this holds may legitimately classify differently in f32; tests exclude them.
pub fn near_edge(
    geom: &Geometry,
    ray: &Ray,
    t_min: f64,
    t_max: f64,
    delta: impl Fn(f64) -> f64,
) -> bool {
    for id in 0..geom.triangle_count() {
        let [a, b, c] = geom.triangle(id).map(|p| p.as_dvec3());
        let e1 = b - a;
        let e2 = c - a;
        let n = e1.cross(e2);
        let area2 = n.length();
        if area2 == 0.0 {
            continue;
        }
        let denom = n.dot(ray.dir);
        if denom == 0.0 {
            continue;
        }
        let t = n.dot(a - ray.origin) / denom;
        if !(t > t_min && t < t_max) {
            continue;
        }
        let p = ray.origin + ray.dir * t;
        // Signed distances to the three edges, positive inside.
        let d = [(b, c), (c, a), (a, b)].map(|(p0, p1)| {
            let e = p1 - p0;
            n.cross(e).normalize().dot(p - p0)
        });
        let dl = delta(t);
        let inside_grown = d.iter().all(|&x| x > -dl);
        let near = d.iter().any(|&x| x.abs() <= dl);
        if inside_grown && near {
            return true;
        }
    }
    false
}

/// A reference render: per pixel, the f64 nearest hit, and whether the pixel is near an edge
/// (within `edge_rel × t` of a triangle boundary).
pub struct ReferenceFrame {
    pub width: u32,
    pub height: u32,
    pub hits: Vec<Option<Hit64>>,
    pub near_edge: Vec<bool>,
}

impl ReferenceFrame {
    /// Renders `geom` through `camera` in f64.
    pub fn render(
        geom: &Geometry,
        camera: &Camera,
        t_min: f64,
        t_max: f64,
        edge_rel: f64,
    ) -> ReferenceFrame {
        let n = camera.width() as usize * camera.height() as usize;
        let mut hits = Vec::with_capacity(n);
        let mut near = Vec::with_capacity(n);
        for row in 0..camera.height() {
            for col in 0..camera.width() {
                let ray = camera.pixel_ray(col, row);
                hits.push(nearest_f64(geom, &ray, t_min, t_max));
                let scale = ray.origin.length();
                near.push(near_edge(geom, &ray, t_min, t_max, |t| {
                    edge_rel * (t + scale)
                }));
            }
        }
        ReferenceFrame {
            width: camera.width(),
            height: camera.height(),
            hits,
            near_edge: near,
        }
    }

    /// As a [`Frame`] rounded to f32 (z from the f64 rays).
    pub fn to_frame(&self, camera: &Camera) -> Frame {
        let mut f = Frame::empty(self.width, self.height);
        let fwd = camera.forward();
        for (i, h) in self.hits.iter().enumerate() {
            if let Some(h) = h {
                let ray = camera.pixel_ray(i as u32 % self.width, i as u32 / self.width);
                f.t[i] = h.t as f32;
                f.z[i] = (h.t * ray.dir.dot(fwd)) as f32;
                f.uv[i] = [h.u as f32, h.v as f32];
                f.ids[i] = h.id;
            } else {
                f.ids[i] = MISS_ID;
            }
        }
        f
    }
}
