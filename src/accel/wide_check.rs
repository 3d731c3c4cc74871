//! [`WideBvh::check`]: every invariant the unchecked wide walk (shaders/wide_walk.wgsl) relies
//! on, restated and tested. A [`WideBvh`] is only made by the collapse (src/accel/wide.rs), so
//! these hold by construction; the check proves it on built trees, and the unit tests below
//! corrupt one invariant at a time to show each is caught.
//!
//! Checked, walking from the root:
//! - the array is not empty; every inner child's index is inside it and above its parent's
//!   (so every walk terminates) and no node is reached twice or left unreached (a tree);
//! - every leaf's range lies inside the triangle list and holds at most [`MAX_LEAF_LIMIT`]
//!   triangles (the walk's budget bound); a kind byte is a count, inner or empty;
//! - the deepest leaf is at most [`MAX_STACK`] wide edges down (the walk's stack holds three
//!   entries a level) and the stored depth is that depth;
//! - every child's dequantized box contains the vertices of every triangle below it (so the
//!   box test only skips what the binary walk would).

use glam::Vec3;

use super::bvh::MAX_STACK;
use super::config::MAX_LEAF_LIMIT;
use super::validate::CheckedBvh;
use super::wide::{wide_box, wide_child, WideBvh, WideChild, WIDE, WIDE_EMPTY, WIDE_INNER};

/// The first broken invariant of a wide BVH (see the [module](self)).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum WideError {
    #[error("the wide BVH has no nodes")]
    NoNodes,
    #[error("wide node {node}'s child {child} is outside the {nodes} nodes")]
    ChildOutOfRange {
        node: usize,
        child: u32,
        nodes: usize,
    },
    #[error("wide node {node}'s child {child} does not come after it")]
    ChildNotForward { node: usize, child: u32 },
    #[error("wide node {node} is reached twice")]
    ReachedTwice { node: usize },
    #[error("wide node {node} is never reached")]
    Unreached { node: usize },
    #[error("wide node {node} has a leaf {first}..+{count} past the {triangles} triangles")]
    LeafPastEnd {
        node: usize,
        first: u32,
        count: u32,
        triangles: usize,
    },
    #[error("wide node {node} has a leaf of {count} triangles (at most {MAX_LEAF_LIMIT})")]
    LeafTooBig { node: usize, count: u32 },
    #[error("wide node {node}'s child {slot} has kind byte {kind}")]
    BadKind { node: usize, slot: usize, kind: u32 },
    #[error("the wide BVH is {depth} levels deep (stored {stored}; at most {MAX_STACK})")]
    Depth { depth: u32, stored: u32 },
    #[error("wide node {node}'s child {slot} box does not contain its triangles")]
    BoxNotContained { node: usize, slot: usize },
}

impl WideBvh {
    /// Checks every invariant of the [module](self) against the BVH it was collapsed from.
    pub fn check(&self, checked: &CheckedBvh<'_>) -> Result<(), WideError> {
        let nodes = self.nodes();
        if nodes.is_empty() {
            return Err(WideError::NoNodes);
        }
        let mut walk = Walk {
            wide: self,
            checked,
            reached: vec![false; nodes.len()],
            depth: 0,
        };
        walk.node(0, 0)?;
        if let Some(node) = walk.reached.iter().position(|r| !r) {
            return Err(WideError::Unreached { node });
        }
        if walk.depth as usize > MAX_STACK || walk.depth != self.depth() {
            return Err(WideError::Depth {
                depth: walk.depth,
                stored: self.depth(),
            });
        }
        Ok(())
    }
}

/// The check's walk: what it has reached and the deepest leaf.
struct Walk<'a, 'b> {
    wide: &'a WideBvh,
    checked: &'a CheckedBvh<'b>,
    reached: Vec<bool>,
    depth: u32,
}

/// The exact bounds of nothing (an empty leaf): contained in every box.
const NOTHING: (Vec3, Vec3) = (Vec3::INFINITY, Vec3::NEG_INFINITY);

