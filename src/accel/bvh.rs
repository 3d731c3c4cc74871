//! The flat BVH: the GPU node layout, what the BVH owns, and the CPU traversal that the WGSL
//! traversal mirrors.
//!
//! # Layout (the WGSL mirror must match)
//!
//! Nodes are stored depth first: an inner node's first child is the next node, its second child
//! is at [`BvhNode::index`]. Node 0 is the root. Each node is 32 bytes:
//!
//! | offset | field      | type       | inner node                | leaf                          |
//! |-------:|------------|------------|---------------------------|-------------------------------|
//! | 0      | `aabb_min` | `[f32; 3]` | box                       | box                           |
//! | 12     | `index`    | `u32`      | second child's node index | first triangle (reordered)    |
//! | 16     | `aabb_max` | `[f32; 3]` | box                       | box                           |
//! | 28     | `count`    | `u32`      | [`BvhNode::INNER`]        | triangle count (≤ max leaf)   |
//!
//! In WGSL that is `struct BvhNode { aabb_min: vec3<f32>, index: u32, aabb_max: vec3<f32>,
//! count: u32 }` (a `vec3<f32>` is 16-aligned and 12 bytes, so each `u32` packs behind it).
//!
//! Inner nodes are marked by `count == 0xFFFF_FFFF` rather than 0, so that the empty BVH is an
//! ordinary leaf with no triangles: the traversal needs no special case, and the node buffer is
//! never empty (wgpu refuses zero-sized bindings).
//!
//! Triangles are reordered so each leaf's are contiguous: leaf triangles are
//! `triangles[index .. index + count]` (vertex index triples into the geometry's unchanged
//! positions), and `original_ids[k]` is the id that reordered triangle `k` had in
//! [`Geometry::triangles`](crate::scene::Geometry::triangles): the id to report.

use std::mem::size_of;

use glam::Vec3;

use super::config::{BuildConfig, BuildStats};
use super::ray_box::{overlaps, RayBox};
use super::{in_range, Hit, TriangleTest};
use crate::error::{Error, Result};
use crate::scene::Geometry;

pub use crate::layout::BvhNode;

/// Entries in the traversal stack (mirrored as a WGSL `const`). The build guarantees
/// `depth ≤ MAX_STACK`, which bounds the stack: at most one pending far child per ancestor.
pub const MAX_STACK: usize = 32;

/// Work done by one traversal, for statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TraversalStats {
    /// Nodes entered (inner and leaf).
    pub nodes_visited: u64,
    /// Ray/box slab tests.
    pub boxes_tested: u64,
    /// Ray/triangle tests.
    pub triangles_tested: u64,
}

impl std::ops::AddAssign for TraversalStats {
    fn add_assign(&mut self, o: Self) {
        self.nodes_visited += o.nodes_visited;
        self.boxes_tested += o.boxes_tested;
        self.triangles_tested += o.triangles_tested;
    }
}

/// A BVH over one [`Geometry`]. It owns the nodes, the reordered index triples and the map
/// back to original ids; the positions stay in the geometry (shared with the brute-force path).
#[derive(Clone, Debug)]
pub struct Bvh {
    pub(super) nodes: Vec<BvhNode>,
    pub(super) triangles: Vec<[u32; 3]>,
    pub(super) original_ids: Vec<u32>,
    pub(super) scene_scale: f32,
    pub(super) stats: BuildStats,
}

/// A BVH's raw arrays, as [`Bvh::from_parts`] takes them and [`Bvh::into_parts`] gives them
/// back (to store a tree and load it again, or to test the validator). Nothing here is
/// trusted: the GPU upload checks a `Bvh` made from parts like any other
/// ([`CheckedBvh`](super::CheckedBvh)).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BvhParts {
    /// Nodes, root first, in the depth-first layout of the [module](self).
    pub nodes: Vec<BvhNode>,
    /// Index triples in leaf order.
    pub triangles: Vec<[u32; 3]>,
    /// Reordered position → original triangle id.
    pub original_ids: Vec<u32>,
    /// Largest coordinate magnitude of the geometry.
    pub scene_scale: f32,
    /// Longest root-to-leaf path in edges, as claimed (the validator recomputes it).
    pub depth: u32,
}

