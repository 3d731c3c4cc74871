//! Binned SAH build.
//!
//! Top-down: at each node the triangles' centroids are binned along each axis, the split plane
//! with the lowest surface-area cost is taken, and the triangles are partitioned in place. The
//! rules that bound the result:
//!
//! - **Leaf size.** A node with more than `max_leaf` triangles is always split, even where SAH
//!   would rather stop (a leaf's triangles are tested one by one on the GPU). Where all the
//!   centroids coincide, no plane separates them, so the split is by index median.
//! - **Depth.** Let `h(n)` be the depth a median split reaches from `n` triangles
//!   (`h(n) = 0` for `n ≤ max_leaf`, else `1 + h(⌈n/2⌉)`). Every node keeps
//!   `depth + h(n) ≤ MAX_STACK`: an SAH split that would break it for a child is replaced by an
//!   object-median split, which keeps it by construction. The root satisfies it for any
//!   `n < 2^31`, so the build never fails for depth and never needs a second pass.
//! - **Exact boxes.** Boxes are min/max of the f32 vertices: exact, so no outward rounding is
//!   needed. Child boxes come from the same values, so a child's box lies inside its parent's.
//!
//! Parallelism (rayon): subtrees above [`PAR_SPLIT`] triangles are built with `rayon::join`,
//! and nodes above [`PAR_BIN`] triangles bin and bound in parallel chunks. Min/max and counts
//! are order-independent, so the result is the same with any number of threads.

use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;

use super::bvh::{Bvh, BvhNode, MAX_STACK};
use super::config::{BuildConfig, BuildStats, MAX_BINS, PAR_BIN, PAR_SPLIT};
use crate::error::{Error, Result};
use crate::scene::Geometry;

/// An axis-aligned box in f32; empty is `min = +∞, max = −∞`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Aabb {
    min: Vec3,
    max: Vec3,
}

