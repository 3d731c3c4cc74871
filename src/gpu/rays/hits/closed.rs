//! Whether a scene is closed, decided exactly on the host, for [`super::occupancy`]: crossing
//! parity gives inside/outside only for closed surfaces.
//!
//! A mesh is closed when every edge is shared by exactly two of its triangles, oppositely
//! oriented: each directed edge (a, b) occurs once and (b, a) once. Vertices are compared by
//! value (their exact f32 bits, -0 as +0), so a mesh whose vertices are split for normals or
//! texture seams is still closed where its positions meet. A triangle with two equal corners
//! makes a mesh not closed (its zero-length edge has no partner). Instances of closed meshes
//! are closed (a transform, mirrored or not, keeps every edge's two triangles), so a scene is
//! closed when every mesh it draws is.

use std::collections::{BTreeSet, HashMap};

use glam::Vec3;

use crate::scene::{Geometry, Scene};

/// Whether every mesh that `scene` draws is closed (see the module docs); false for a scene
/// that draws nothing.
pub fn scene_is_closed(scene: &Scene) -> bool {
    let drawn: BTreeSet<usize> = scene.instances().iter().map(|i| i.mesh).collect();
    let meshes = scene.meshes();
    !drawn.is_empty()
        && drawn
            .iter()
            .all(|&m| is_closed(&meshes[m].positions, &meshes[m].triangles))
}

/// Whether the triangles of `geometry` form closed surfaces (its edges taken together: two
/// closed meshes that share an edge's exact positions count as not closed, which sends
/// occupancy to the vote, never to a wrong parity).
pub fn geometry_is_closed(geometry: &Geometry) -> bool {
    is_closed(&geometry.positions, &geometry.triangles)
}

/// A vertex by value: its coordinates' bits, with -0 as +0.
fn key(p: Vec3) -> [u32; 3] {
    [p.x, p.y, p.z].map(|c| (c + 0.0).to_bits())
}

fn is_closed(positions: &[Vec3], triangles: &[[u32; 3]]) -> bool {
    if triangles.is_empty() {
        return false;
    }
    let mut half: HashMap<([u32; 3], [u32; 3]), u32> = HashMap::with_capacity(3 * triangles.len());
    for t in triangles {
        let p = t.map(|i| key(positions[i as usize]));
        for (a, b) in [(p[0], p[1]), (p[1], p[2]), (p[2], p[0])] {
            if a == b {
                return false;
            }
            *half.entry((a, b)).or_default() += 1;
        }
    }
    half.iter()
        .all(|(&(a, b), &n)| n == 1 && half.get(&(b, a)) == Some(&1))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> Geometry {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
        Geometry::new(p, vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    }

    #[test]
    fn a_tetrahedron_is_closed_and_loses_it_with_a_face_or_a_flip() {
        let g = tetra();
        assert!(geometry_is_closed(&g));
        let mut open = g.clone();
        open.triangles.pop();
        assert!(!geometry_is_closed(&open));
        let mut flipped = g.clone();
        flipped.triangles[0] = [0, 1, 2];
        assert!(!geometry_is_closed(&flipped));
        let mut doubled = g.clone();
        doubled.triangles.extend(g.triangles.clone());
        assert!(!geometry_is_closed(&doubled));
    }

    #[test]
    fn split_vertices_are_compared_by_value() {
        let mut g = tetra();
        // A copy of vertex 0 (as -0.0) used by one face: still closed.
        g.positions.push(Vec3::new(-0.0, 0.0, -0.0));
        g.triangles[3] = [1, 2, 3];
        g.triangles[2] = [4, 3, 2];
        assert!(geometry_is_closed(&g));
        let mut degenerate = tetra();
        degenerate.triangles.push([0, 0, 1]);
        assert!(!geometry_is_closed(&degenerate));
    }
}