impl Walk<'_, '_> {
    /// Checks wide node `at` at depth `d` and below; returns the bounds of its vertices.
    fn node(&mut self, at: usize, d: u32) -> Result<(Vec3, Vec3), WideError> {
        let nodes = self.wide.nodes();
        if std::mem::replace(&mut self.reached[at], true) {
            return Err(WideError::ReachedTwice { node: at });
        }
        if d as usize > MAX_STACK {
            return Err(WideError::Depth {
                depth: d,
                stored: self.wide.depth(),
            });
        }
        let n = nodes[at];
        let mut all = NOTHING;
        for slot in 0..WIDE {
            let kind = (n.kinds >> (8 * slot)) & 0xFF;
            if kind > MAX_LEAF_LIMIT as u32 && kind != WIDE_INNER && kind != WIDE_EMPTY {
                return Err(WideError::BadKind {
                    node: at,
                    slot,
                    kind,
                });
            }
            let bounds = match wide_child(&n, slot) {
                None => continue,
                Some(WideChild::Inner(c)) => {
                    if c as usize >= nodes.len() {
                        return Err(WideError::ChildOutOfRange {
                            node: at,
                            child: c,
                            nodes: nodes.len(),
                        });
                    }
                    if c as usize <= at {
                        return Err(WideError::ChildNotForward { node: at, child: c });
                    }
                    self.node(c as usize, d + 1)?
                }
                Some(WideChild::Leaf { first, count }) => {
                    self.depth = self.depth.max(d + 1);
                    self.leaf(at, first, count)?
                }
            };
            let (lo, hi) = wide_box(&n, slot);
            if !(lo.cmple(bounds.0).all() && hi.cmpge(bounds.1).all()) {
                return Err(WideError::BoxNotContained { node: at, slot });
            }
            all = (all.0.min(bounds.0), all.1.max(bounds.1));
        }
        Ok(all)
    }