impl Aabb {
    const EMPTY: Aabb = Aabb {
        min: Vec3::INFINITY,
        max: Vec3::NEG_INFINITY,
    };
    fn union(self, o: Aabb) -> Aabb {
        Aabb {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }
    fn grow(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }
    /// Half the surface area; 0 for an empty or flat-to-a-line box.
    fn half_area(&self) -> f32 {
        let e = (self.max - self.min).max(Vec3::ZERO);
        e.x * e.y + e.y * e.z + e.z * e.x
    }
}

/// A triangle during the build: its exact box, centroid and original id.
#[derive(Clone, Copy, Debug)]
struct PrimRef {
    bounds: Aabb,
    centroid: Vec3,
    id: u32,
}

#[derive(Clone, Copy)]
struct Bin {
    bounds: Aabb,
    count: u32,
}

const EMPTY_BIN: Bin = Bin {
    bounds: Aabb::EMPTY,
    count: 0,
};

/// Bins for all three axes of one node.
#[derive(Clone, Copy)]
struct Bins([[Bin; MAX_BINS]; 3]);

impl Bins {
    fn merge(mut self, o: &Bins, nb: usize) -> Bins {
        for (sa, oa) in self.0.iter_mut().zip(&o.0) {
            for (s, b) in sa[..nb].iter_mut().zip(&oa[..nb]) {
                s.bounds = s.bounds.union(b.bounds);
                s.count += b.count;
            }
        }
        self
    }
}

/// Maps centroids to bins along each axis. Axes with no centroid extent are not binned.
#[derive(Clone, Copy)]
struct Binner {
    cmin: Vec3,
    scale: Vec3,
    active: [bool; 3],
    nb: usize,
}

impl Binner {
    fn new(cb: &Aabb, nb: usize) -> Binner {
        let ext = cb.max - cb.min;
        let active = [ext.x > 0.0, ext.y > 0.0, ext.z > 0.0];
        // A tiny extent may give an infinite scale; `as usize` saturates (NaN → 0), and the
        // clamp keeps the index in range, so binning and partitioning still agree.
        let scale = Vec3::splat(nb as f32) / ext.max(Vec3::splat(f32::MIN_POSITIVE));
        Binner {
            cmin: cb.min,
            scale,
            active,
            nb,
        }
    }
    #[inline]
    fn index(&self, c: Vec3, axis: usize) -> usize {
        (((c[axis] - self.cmin[axis]) * self.scale[axis]) as usize).min(self.nb - 1)
    }
    fn bin(&self, prims: &[PrimRef]) -> Bins {
        let mut bins = Bins([[EMPTY_BIN; MAX_BINS]; 3]);
        for p in prims {
            for axis in 0..3 {
                if self.active[axis] {
                    let b = &mut bins.0[axis][self.index(p.centroid, axis)];
                    b.bounds = b.bounds.union(p.bounds);
                    b.count += 1;
                }
            }
        }
        bins
    }
}

/// A candidate SAH split: triangles whose centroid bin along `axis` is below `bin` go left.
/// The child boxes are unions of the bins' boxes, which are exact.
struct SahSplit {
    axis: usize,
    bin: usize,
    cost: f32,
    left_count: usize,
    left: Aabb,
    right: Aabb,
}

/// What to do with a node.
enum Decision {
    Leaf,
    Split { mid: usize, left: Aabb, right: Aabb },
}

struct Ctx {
    cfg: BuildConfig,
}

/// Counters gathered while building (summed over parallel subtrees).
#[derive(Clone, Copy, Default)]
struct Counts {
    depth: u32,
    depth_fallbacks: usize,
    index_median_splits: usize,
}

impl Counts {
    fn join(a: Counts, b: Counts) -> Counts {
        Counts {
            depth: a.depth.max(b.depth),
            depth_fallbacks: a.depth_fallbacks + b.depth_fallbacks,
            index_median_splits: a.index_median_splits + b.index_median_splits,
        }
    }
}

/// Depth a median split reaches from `n` triangles.
fn median_height(mut n: usize, max_leaf: usize) -> u32 {
    let mut h = 0;
    while n > max_leaf {
        n = n.div_ceil(2);
        h += 1;
    }
    h
}

fn bounds_of(prims: &[PrimRef], par: bool) -> (Aabb, Aabb) {
    let one = |ps: &[PrimRef]| {
        let mut b = Aabb::EMPTY;
        let mut c = Aabb::EMPTY;
        for p in ps {
            b = b.union(p.bounds);
            c.grow(p.centroid);
        }
        (b, c)
    };
    if par && prims.len() >= PAR_BIN {
        prims.par_chunks(PAR_BIN / 4).map(one).reduce(
            || (Aabb::EMPTY, Aabb::EMPTY),
            |a, b| (a.0.union(b.0), a.1.union(b.1)),
        )
    } else {
        one(prims)
    }
}

/// Hoare partition: elements for which `left` holds first; returns their count.
fn partition(s: &mut [PrimRef], left: impl Fn(&PrimRef) -> bool) -> usize {
    let (mut i, mut j) = (0, s.len());
    loop {
        while i < j && left(&s[i]) {
            i += 1;
        }
        while i < j && !left(&s[j - 1]) {
            j -= 1;
        }
        if i >= j {
            return i;
        }
        s.swap(i, j - 1);
        i += 1;
        j -= 1;
    }
}

impl Ctx {
    fn decide(
        &self,
        prims: &mut [PrimRef],
        bounds: &Aabb,
        depth: u32,
        counts: &mut Counts,
    ) -> Decision {
        let n = prims.len();
        let max_leaf = self.cfg.max_leaf;
        if n <= 1 {
            return Decision::Leaf;
        }
        let par = self.cfg.parallel;
        let (_, cb) = bounds_of(prims, par);
        // Past 2 bins per triangle, more bins add sweep cost and no candidate planes worth
        // having (measured: same SAH cost, ~15% faster builds).
        let binner = Binner::new(&cb, self.cfg.bins.min(2 * n));
        if !binner.active.iter().any(|&a| a) {
            if n <= max_leaf {
                return Decision::Leaf;
            }
            counts.index_median_splits += 1;
            return self.median_split(prims, None, par);
        }
        // Whether children of these sizes keep `depth + h(n) ≤ MAX_STACK`.
        let fits = |nl: usize, nr: usize| {
            depth as usize + 1 + median_height(nl.max(nr), max_leaf) as usize <= MAX_STACK
        };
        let must_split = n > max_leaf;
        let found = self.best_sah(prims, bounds, &binner, par);
        match found {
            Some(s) if fits(s.left_count, n - s.left_count) => {
                let leaf_cost = self.cfg.intersect_cost * n as f32 * bounds.half_area();
                if !must_split && s.cost >= leaf_cost {
                    return Decision::Leaf;
                }
                let mid = partition(prims, |p| binner.index(p.centroid, s.axis) < s.bin);
                debug_assert_eq!(mid, s.left_count);
                Decision::Split {
                    mid,
                    left: s.left,
                    right: s.right,
                }
            }
            _ if !must_split => Decision::Leaf,
            _ => {
                if found.is_some() {
                    counts.depth_fallbacks += 1;
                }
                let ext = cb.max - cb.min;
                let axis = if ext.x >= ext.y && ext.x >= ext.z {
                    0
                } else if ext.y >= ext.z {
                    1
                } else {
                    2
                };
                self.median_split(prims, Some(axis), par)
            }
        }
    }

