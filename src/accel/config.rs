//! How a BVH is built ([`BuildConfig`]) and what the build reports ([`BuildStats`]).

use std::time::Duration;

use crate::error::{Error, Result};

/// Subtrees with at least this many triangles are built in parallel.
pub const PAR_SPLIT: usize = 8 * 1024;
/// Nodes with at least this many triangles bin in parallel.
pub const PAR_BIN: usize = 64 * 1024;
/// The most bins per axis.
pub const MAX_BINS: usize = 32;
/// The largest allowed `max_leaf`.
pub const MAX_LEAF_LIMIT: usize = 64;

/// How the BVH is built. `#[non_exhaustive]`: outside the crate, start from
/// `BuildConfig::default()` and set fields with the `with_*` methods.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct BuildConfig {
    /// SAH bins per axis, 2..=[`MAX_BINS`].
    pub bins: usize,
    /// Most triangles in a leaf, 1..=[`MAX_LEAF_LIMIT`].
    pub max_leaf: usize,
    /// SAH cost of one node visit (box tests), relative to `intersect_cost`.
    pub traversal_cost: f32,
    /// SAH cost of one ray/triangle test.
    pub intersect_cost: f32,
    /// Use rayon's thread pool; off builds on the calling thread (same result).
    pub parallel: bool,
}

impl Default for BuildConfig {
    fn default() -> Self {
        BuildConfig {
            bins: 16,
            max_leaf: 4,
            traversal_cost: 1.0,
            intersect_cost: 1.0,
            parallel: true,
        }
    }
}

crate::builder::with_fields!(BuildConfig {
    with_bins: bins: usize,
    with_max_leaf: max_leaf: usize,
    with_traversal_cost: traversal_cost: f32,
    with_intersect_cost: intersect_cost: f32,
    with_parallel: parallel: bool,
});

impl BuildConfig {
    /// Checks every field's range; [`Bvh::build`](super::Bvh::build)(super::Bvh::build) calls it first.
    pub fn validate(&self) -> Result<()> {
        if !(2..=MAX_BINS).contains(&self.bins) {
            return Err(Error::InvalidArgument(format!(
                "BVH bins must be in 2..={MAX_BINS}, got {}",
                self.bins
            )));
        }
        if !(1..=MAX_LEAF_LIMIT).contains(&self.max_leaf) {
            return Err(Error::InvalidArgument(format!(
                "BVH max leaf size must be in 1..={MAX_LEAF_LIMIT}, got {}",
                self.max_leaf
            )));
        }
        let ok = |c: f32| c.is_finite() && c > 0.0;
        if !ok(self.traversal_cost) || !ok(self.intersect_cost) {
            return Err(Error::InvalidArgument(
                "BVH SAH costs must be positive and finite".into(),
            ));
        }
        Ok(())
    }
}

/// What the build produced and how long it took.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BuildStats {
    /// Wall time of [`Bvh::build`](super::Bvh::build) after validation (bounds, build, reorder).
    pub build_time: Duration,
    pub node_count: usize,
    pub leaf_count: usize,
    /// Longest root-to-leaf path in edges.
    pub depth: u32,
    /// Splits where SAH was overridden by a median split to respect [`MAX_STACK`](super::MAX_STACK).
    pub depth_fallbacks: usize,
    /// Splits of coincident centroids by index median.
    pub index_median_splits: usize,
    /// SAH cost of the tree, normalised by the root's area (in units of `intersect_cost`).
    pub sah_cost: f64,
}
