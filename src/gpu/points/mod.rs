//! Point queries on the GPU: per point, the closest point of the scene's surface, its
//! triangle and instance, (u, v), the triangle's normal, the unsigned distance and the signed
//! distance (docs/query.md).
//!
//! The nearest triangle is found by the exact point–triangle distance of Ericson's Voronoi
//! regions (`shaders/point_closest.wgsl`), over a BVH pruned by the point–box distance against
//! the best so far, conservatively under f32 rounding (a box is skipped only when every
//! triangle in it provably computes farther), ties to the smaller ORIGINAL triangle id: the
//! answer does not depend on the traversal order, so the same input on the same adapter gives
//! the same bits. Every accel mode: the flat BVH, two levels (world distances: triangles moved
//! to world space, object-space boxes pruned through the smallest singular value of the
//! instance's transform) and [`Accel::None`](crate::Accel::None) (brute force in chunks).
//! Mesa 22.3's loop limit holds as for rays: a budgeted near-first stack walk, then the
//! stackless continuation in escape order with the carried best ([`plan`], src/gpu/budget.rs).
//!
//! Scale: distances are taken in the scene's power-of-two-scaled frame, so squared distances
//! stay normal f32s for points from about 1e-18 to 1e18 of the scene's size from the surface
//! (`shaders/point_closest.wgsl`); the answer scales exactly with a 2^k scaling of scene and
//! points.
//!
//! The embeddable form is [`PointQuery`] (`new` / `prepare` / `encode`, caller-owned buffers of
//! [`PointIn`] in and [`PointOut`] out) with a [`PointScene`] (the scene's frame,
//! pseudo-normals and instance transforms); [`PointQuery::run`] is the one-call form (slices in,
//! a `Vec` out) that the CLI and tests use.

pub mod normals;
pub mod plan;
mod query;
mod run;
mod scene;

pub use crate::layout::{PointIn, PointOut, POINT_IN_BYTES, POINT_OUT_BYTES};
pub use query::PointQuery;
pub use scene::{inv_power_of_two, sigma_lower_bound, PointScene};

/// Where the sign of a signed distance comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SignMode {
    /// The closest feature's angle-weighted pseudo-normal (Bærentzen & Aanæs 2005): exact for
    /// closed, consistently oriented manifold meshes, no extra rays; wrong near the open or
    /// non-manifold edges of other meshes.
    #[default]
    PseudoNormal,
    /// Crossing parity of rays from the point (occupancy): right for any closed mesh, even
    /// non-manifold, at the cost of a ray cast per point.
    Occupancy,
}

impl SignMode {
    pub const ALL: [SignMode; 2] = [SignMode::PseudoNormal, SignMode::Occupancy];

    pub fn name(self) -> &'static str {
        match self {
            SignMode::PseudoNormal => "pseudo-normal",
            SignMode::Occupancy => "occupancy",
        }
    }

    pub fn from_name(s: &str) -> Option<SignMode> {
        SignMode::ALL.into_iter().find(|m| m.name() == s)
    }
}
