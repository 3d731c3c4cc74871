//! The BVH validator, and [`CheckedBvh`]: a [`Bvh`] proven to fit one [`Geometry`].
//!
//! Why it exists: the traversal shaders are created trusted (no bounds checks, no loop
//! guards), and their loops are bounded by node data (leaf ranges, the stack depth, child
//! indices), not by uniform counts. So what the GPU reads is only in bounds if the tree is.
//! [`Bvh::build`] makes such trees; a `Bvh` built on *another* geometry, or assembled with
//! [`Bvh::from_parts`], need not be one. The upload therefore takes a [`CheckedBvh`], which only
//! [`CheckedBvh::new`] makes, after checking every index against this geometry and walking the
//! whole tree.
//!
//! What is checked, in order (the first failure is returned as a [`BvhError`]):
//! - the node list is not empty, and the reordered triangles and the id map have one entry per
//!   triangle of the geometry;
//! - every vertex index of the reordered triangles is below the geometry's vertex count;
//! - the id map is a permutation of `0..n`, and reordered triangle `k` is the geometry's
//!   triangle `original_ids[k]` (so the method data and the mirrored flags line up);
//! - the tree, walked from the root: every child index is inside the node list and points
//!   forward (so any walk terminates), no node is reached twice, the nodes are in the
//!   depth-first order of the layout (first child next, every node reached), every leaf range
//!   lies inside the triangle list, each child's box lies inside its parent's and each leaf's
//!   triangles inside its box (the traversal prunes by box);
//! - the depth is recomputed by that walk (the stored one is not trusted): it must equal the
//!   stored depth and be at most [`MAX_STACK`], the shader's stack;
//! - the scene scale (which widens the box test) is finite and covers every vertex used.

use glam::Vec3;

use super::bvh::{Bvh, BvhNode, MAX_STACK};
pub use crate::error::BvhError;
use crate::scene::Geometry;

/// A [`Bvh`] checked against the [`Geometry`] it is borrowed with. The borrow keeps both
/// unchanged for as long as the proof is held, so an upload taking a `CheckedBvh` needs no checks
/// of its own.
#[derive(Clone, Copy, Debug)]
pub struct CheckedBvh<'a> {
    bvh: &'a Bvh,
    geometry: &'a Geometry,
}

impl<'a> CheckedBvh<'a> {
    /// Checks `bvh` against `geometry` (every rule of the [module](self)).
    pub fn new(bvh: &'a Bvh, geometry: &'a Geometry) -> Result<CheckedBvh<'a>, BvhError> {
        check_triangles(bvh, geometry)?;
        let used = check_tree(bvh, geometry)?;
        let scale = bvh.scene_scale();
        if !(scale.is_finite() && scale >= used) {
            return Err(BvhError::SceneScale {
                stored: scale,
                needed: used,
            });
        }
        Ok(CheckedBvh { bvh, geometry })
    }
    pub fn bvh(&self) -> &'a Bvh {
        self.bvh
    }
    pub fn geometry(&self) -> &'a Geometry {
        self.geometry
    }
}

/// Lengths, vertex indices, the id permutation and triangle identity.
fn check_triangles(bvh: &Bvh, g: &Geometry) -> Result<(), BvhError> {
    let (tris, ids) = (bvh.triangles(), bvh.original_ids());
    let n = g.triangles.len();
    if tris.len() != n || ids.len() != n {
        return Err(BvhError::TriangleCount {
            triangles: tris.len(),
            ids: ids.len(),
            geometry: n,
        });
    }
    let nv = g.positions.len();
    for (at, t) in tris.iter().enumerate() {
        if let Some(&index) = t.iter().find(|&&i| i as usize >= nv) {
            return Err(BvhError::VertexOutOfRange {
                at,
                index,
                vertices: nv,
            });
        }
    }
    let mut seen = vec![false; n];
    for (at, &id) in ids.iter().enumerate() {
        match seen.get_mut(id as usize) {
            Some(s) if !*s => *s = true,
            _ => return Err(BvhError::BadId { at, id }),
        }
    }
    // After the whole permutation: a repeated id is named as such, not as a wrong triangle.
    for (at, (&id, t)) in ids.iter().zip(tris).enumerate() {
        if *t != g.triangles[id as usize] {
            return Err(BvhError::OtherTriangle { at, id });
        }
    }
    Ok(())
}

fn inside(inner: (Vec3, Vec3), outer: &BvhNode) -> bool {
    inner.0.cmpge(outer.min()).all() && inner.1.cmple(outer.max()).all()
}

/// Walks the tree depth first, checking the layout, ranges and boxes; returns the largest
/// coordinate magnitude of the vertices the leaves use.
fn check_tree(bvh: &Bvh, g: &Geometry) -> Result<f32, BvhError> {
    let nodes = bvh.nodes();
    let nn = nodes.len();
    if nn == 0 {
        return Err(BvhError::NoNodes);
    }
    let nt = bvh.triangles().len();
    let mut reached = vec![false; nn];
    let mut expected = 0usize;
    let mut depth = 0usize;
    let mut used = 0f32;
    // (node, its depth, its parent): the second child is pushed under the first, so nodes pop in
    // depth-first order. At most one entry per level plus one is pending, and levels are
    // checked against MAX_STACK as they are reached, so the stack stays small.
    let mut stack = vec![(0usize, 0usize, None::<usize>)];
    while let Some((node, d, parent)) = stack.pop() {
        if reached[node] {
            return Err(BvhError::ReachedTwice { node });
        }
        reached[node] = true;
        if node != expected {
            return Err(BvhError::NotDepthFirst { node, expected });
        }
        expected += 1;
        depth = depth.max(d);
        if depth > MAX_STACK {
            return Err(BvhError::TooDeep {
                depth,
                max: MAX_STACK,
            });
        }
        let n = &nodes[node];
        if let Some(p) = parent {
            if !inside((n.min(), n.max()), &nodes[p]) {
                return Err(BvhError::BoxNotContained { node: p });
            }
        }
        if n.is_leaf() {
            let (first, count) = (n.index, n.count);
            let end = first as u64 + count as u64;
            if end > nt as u64 {
                return Err(BvhError::LeafPastEnd {
                    node,
                    first,
                    count,
                    triangles: nt,
                });
            }
            for t in &bvh.triangles()[first as usize..end as usize] {
                for &i in t {
                    let p = g.positions[i as usize];
                    if !inside((p, p), n) {
                        return Err(BvhError::BoxNotContained { node });
                    }
                    used = used.max(p.abs().max_element());
                }
            }
            continue;
        }
        let second = n.index;
        for child in [node as u64 + 1, second as u64] {
            if child >= nn as u64 {
                return Err(BvhError::ChildOutOfRange {
                    node,
                    child: child as u32,
                    nodes: nn,
                });
            }
        }
        if second as usize <= node + 1 {
            return Err(BvhError::ChildNotForward {
                node,
                child: second,
            });
        }
        stack.push((second as usize, d + 1, Some(node)));
        stack.push((node + 1, d + 1, Some(node)));
    }
    if let Some(node) = reached.iter().position(|r| !r) {
        return Err(BvhError::Unreached { node });
    }
    if bvh.depth() as usize != depth {
        return Err(BvhError::WrongDepth {
            stored: bvh.depth(),
            actual: depth,
        });
    }
    Ok(used)
}