    /// Checks a leaf of wide node `node`; returns the bounds of its triangles' vertices.
    fn leaf(&self, node: usize, first: u32, count: u32) -> Result<(Vec3, Vec3), WideError> {
        let (bvh, g) = (self.checked.bvh(), self.checked.geometry());
        let triangles = bvh.triangles();
        if count as usize > MAX_LEAF_LIMIT {
            return Err(WideError::LeafTooBig { node, count });
        }
        let end = first as u64 + count as u64;
        if end > triangles.len() as u64 {
            return Err(WideError::LeafPastEnd {
                node,
                first,
                count,
                triangles: triangles.len(),
            });
        }
        let mut b = NOTHING;
        for t in &triangles[first as usize..end as usize] {
            for &i in t {
                let p = g.positions[i as usize];
                b = (b.0.min(p), b.1.max(p));
            }
        }
        Ok(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::{BuildConfig, Bvh};
    use crate::procedural;

    fn with_wide(f: impl Fn(&CheckedBvh<'_>, &mut WideBvh)) {
        let g = procedural::random_soup(500, 7, 1.0);
        let bvh = Bvh::build(&g, &BuildConfig::default()).unwrap();
        let checked = CheckedBvh::new(&bvh, &g).unwrap();
        let mut w = WideBvh::new(&checked).unwrap();
        assert_eq!(w.check(&checked), Ok(()));
        f(&checked, &mut w);
    }

    /// The first inner slot (node, slot) of `w`.
    fn inner_slot(w: &WideBvh) -> (usize, usize) {
        (w.nodes().iter().enumerate())
            .find_map(|(i, n)| {
                (0..WIDE)
                    .find(|&j| matches!(wide_child(n, j), Some(WideChild::Inner(_))))
                    .map(|j| (i, j))
            })
            .unwrap()
    }

    fn leaf_slot(w: &WideBvh) -> (usize, usize) {
        (w.nodes().iter().enumerate())
            .find_map(|(i, n)| {
                (0..WIDE)
                    .find(|&j| matches!(wide_child(n, j), Some(WideChild::Leaf { .. })))
                    .map(|j| (i, j))
            })
            .unwrap()
    }

    #[test]
    fn each_invariant_is_caught() {
        with_wide(|c, w| {
            let (i, j) = inner_slot(w);
            w.nodes_mut()[i].child[j] = w.nodes().len() as u32;
            assert!(matches!(w.check(c), Err(WideError::ChildOutOfRange { .. })));
        });
        with_wide(|c, w| {
            let (i, j) = inner_slot(w);
            w.nodes_mut()[i].child[j] = i as u32;
            assert!(matches!(w.check(c), Err(WideError::ChildNotForward { .. })));
        });
        with_wide(|c, w| {
            // Two slots naming one inner child: a DAG, not a tree.
            let (i, j) = inner_slot(w);
            let n = w.nodes()[i];
            let l = (0..WIDE)
                .find(|&l| l != j && matches!(wide_child(&n, l), Some(WideChild::Inner(_))))
                .expect("the soup's root has two inner children");
            w.nodes_mut()[i].child[l] = n.child[j];
            assert!(matches!(w.check(c), Err(WideError::ReachedTwice { .. })));
        });
        with_wide(|c, w| {
            let (i, j) = inner_slot(w);
            w.nodes_mut()[i].kinds |= WIDE_EMPTY << (8 * j);
            assert!(matches!(w.check(c), Err(WideError::Unreached { .. })));
        });
        with_wide(|c, w| {
            let (i, j) = leaf_slot(w);
            w.nodes_mut()[i].child[j] = c.bvh().triangle_count() as u32;
            assert!(matches!(w.check(c), Err(WideError::LeafPastEnd { .. })));
        });
        with_wide(|c, w| {
            let (i, j) = leaf_slot(w);
            let n = &mut w.nodes_mut()[i];
            n.kinds = (n.kinds & !(0xFF << (8 * j))) | (100 << (8 * j));
            assert!(matches!(w.check(c), Err(WideError::BadKind { .. })));
        });
        with_wide(|c, w| {
            let (i, j) = leaf_slot(w);
            // A plane pulled in by one step: the box no longer holds the leaf.
            let n = &mut w.nodes_mut()[i];
            let hi = (n.hi_x >> (8 * j)) & 0xFF;
            n.hi_x = (n.hi_x & !(0xFF << (8 * j))) | (hi.saturating_sub(3) << (8 * j));
            assert!(matches!(w.check(c), Err(WideError::BoxNotContained { .. })));
        });
        with_wide(|c, w| {
            let mut wrong = w.clone();
            wrong.set_depth_for_test(w.depth() + 1);
            assert!(matches!(wrong.check(c), Err(WideError::Depth { .. })));
        });
        with_wide(|c, w| {
            w.nodes_mut().clear();
            assert_eq!(w.check(c), Err(WideError::NoNodes));
        });
    }

    /// The collapse's output passes on shapes with flat, degenerate and empty parts.
    #[test]
    fn built_trees_pass() {
        let shapes = [
            procedural::icosphere(3),
            procedural::random_soup(3000, 3, 1e-3),
            procedural::uv_sphere(16, 8),
            procedural::last_one_visible(40),
            crate::scene::Geometry::new(vec![], vec![]),
        ];
        for g in &shapes {
            for leaf in [1, 4, 16] {
                let cfg = BuildConfig::default().with_max_leaf(leaf);
                let bvh = Bvh::build(g, &cfg).unwrap();
                let checked = CheckedBvh::new(&bvh, g).unwrap();
                let w = WideBvh::new(&checked).unwrap();
                assert_eq!(w.check(&checked), Ok(()));
                assert!(w.depth() <= bvh.depth().max(1));
            }
        }
    }

    /// Scaled by 2^k, the collapse gives the same planes and kinds, origins scaled by 2^k and
    /// every exponent moved by k: the same boxes, scaled exactly.
    #[test]
    fn quantization_is_scale_invariant() {
        let base = procedural::random_soup(2000, 9, 0.3);
        let nodes_at = |k: i32| {
            let s = 2f32.powi(k);
            let g = crate::scene::Geometry::new(
                base.positions.iter().map(|p| *p * s).collect(),
                base.triangles.clone(),
            );
            let bvh = Bvh::build(&g, &BuildConfig::default()).unwrap();
            let checked = CheckedBvh::new(&bvh, &g).unwrap();
            WideBvh::new(&checked).unwrap().nodes().to_vec()
        };
        let n0 = nodes_at(0);
        for k in [-40, -7, 1, 13, 40] {
            let nk = nodes_at(k);
            assert_eq!(nk.len(), n0.len());
            for (a, b) in n0.iter().zip(&nk) {
                assert_eq!(
                    (a.lo, a.hi_x, a.hi_yz, a.kinds, a.child),
                    (b.lo, b.hi_x, b.hi_yz, b.kinds, b.child)
                );
                for axis in 0..3 {
                    let e = |n: &crate::accel::WideNode| ((n.exps >> (8 * axis)) & 0xFF) as i32;
                    assert_eq!(e(b), e(a) + k, "k = {k}");
                    let o = |n: &crate::accel::WideNode| f32::from_bits(n.origin[axis]);
                    assert_eq!(o(b), o(a) * 2f32.powi(k));
                }
            }
        }
    }
}
