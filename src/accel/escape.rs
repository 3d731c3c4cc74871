//! Escape indices of the flat BVH: for every node, the node a fixed depth-first walk goes to
//! when that node's subtree is skipped or finished. They let the GPU's continuation kernel
//! (`shaders/bvh_resume.wgsl`) walk the tree without a stack, so that a ray's whole traversal
//! state is one node index, stored between dispatches (see `src/gpu/plan.rs`, the budget).
//!
//! In the layout of [`super::bvh`] an inner node `n`'s first child is `n + 1` and its second
//! is `n.index`; the walk enters the first child first. So the first child escapes to its
//! sibling, the second child to its parent's escape, and the root to [`ESCAPE_DONE`]. Nodes are
//! stored parent before child, so one forward pass fills every entry from its parent's.

use super::BvhNode;

/// The escape of the root, and of every last node of the walk: the walk is over. Mirrored as
/// `BVH_DONE` in `bvh_bindings.wgsl`.
pub const ESCAPE_DONE: u32 = u32::MAX;

/// One escape index per node (see the module docs). A child index that is out of range or
/// not after its parent (a tree no `build` makes, refused by the scene's validation before
/// upload) is left out rather than followed, so this never panics; its entry stays
/// [`ESCAPE_DONE`].
pub fn escapes(nodes: &[BvhNode]) -> Vec<u32> {
    let mut esc = vec![ESCAPE_DONE; nodes.len()];
    for (i, n) in nodes.iter().enumerate() {
        if n.count != BvhNode::INNER {
            continue;
        }
        let (a, b) = (i + 1, n.index as usize);
        if a < b && b < nodes.len() {
            esc[a] = b as u32;
            esc[b] = esc[i];
        }
    }
    esc
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::{BuildConfig, Bvh};
    use crate::scene::Geometry;
    use glam::Vec3;

    /// The order in which a stack walk that enters every node (first child first, second
    /// pushed) visits the nodes: what the escape walk must reproduce.
    fn stack_order(nodes: &[BvhNode]) -> Vec<u32> {
        let mut out = Vec::new();
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            out.push(n);
            let node = &nodes[n as usize];
            if node.count == BvhNode::INNER {
                stack.push(node.index);
                stack.push(n + 1);
            }
        }
        out
    }

    /// The escape walk that enters every node: inner nodes go to their first child, leaves to
    /// their escape.
    fn escape_order(nodes: &[BvhNode], esc: &[u32]) -> Vec<u32> {
        let mut out = Vec::new();
        let mut n = 0u32;
        while n != ESCAPE_DONE {
            out.push(n);
            n = if nodes[n as usize].count == BvhNode::INNER {
                n + 1
            } else {
                esc[n as usize]
            };
        }
        out
    }

    /// A skipped or finished subtree's escape is the first node after it: the subtree of `i`
    /// is the contiguous run `i .. subtree_end(i)` of the depth-first layout.
    fn skips_whole_subtrees(nodes: &[BvhNode], esc: &[u32]) {
        for (i, &e) in esc.iter().enumerate() {
            let end = subtree_end(nodes, i as u32);
            let want = if end as usize == nodes.len() {
                ESCAPE_DONE
            } else {
                end
            };
            assert_eq!(e, want, "node {i}");
        }
    }

    /// One past the last node of `i`'s subtree in the depth-first layout.
    fn subtree_end(nodes: &[BvhNode], i: u32) -> u32 {
        let n = &nodes[i as usize];
        if n.count == BvhNode::INNER {
            subtree_end(nodes, n.index)
        } else {
            i + 1
        }
    }

    fn grid(n: usize) -> Geometry {
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for k in 0..n {
            let x = (k % 17) as f32 * 1.5;
            let y = (k / 17) as f32 * 1.25;
            let z = (k * 7 % 5) as f32;
            let b = positions.len() as u32;
            positions.extend([
                Vec3::new(x, y, z),
                Vec3::new(x + 1.0, y, z),
                Vec3::new(x, y + 1.0, z + 0.5),
            ]);
            triangles.push([b, b + 1, b + 2]);
        }
        Geometry {
            mirrored: vec![false; triangles.len()],
            positions,
            triangles,
        }
    }

    #[test]
    fn escape_walk_visits_the_nodes_in_stack_order() {
        for (n, leaf) in [
            (0, 4),
            (1, 4),
            (2, 1),
            (5, 1),
            (100, 4),
            (1000, 2),
            (777, 7),
        ] {
            let cfg = BuildConfig {
                max_leaf: leaf,
                ..Default::default()
            };
            let bvh = Bvh::build(&grid(n), &cfg).unwrap();
            let nodes = bvh.nodes();
            let esc = escapes(nodes);
            assert_eq!(esc[0], ESCAPE_DONE, "{n}: the root escapes to the end");
            assert_eq!(
                escape_order(nodes, &esc),
                stack_order(nodes),
                "{n} triangles"
            );
            skips_whole_subtrees(nodes, &esc);
        }
    }

    #[test]
    fn a_malformed_child_is_not_followed() {
        let inner = BvhNode::inner(Vec3::ZERO, Vec3::ONE, 9);
        let leaf = BvhNode::leaf(Vec3::ZERO, Vec3::ONE, 0, 0);
        assert_eq!(escapes(&[inner, leaf]), [ESCAPE_DONE, ESCAPE_DONE]);
    }
}
