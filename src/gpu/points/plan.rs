//! The point query's dispatches: blocks of points × triangle chunks over the list (the ray
//! batches' plan, [`crate::gpu::plan::ray_steps`]), one block per dispatch over a BVH, and the
//! first pass's step budget under Mesa 22.3's loop limit (the argument of
//! [`crate::gpu::budget`], with this walk's own overshoot).

use crate::accel::config::MAX_LEAF_LIMIT;
use crate::gpu::budget::simd_lanes;

/// The first pass's stack (`POINT_STACK` in `shaders/cast_points_bvh.wgsl`): a top-level path,
/// an instance's marker and a mesh path, each at most `BVH_MAX_STACK` (32) deep.
pub const POINT_STACK: u32 = 66;

/// Steps a first-pass point walk may take after its budget check: one node, a full leaf of the
/// largest allowed size, a full stack of pops.
pub const POINT_WALK_OVERSHOOT: u32 = 1 + MAX_LEAF_LIMIT as u32 + POINT_STACK;

/// The first pass's step budget per invocation for `budget` on an adapter whose SIMD groups
/// have `lanes` lanes: a group takes at most `lanes × (walk + POINT_WALK_OVERSHOOT)` ≤ lanes ×
/// budget / (lanes + 1) back-edges (src/gpu/budget.rs, "First pass"). 0 sends every point to
/// the continuation.
pub fn point_walk_budget(budget: u32, lanes: u32) -> u32 {
    let lanes = simd_lanes(lanes);
    (budget / (lanes + 1)).saturating_sub(POINT_WALK_OVERSHOOT)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::budget::{DEFAULT_BVH_BUDGET, MAX_BVH_BUDGET, MIN_BVH_BUDGET};

    #[test]
    fn point_budgets_keep_a_group_under_mesa_22_3s_loop_limit() {
        for budget in [MIN_BVH_BUDGET, 1000, DEFAULT_BVH_BUDGET, MAX_BVH_BUDGET] {
            for reported in [0, 4, 8, 16, 32] {
                let lanes = simd_lanes(reported) as u64;
                let walk = point_walk_budget(budget, reported) as u64;
                let group = lanes * (walk + POINT_WALK_OVERSHOOT as u64);
                assert!(group < 65_535, "{budget}, {reported}: {group}");
            }
        }
        assert!(point_walk_budget(DEFAULT_BVH_BUDGET, 16) > 3000);
    }
}
