//! Deterministic generated meshes for tests and benchmarks.

use std::collections::HashMap;

use glam::Vec3;

use crate::scene::Geometry;

/// SplitMix64: a tiny, well-mixed deterministic generator (no dependency, stable across
/// platforms and versions, which golden data needs).
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1), 24 bits.
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// A UV sphere of radius 1 with `segments` around and `rings` from pole to pole:
/// `2 · segments · (rings − 1)` triangles, sharing vertices.
pub fn uv_sphere(segments: u32, rings: u32) -> Geometry {
    let (segments, rings) = (segments.max(3), rings.max(2));
    let mut pos = vec![Vec3::Y];
    for r in 1..rings {
        let phi = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..segments {
            let th = std::f32::consts::TAU * s as f32 / segments as f32;
            pos.push(Vec3::new(
                phi.sin() * th.cos(),
                phi.cos(),
                -phi.sin() * th.sin(),
            ));
        }
    }
    pos.push(-Vec3::Y);
    let ring = |r: u32, s: u32| 1 + (r - 1) * segments + s % segments;
    let south = pos.len() as u32 - 1;
    let mut tris = Vec::new();
    for s in 0..segments {
        tris.push([0, ring(1, s), ring(1, s + 1)]);
        tris.push([south, ring(rings - 1, s + 1), ring(rings - 1, s)]);
    }
    for r in 1..rings - 1 {
        for s in 0..segments {
            let (a, b, c, d) = (
                ring(r, s),
                ring(r, s + 1),
                ring(r + 1, s),
                ring(r + 1, s + 1),
            );
            tris.push([a, c, b]);
            tris.push([b, c, d]);
        }
    }
    Geometry::new(pos, tris)
}

/// A UV sphere with about `n` triangles (segments = 2 × rings).
pub fn uv_sphere_about(n: usize) -> Geometry {
    // 2·s·(r−1) with s = 2r  ⇒  4r² − 4r ≈ n.
    let r = ((1.0 + (1.0 + n as f64).sqrt()) / 2.0).round().max(2.0) as u32;
    uv_sphere(2 * r, r)
}

/// `n` independent triangles with centres uniform in [−1, 1]³ and vertices within `size`
/// of their centre: the worst case for a BVH.
pub fn random_soup(n: usize, seed: u64, size: f32) -> Geometry {
    let mut rng = SplitMix64(seed);
    let mut pos = Vec::with_capacity(3 * n);
    let mut tris = Vec::with_capacity(n);
    for i in 0..n as u32 {
        let c = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
        for _ in 0..3 {
            let d = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5;
            pos.push(c + d * size);
        }
        tris.push([3 * i, 3 * i + 1, 3 * i + 2]);
    }
    Geometry::new(pos, tris)
}

/// A closed icosphere of radius 1: `20 · 4^subdiv` triangles, every edge shared by two.
pub fn icosphere(subdiv: u32) -> Geometry {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut pos: Vec<Vec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let mut tris: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdiv {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::with_capacity(tris.len() * 4);
        for [a, b, c] in tris {
            let mut m = |i: u32, j: u32| {
                *mid.entry((i.min(j), i.max(j))).or_insert_with(|| {
                    pos.push(((pos[i as usize] + pos[j as usize]) * 0.5).normalize());
                    pos.len() as u32 - 1
                })
            };
            let (ab, bc, ca) = (m(a, b), m(b, c), m(c, a));
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        tris = next;
    }
    Geometry::new(pos, tris)
}

/// `n` triangles of which only the last is in view of a camera near the z axis looking at the
/// origin (it is a unit-size triangle in the z = 0 plane around the origin); the others lie
/// far off along +x. A loop that stops before the last triangle (Mesa 22.3 lavapipe ends an
/// invocation after 65,535 iterations) returns misses on this scene.
pub fn last_one_visible(n: u32) -> Geometry {
    let n = n.max(1);
    let mut pos = Vec::with_capacity(3 * n as usize);
    let mut tris = Vec::with_capacity(n as usize);
    for i in 0..n - 1 {
        let x = 1000.0 + i as f32 * 0.01;
        pos.extend([
            Vec3::new(x, 0.0, 0.0),
            Vec3::new(x + 0.005, 0.0, 0.0),
            Vec3::new(x, 0.005, 0.0),
        ]);
        tris.push([3 * i, 3 * i + 1, 3 * i + 2]);
    }
    pos.extend([
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    ]);
    tris.push([3 * (n - 1), 3 * (n - 1) + 1, 3 * (n - 1) + 2]);
    Geometry::new(pos, tris)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts() {
        assert_eq!(uv_sphere(8, 4).triangle_count(), 2 * 8 * 3);
        assert_eq!(icosphere(2).triangle_count(), 320);
        assert_eq!(random_soup(10, 1, 0.1).triangle_count(), 10);
        let n = uv_sphere_about(10_000).triangle_count();
        assert!((9_000..11_000).contains(&n), "{n}");
    }

    #[test]
    fn icosphere_is_closed() {
        let g = icosphere(2);
        let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
        for t in &g.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *edges.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        assert!(edges.values().all(|&n| n == 2));
    }
}
