//! Acceleration: a bounding volume hierarchy over [`Geometry`], laid out flat for GPU storage
//! buffers, with a CPU traversal that mirrors the WGSL one step for step.
//!
//! The contract that makes the BVH a drop-in replacement for the brute-force loop: for any ray
//! and any deterministic triangle test, [`Bvh::intersect`] returns bit-for-bit the same [`Hit`]
//! as [`brute_force`]. Both accept a candidate under the same rule ([`Hit::beats`]), and the BVH
//! only ever skips a box when no triangle inside it can be accepted (see [`ray_box`] for why
//! the box test is wider than exact).

pub mod build;
pub mod bvh;
pub mod config;
pub mod escape;
pub mod policy;
pub mod ray_box;
pub mod two_level;
pub mod validate;
pub mod wide;
pub mod wide_check;
pub mod wide_walk;

use glam::Vec3;

use crate::scene::Geometry;

pub use bvh::{Bvh, BvhNode, BvhParts, TraversalStats, MAX_STACK};
pub use config::{BuildConfig, BuildStats};
pub use escape::{escapes, ESCAPE_DONE};
pub use policy::{Accel, AUTO_BVH_MIN_TRIANGLES};
pub use ray_box::RayBox;
pub use two_level::{TlInstance, TlMesh, TwoLevel};
pub use validate::{BvhError, CheckedBvh};
pub use wide::{WideBvh, WideChild, WideNode};
pub use wide_check::WideError;
pub use wide_walk::WIDE_STACK;

/// WGSL declarations mirroring this module: the node struct, the constants and the ray/box
/// test (`bvh_ray`, `bvh_interval`, `bvh_overlaps`). Prepend to a shader that traverses.
pub const BVH_WGSL: &str = include_str!("bvh.wgsl");

/// The nearest accepted intersection: the one host hit type, shared with the GPU layout (see
/// [`crate::layout::Hit`]); here `id` is the **original** triangle id (an index into
/// [`Geometry::triangles`], not into the BVH's reordered list).
pub use crate::layout::Hit;

impl Hit {
    /// Whether a candidate at `t` on triangle `id` replaces `best`: nearer wins, and an exact
    /// tie goes to the lower original id. The order of discovery then does not matter, which
    /// is what lets a BVH (any traversal order) agree with the brute-force loop.
    #[inline]
    pub fn beats(t: f32, id: u32, best: Option<&Hit>) -> bool {
        match best {
            None => true,
            Some(b) => t < b.t || (t == b.t && id < b.id),
        }
    }
}

/// A ray/triangle test: vertices (A, B, C) in index order, ray origin, ray direction →
/// `(t, u, v)` or `None`. It must be a pure function of its inputs; the range
/// `t_min < t < t_max` is applied by the caller, so the test need not know it.
pub trait TriangleTest: Fn(&[Vec3; 3], Vec3, Vec3) -> Option<(f32, f32, f32)> {}
impl<F: Fn(&[Vec3; 3], Vec3, Vec3) -> Option<(f32, f32, f32)>> TriangleTest for F {}

/// Whether a hit at `t` is inside the ray's range: `t_min < t < t_max`, both ends excluded
/// (the GPU shaders' convention). A NaN `t` is never in range.
#[inline]
pub fn in_range(t: f32, t_min: f32, t_max: f32) -> bool {
    t > t_min && t < t_max
}

/// The reference: every triangle of `geom`, in id order, under the same acceptance rule as
/// the BVH traversal.
pub fn brute_force(
    geom: &Geometry,
    origin: Vec3,
    dir: Vec3,
    t_min: f32,
    t_max: f32,
    test: impl TriangleTest,
) -> Option<Hit> {
    let mut best: Option<Hit> = None;
    for id in 0..geom.triangles.len() {
        let tri = geom.triangle(id);
        if let Some((t, u, v)) = test(&tri, origin, dir) {
            let id = id as u32;
            if in_range(t, t_min, t_max) && Hit::beats(t, id, best.as_ref()) {
                best = Some(Hit { t, u, v, id });
            }
        }
    }
    best
}
