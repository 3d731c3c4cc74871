//! Angle-weighted pseudo-normals (Bærentzen & Aanæs 2005) of every triangle's face, vertices
//! and edges, computed on the host in f64: the sign of a signed distance is that of
//! (p − q) · n, with q the closest point and n the pseudo-normal of the feature (face, edge or
//! vertex) that q lies on. For a closed, consistently oriented manifold mesh that sign is the
//! inside/outside answer exactly (their theorem), with no extra rays. Where the mesh is open,
//! non-manifold or inconsistently wound, the sign near the bad edges and vertices can be wrong:
//! docs/query.md says when to use crossing parity instead.
//!
//! Adjacency is by exactly equal vertex positions (so split vertices, as glTF writes them for
//! hard edges and UV seams, still join), within one instance of the scene: two meshes that touch
//! do not share pseudo-normals. A vertex's pseudo-normal sums each incident face's unit normal
//! times the face's angle there; an edge's sums the unit normals of the faces on it (two on a
//! manifold edge). Degenerate faces (no area) add nothing. Faces are oriented outward by their
//! winding, flipped for mirrored instances (whose world winding is reversed).

use std::collections::HashMap;
use std::ops::Range;

use glam::{DVec3, Vec3};

use crate::scene::Geometry;

/// Pseudo-normals per triangle, in the WGSL's order (`pseudo_normals` of
/// `point_common.wgsl`): face, vertex A, B, C, edge AB, BC, CA.
pub const NORMALS_PER_TRIANGLE: usize = 7;

fn key(v: Vec3) -> [u32; 3] {
    // + 0.0 makes -0.0 equal to 0.0, as the positions compare.
    (v + Vec3::ZERO).to_array().map(|x| (x + 0.0).to_bits())
}

fn edge_key(a: [u32; 3], b: [u32; 3]) -> ([u32; 3], [u32; 3]) {
    if a <= b {
        (a, b)
    } else {
        (b, a)
    }
}

/// The outward unit normal of triangle `id` of `g` (zero where it has no area).
fn face_normal(g: &Geometry, id: usize) -> DVec3 {
    let [a, b, c] = g.triangle(id).map(|v| v.as_dvec3());
    let n = (b - a).cross(c - a).normalize_or_zero();
    if g.mirrored[id] {
        -n
    } else {
        n
    }
}

/// The angle at corner `p` of the triangle with the other corners `q`, `r`.
fn angle(p: DVec3, q: DVec3, r: DVec3) -> f64 {
    let (e, f) = (q - p, r - p);
    e.cross(f).length().atan2(e.dot(f))
}

/// [`NORMALS_PER_TRIANGLE`] unit vectors (as `[x, y, z, 0]`) per triangle of `g`, adjacency
/// taken within each of `groups` (triangle id ranges: the scene's instances).
pub fn pseudo_normals(g: &Geometry, groups: &[Range<usize>]) -> Vec<[f32; 4]> {
    let n = g.triangle_count();
    let mut out = vec![[0.0f32; 4]; n * NORMALS_PER_TRIANGLE];
    let put = |out: &mut Vec<[f32; 4]>, at: usize, v: DVec3| {
        let v = v.normalize_or_zero().as_vec3();
        out[at] = [v.x, v.y, v.z, 0.0];
    };
    for r in groups {
        let mut verts: HashMap<[u32; 3], DVec3> = HashMap::new();
        let mut edges: HashMap<([u32; 3], [u32; 3]), DVec3> = HashMap::new();
        for id in r.clone() {
            let nf = face_normal(g, id);
            let p = g.triangle(id);
            let k = p.map(key);
            let d = p.map(|v| v.as_dvec3());
            for j in 0..3 {
                let w = angle(d[j], d[(j + 1) % 3], d[(j + 2) % 3]);
                *verts.entry(k[j]).or_default() += nf * w;
                *edges.entry(edge_key(k[j], k[(j + 1) % 3])).or_default() += nf;
            }
        }
        for id in r.clone() {
            let k = g.triangle(id).map(key);
            let base = id * NORMALS_PER_TRIANGLE;
            put(&mut out, base, face_normal(g, id));
            for j in 0..3 {
                put(&mut out, base + 1 + j, verts[&k[j]]);
                put(
                    &mut out,
                    base + 4 + j,
                    edges[&edge_key(k[j], k[(j + 1) % 3])],
                );
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::procedural;

    /// On an icosphere (closed, outward wound, vertices on the unit sphere) every vertex
    /// pseudo-normal lies close to its vertex's direction and every edge's to its midpoint's;
    /// a vertex shared by five or six faces gets the same vector from each of them.
    #[test]
    fn icosphere_pseudo_normals_point_outward() {
        let g = procedural::icosphere(2);
        let all = 0..g.triangle_count();
        let pn = pseudo_normals(&g, std::slice::from_ref(&all));
        for id in 0..g.triangle_count() {
            let t = g.triangle(id);
            let f = Vec3::from_slice(&pn[id * 7][..3]);
            assert!(f.dot(t[0].normalize()) > 0.9, "{id}: face {f}");
            for j in 0..3 {
                let v = Vec3::from_slice(&pn[id * 7 + 1 + j][..3]);
                assert!(v.dot(t[j].normalize()) > 0.999, "{id} {j}: vertex {v}");
                let e = Vec3::from_slice(&pn[id * 7 + 4 + j][..3]);
                let mid = (t[j] + t[(j + 1) % 3]).normalize();
                assert!(e.dot(mid) > 0.99, "{id} {j}: edge {e}");
            }
        }
    }
}
