//! Each method's per-triangle data ([`Method::precompute`]): what Baldwin–Weber and
//! Havel–Herout read from `tri_data` instead of the vertices. Computed in f64 and rounded once,
//! on the host, at upload.

use glam::DVec3;

use super::Method;
use crate::scene::Geometry;

/// [`Method::precompute`].
pub fn precompute(method: Method, g: &Geometry) -> Vec<[f32; 4]> {
    let f: fn(DVec3, DVec3, DVec3) -> [[f32; 4]; 3] = match method {
        Method::BaldwinWeber => baldwin_weber,
        Method::HavelHerout => havel_herout,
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
pub fn baldwin_weber(a: DVec3, b: DVec3, c: DVec3) -> [[f32; 4]; 3] {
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
pub fn havel_herout(a: DVec3, b: DVec3, c: DVec3) -> [[f32; 4]; 3] {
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