    /// The cheapest SAH split, if any plane has triangles on both sides. Costs are left
    /// unnormalised (scaled by the parent's half area) so that a flat parent does not divide
    /// by zero.
    fn best_sah(
        &self,
        prims: &[PrimRef],
        bounds: &Aabb,
        binner: &Binner,
        par: bool,
    ) -> Option<SahSplit> {
        let nb = binner.nb;
        let bins = if par && prims.len() >= PAR_BIN {
            prims
                .par_chunks(PAR_BIN / 4)
                .map(|c| binner.bin(c))
                .reduce(|| Bins([[EMPTY_BIN; MAX_BINS]; 3]), |a, b| a.merge(&b, nb))
        } else {
            binner.bin(prims)
        };
        let (ct, ci) = (self.cfg.traversal_cost, self.cfg.intersect_cost);
        let parent_area = bounds.half_area();
        let mut best: Option<SahSplit> = None;
        for axis in 0..3 {
            if !binner.active[axis] {
                continue;
            }
            let bins = &bins.0[axis][..nb];
            // right[i]: box and count of bins i..nb, filled from the right.
            let mut right = [(Aabb::EMPTY, 0usize); MAX_BINS];
            let mut acc = (Aabb::EMPTY, 0usize);
            for i in (1..nb).rev() {
                acc = (acc.0.union(bins[i].bounds), acc.1 + bins[i].count as usize);
                right[i] = acc;
            }
            let mut left = (Aabb::EMPTY, 0usize);
            for bin in 1..nb {
                left = (
                    left.0.union(bins[bin - 1].bounds),
                    left.1 + bins[bin - 1].count as usize,
                );
                let (rb, rc) = right[bin];
                if left.1 == 0 || rc == 0 {
                    continue;
                }
                let cost = ct * parent_area
                    + ci * (left.0.half_area() * left.1 as f32 + rb.half_area() * rc as f32);
                if best.as_ref().is_none_or(|b| cost < b.cost) {
                    best = Some(SahSplit {
                        axis,
                        bin,
                        cost,
                        left_count: left.1,
                        left: left.0,
                        right: rb,
                    });
                }
            }
        }
        best
    }

    /// Splits at the object median along `axis`, or at the index median for `None`.
    fn median_split(&self, prims: &mut [PrimRef], axis: Option<usize>, par: bool) -> Decision {
        let mid = prims.len() / 2;
        if let Some(axis) = axis {
            prims.select_nth_unstable_by(mid, |a, b| {
                a.centroid[axis]
                    .total_cmp(&b.centroid[axis])
                    .then(a.id.cmp(&b.id))
            });
        }
        let (l, _) = bounds_of(&prims[..mid], par);
        let (r, _) = bounds_of(&prims[mid..], par);
        Decision::Split {
            mid,
            left: l,
            right: r,
        }
    }

    /// Builds a subtree into `out`, whose inner nodes' child indices are relative to the
    /// start of `out`. `first` is the subtree's offset in the global triangle order.
    fn build_seq(
        &self,
        prims: &mut [PrimRef],
        first: usize,
        depth: u32,
        bounds: Aabb,
        out: &mut Vec<BvhNode>,
    ) -> Counts {
        let mut counts = Counts {
            depth,
            ..Counts::default()
        };
        match self.decide(prims, &bounds, depth, &mut counts) {
            Decision::Leaf => {
                out.push(BvhNode::leaf(
                    bounds.min,
                    bounds.max,
                    first as u32,
                    prims.len() as u32,
                ));
                counts
            }
            Decision::Split { mid, left, right } => {
                let me = out.len();
                out.push(BvhNode::inner(bounds.min, bounds.max, 0));
                let (lp, rp) = prims.split_at_mut(mid);
                let cl = self.build_seq(lp, first, depth + 1, left, out);
                out[me].index = out.len() as u32;
                let cr = self.build_seq(rp, first + mid, depth + 1, right, out);
                Counts::join(counts, Counts::join(cl, cr))
            }
        }
    }