impl Bvh {
    /// Builds a binned-SAH BVH over `geom` (see [`BuildConfig`]). Fails on a configuration out
    /// of range, an index outside `geom.positions`, or more than 2^31 − 1 triangles.
    pub fn build(geom: &Geometry, config: &BuildConfig) -> Result<Bvh> {
        super::build::build(geom, config)
    }

    /// A BVH from raw arrays, unchecked: [`CheckedBvh::new`](super::CheckedBvh::new) checks it
    /// against a geometry, and the GPU upload takes only a checked one. Its CPU traversal
    /// ([`Bvh::intersect`]) may panic on a malformed tree; check it first. Build statistics
    /// other than the depth and the counts are zero.
    pub fn from_parts(parts: BvhParts) -> Bvh {
        let stats = BuildStats {
            node_count: parts.nodes.len(),
            leaf_count: parts.nodes.iter().filter(|n| n.is_leaf()).count(),
            depth: parts.depth,
            ..BuildStats::default()
        };
        Bvh {
            nodes: parts.nodes,
            triangles: parts.triangles,
            original_ids: parts.original_ids,
            scene_scale: parts.scene_scale,
            stats,
        }
    }

    /// The raw arrays (see [`Bvh::from_parts`]).
    pub fn into_parts(self) -> BvhParts {
        BvhParts {
            depth: self.stats.depth,
            nodes: self.nodes,
            triangles: self.triangles,
            original_ids: self.original_ids,
            scene_scale: self.scene_scale,
        }
    }