    /// Builds a subtree, forking large ones; the pieces are stitched by [`Part::emit`].
    fn build_part(
        &self,
        prims: &mut [PrimRef],
        first: usize,
        depth: u32,
        bounds: Aabb,
    ) -> (Part, Counts) {
        if !(self.cfg.parallel && prims.len() >= PAR_SPLIT) {
            let mut out = Vec::with_capacity(2 * prims.len().div_ceil(self.cfg.max_leaf));
            let counts = self.build_seq(prims, first, depth, bounds, &mut out);
            return (Part::Chunk(out), counts);
        }
        let mut counts = Counts {
            depth,
            ..Counts::default()
        };
        match self.decide(prims, &bounds, depth, &mut counts) {
            Decision::Leaf => {
                let leaf = BvhNode::leaf(bounds.min, bounds.max, first as u32, prims.len() as u32);
                (Part::Chunk(vec![leaf]), counts)
            }
            Decision::Split { mid, left, right } => {
                let (lp, rp) = prims.split_at_mut(mid);
                let ((pl, cl), (pr, cr)) = rayon::join(
                    || self.build_part(lp, first, depth + 1, left),
                    || self.build_part(rp, first + mid, depth + 1, right),
                );
                let part = Part::Split {
                    bounds,
                    left: Box::new(pl),
                    right: Box::new(pr),
                };
                (part, Counts::join(counts, Counts::join(cl, cr)))
            }
        }
    }
}

/// A subtree built in pieces: chunks built sequentially, joined by inner nodes built in
/// parallel. Stitching copies each chunk once.
enum Part {
    Chunk(Vec<BvhNode>),
    Split {
        bounds: Aabb,
        left: Box<Part>,
        right: Box<Part>,
    },
}

impl Part {
    fn emit(self, out: &mut Vec<BvhNode>) {
        match self {
            Part::Chunk(nodes) => {
                if out.is_empty() {
                    *out = nodes;
                    return;
                }
                let base = out.len() as u32;
                out.extend(nodes.into_iter().map(|mut n| {
                    if !n.is_leaf() {
                        n.index += base;
                    }
                    n
                }));
            }
            Part::Split {
                bounds,
                left,
                right,
            } => {
                let me = out.len();
                out.push(BvhNode::inner(bounds.min, bounds.max, 0));
                left.emit(out);
                out[me].index = out.len() as u32;
                right.emit(out);
            }
        }
    }
}

/// The tree's SAH cost relative to the root: Σ inner areas · C_t + Σ leaf areas · n · C_i,
/// over the root's area (1 for a degenerate root).
fn sah_cost(nodes: &[BvhNode], cfg: &BuildConfig) -> f64 {
    let area = |n: &BvhNode| {
        let e = (n.max() - n.min()).max(Vec3::ZERO).as_dvec3();
        e.x * e.y + e.y * e.z + e.z * e.x
    };
    let root = area(&nodes[0]);
    let total: f64 = nodes
        .iter()
        .map(|n| {
            if n.is_leaf() {
                area(n) * n.count as f64 * cfg.intersect_cost as f64
            } else {
                area(n) * cfg.traversal_cost as f64
            }
        })
        .sum();
    if root > 0.0 {
        total / root
    } else {
        total
    }
}

/// A tree over boxes: nodes (leaves index `order`), `order[k]` = the box at leaf position k,
/// the largest coordinate magnitude, and the statistics (no build time).
pub(crate) struct BuiltBoxes {
    pub nodes: Vec<BvhNode>,
    pub order: Vec<u32>,
    pub scale: f32,
    pub stats: BuildStats,
}

/// The binned-SAH build over `n` boxes given by `bounds(i)` = (min, max): what [`build`] does
/// for triangles, and the two-level top does for instances (`max_leaf` 1: one per leaf).
pub(crate) fn build_boxes(
    n: usize,
    bounds: impl Fn(usize) -> (Vec3, Vec3) + Sync,
    cfg: &BuildConfig,
) -> BuiltBoxes {
    let par = cfg.parallel;
    let prim = |id: usize| {
        let (min, max) = bounds(id);
        let bounds = Aabb { min, max };
        PrimRef {
            bounds,
            centroid: (bounds.min + bounds.max) * 0.5,
            id: id as u32,
        }
    };
    let mut prims: Vec<PrimRef> = if par {
        (0..n).into_par_iter().map(prim).collect()
    } else {
        (0..n).map(prim).collect()
    };
    let ctx = Ctx { cfg: *cfg };
    let mut nodes = Vec::new();
    let mut counts = Counts::default();
    let mut scale = 0.0f32;
    if n == 0 {
        // A leaf with nothing: the traversal handles it like any other.
        nodes.push(BvhNode::leaf(Vec3::ZERO, Vec3::ZERO, 0, 0));
    } else {
        let (root, _) = bounds_of(&prims, par);
        scale = root.min.abs().max(root.max.abs()).max_element();
        let (part, c) = ctx.build_part(&mut prims, 0, 0, root);
        counts = c;
        part.emit(&mut nodes);
    }
    let stats = BuildStats {
        build_time: Default::default(),
        node_count: nodes.len(),
        leaf_count: nodes.iter().filter(|n| n.is_leaf()).count(),
        depth: counts.depth,
        depth_fallbacks: counts.depth_fallbacks,
        index_median_splits: counts.index_median_splits,
        sah_cost: sah_cost(&nodes, cfg),
    };
    BuiltBoxes {
        nodes,
        order: prims.iter().map(|p| p.id).collect(),
        scale,
        stats,
    }
}

pub(super) fn build(geom: &Geometry, cfg: &BuildConfig) -> Result<Bvh> {
    cfg.validate()?;
    let n = geom.triangles.len();
    if n > i32::MAX as usize {
        return Err(Error::InvalidArgument(format!(
            "BVH: {n} triangles, above the limit of {}",
            i32::MAX
        )));
    }
    let nv = geom.positions.len();
    if let Some((id, t)) = geom
        .triangles
        .iter()
        .enumerate()
        .find(|(_, t)| t.iter().any(|&i| i as usize >= nv))
    {
        return Err(Error::InvalidArgument(format!(
            "BVH: triangle {id} has index {t:?}, but there are {nv} positions"
        )));
    }
    let start = Instant::now();
    let boxes = |id: usize| {
        let [a, b, c] = geom.triangle(id);
        (a.min(b).min(c), a.max(b).max(c))
    };
    let built = build_boxes(n, boxes, cfg);
    let triangles = (built.order.iter())
        .map(|&id| geom.triangles[id as usize])
        .collect();
    let mut stats = built.stats;
    stats.build_time = start.elapsed();
    let (nodes, original_ids, scene_scale) = (built.nodes, built.order, built.scale);
    debug_assert!(stats.depth as usize <= MAX_STACK);
    Ok(Bvh {
        nodes,
        triangles,
        original_ids,
        scene_scale,
        stats,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_height_matches_definition() {
        assert_eq!(median_height(0, 4), 0);
        assert_eq!(median_height(4, 4), 0);
        assert_eq!(median_height(5, 4), 1);
        assert_eq!(median_height(8, 4), 1);
        assert_eq!(median_height(9, 4), 2);
        assert_eq!(median_height(1 << 20, 1), 20);
        // The root invariant holds for every allowed size and leaf size.
        assert!(median_height(i32::MAX as usize, 1) as usize <= MAX_STACK);
    }

    #[test]
    fn partition_puts_left_first() {
        let p = |id: u32| PrimRef {
            bounds: Aabb::EMPTY,
            centroid: Vec3::ZERO,
            id,
        };
        let mut v: Vec<PrimRef> = (0..10).map(p).collect();
        let mid = partition(&mut v, |p| p.id % 3 == 0);
        assert_eq!(mid, 4);
        assert!(v[..mid].iter().all(|p| p.id % 3 == 0));
        assert!(v[mid..].iter().all(|p| p.id % 3 != 0));
        let mut empty: Vec<PrimRef> = vec![];
        assert_eq!(partition(&mut empty, |_| true), 0);
    }
}