    /// The nodes, root first; never empty. Upload with `bytemuck::cast_slice(bvh.nodes())`.
    pub fn nodes(&self) -> &[BvhNode] {
        &self.nodes
    }
    /// Index triples in leaf order (into the geometry's positions).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }
    /// Reordered position → original triangle id.
    pub fn original_ids(&self) -> &[u32] {
        &self.original_ids
    }
    /// Largest coordinate magnitude of the geometry: the `scene_scale` of [`RayBox::new`]
    /// (pass it to the shader as a uniform).
    pub fn scene_scale(&self) -> f32 {
        self.scene_scale
    }
    /// Longest root-to-leaf path, in edges (a lone root has depth 0). At most [`MAX_STACK`].
    pub fn depth(&self) -> u32 {
        self.stats.depth
    }
    pub fn stats(&self) -> &BuildStats {
        &self.stats
    }
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Bytes the BVH adds on the GPU: nodes, reordered index triples and the id map (the
    /// positions are not counted: the brute-force path needs them too).
    pub fn gpu_bytes(&self) -> usize {
        size_of::<BvhNode>() * self.nodes.len()
            + size_of::<[u32; 3]>() * self.triangles.len()
            + size_of::<u32>() * self.original_ids.len()
    }
    /// [`Bvh::gpu_bytes`] per triangle (0 for an empty BVH).
    pub fn bytes_per_triangle(&self) -> f64 {
        if self.triangles.is_empty() {
            0.0
        } else {
            self.gpu_bytes() as f64 / self.triangles.len() as f64
        }
    }

    /// Per-triangle data (by original id, such as `Geometry::mirrored`) in the BVH's order.
    /// Fails with [`Error::InvalidArgument`] unless `per_triangle` has one entry per triangle
    /// (a hand-built `Geometry` may have a short `mirrored`; see [`Geometry::is_mirrored`]).
    pub fn reorder<T: Clone>(&self, per_triangle: &[T]) -> Result<Vec<T>> {
        if per_triangle.len() != self.original_ids.len() {
            return Err(Error::InvalidArgument(format!(
                "per-triangle data has {} entries, but the BVH has {} triangles",
                per_triangle.len(),
                self.original_ids.len()
            )));
        }
        // `get`: a BVH from parts may hold an id out of range.
        self.original_ids
            .iter()
            .map(|&id| {
                per_triangle.get(id as usize).cloned().ok_or_else(|| {
                    Error::InvalidArgument(format!("the BVH's id map holds {id}, out of range"))
                })
            })
            .collect()
    }

    /// The nearest hit with `t_min < t < t_max`, ties to the lower original id: bit-for-bit
    /// what [`brute_force`](super::brute_force) returns for the same `test`.
    pub fn intersect(
        &self,
        positions: &[Vec3],
        origin: Vec3,
        dir: Vec3,
        t_min: f32,
        t_max: f32,
        test: impl TriangleTest,
    ) -> Option<Hit> {
        let mut stats = TraversalStats::default();
        self.intersect_counted(positions, origin, dir, t_min, t_max, test, &mut stats)
    }

    /// [`Bvh::intersect`], adding the work done to `stats`.
    ///
    /// This is the WGSL traversal: a fixed stack of (node, entry distance); at an inner node
    /// both children's boxes are tested, the nearer is entered and the farther pushed; a popped
    /// node is skipped when its entry distance is already beyond the best hit.
    #[allow(clippy::too_many_arguments)]
    pub fn intersect_counted(
        &self,
        positions: &[Vec3],
        origin: Vec3,
        dir: Vec3,
        t_min: f32,
        t_max: f32,
        test: impl TriangleTest,
        stats: &mut TraversalStats,
    ) -> Option<Hit> {
        let ray = RayBox::new(origin, dir, self.scene_scale);
        let nodes = &self.nodes[..];
        let mut best: Option<Hit> = None;
        let mut t_best = t_max;

        stats.boxes_tested += 1;
        let (tn, tf) = ray.node_interval(&nodes[0]);
        if !overlaps(tn, tf, t_min, t_best) {
            return None;
        }
        let mut stack = [(0u32, 0f32); MAX_STACK];
        let mut sp = 0usize;
        let mut node = 0usize;
        loop {
            stats.nodes_visited += 1;
            let n = &nodes[node];
            if n.is_leaf() {
                let leaf = n.index as usize..(n.index + n.count) as usize;
                let ray = LeafRay {
                    positions,
                    origin,
                    dir,
                    t_min,
                    t_max,
                };
                if let Some(h) = self.test_leaf(&ray, leaf, &test, best, stats) {
                    best = Some(h);
                    t_best = h.t;
                }
            } else {
                let (a, b) = (node + 1, n.index as usize);
                let (an, af) = ray.node_interval(&nodes[a]);
                let (bn, bf) = ray.node_interval(&nodes[b]);
                stats.boxes_tested += 2;
                let hit_a = overlaps(an, af, t_min, t_best);
                let hit_b = overlaps(bn, bf, t_min, t_best);
                if hit_a && hit_b {
                    let (near, far, far_t) = if bn < an { (b, a, an) } else { (a, b, bn) };
                    stack[sp] = (far as u32, far_t);
                    sp += 1;
                    node = near;
                    continue;
                } else if hit_a {
                    node = a;
                    continue;
                } else if hit_b {
                    node = b;
                    continue;
                }
            }
            // Pop the next pending node that can still hold an accepted hit; `<=` keeps ties.
            loop {
                if sp == 0 {
                    return best;
                }
                sp -= 1;
                let (next, entry) = stack[sp];
                if entry <= t_best {
                    node = next as usize;
                    break;
                }
            }
        }
    }
}

/// One ray of a CPU walk with its accepted range, as a leaf test takes it.
pub(super) struct LeafRay<'a> {
    pub positions: &'a [Vec3],
    pub origin: Vec3,
    pub dir: Vec3,
    pub t_min: f32,
    pub t_max: f32,
}

impl Bvh {
    /// Reordered triangles `leaf` against `ray`: the new nearest hit where one beats `best`
    /// (the range is the ray's; `beats` orders against the best so far, so that ties are
    /// decided by the original id), else `None`. Shared by the binary and the wide CPU walks.
    pub(super) fn test_leaf(
        &self,
        ray: &LeafRay<'_>,
        leaf: std::ops::Range<usize>,
        test: &impl TriangleTest,
        mut best: Option<Hit>,
        stats: &mut TraversalStats,
    ) -> Option<Hit> {
        let mut found = None;
        for k in leaf {
            stats.triangles_tested += 1;
            let tri = self.triangles[k].map(|i| ray.positions[i as usize]);
            if let Some((t, u, v)) = test(&tri, ray.origin, ray.dir) {
                let id = self.original_ids[k];
                if in_range(t, ray.t_min, ray.t_max) && Hit::beats(t, id, best.as_ref()) {
                    best = Some(Hit { t, u, v, id });
                    found = best;
                }
            }
        }
        found
    }
}
