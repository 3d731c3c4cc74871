//! The BVH's step budget: how every BVH walk stays under Debian 12's Mesa 22.3 loop limit
//! and still gives the one-pass answer (planned by [`crate::gpu::plan`]). Pure arithmetic.
//!
//! Mesa 22.3's llvmpipe keeps ONE loop counter per shader invocation, where an invocation is a
//! SIMD group of [`SIMD_LANES`] or fewer lanes: every back-edge of every loop in the inlined
//! shader takes one from 65,535, and at 0 every loop exits. A loop iterates while any lane of
//! the group is in it. A ray whose BVH walk needs more iterations (a scene where no box can be
//! pruned: every triangle spans the whole depth range) would silently get a wrong answer. So
//! with `budget` = [`RayCasterOptions::bvh_budget`](crate::RayCasterOptions::bvh_budget)
//! (at most [`MAX_BVH_BUDGET`] = 65,000):
//!
//! 1. **First pass.** Every BVH kernel's walk (`shaders/bvh_walk.wgsl`) counts its steps: a
//!    node entered, a triangle tested, a stack entry popped (one per iteration of each of its
//!    three loops), and stops at the first node it would enter with [`walk_budget`] steps
//!    taken: it takes at most that plus [`WALK_OVERSHOOT`] steps (one node, a full leaf, a
//!    full stack of pops). A group's back-edges are the outer loop's (the most any lane takes)
//!    plus, per outer iteration, the leaf and pop loops' (the most any lane takes there, at
//!    most the sum over lanes): at most [`SIMD_LANES`] times the most steps a lane takes, i.e.
//!    at most lanes × budget / (lanes + 1) < 65,535, with lanes the adapter's reported
//!    subgroup size where it is at most 16 ([`simd_lanes`]; lavapipe reports its SIMD width). A ray (for the quad kernel: a quad, for the subgroup
//!    kernel: a subgroup, whose steps are uniform) that runs out keeps its nearest hit so far,
//!    a real hit and so an upper bound, in the output buffer (the `start` carry of the
//!    `trace()` contract), and is marked unfinished in the resume state (`resume_state.wgsl`).
//!
//!    **The packet kernel** (`shaders/cast_bvh_packet.wgsl`, up to [`PACKET_MAX_RAYS`] rays per
//!    invocation) has loops over its rays inside the walk's loops: a node test may take one
//!    iteration per ray, a triangle one per ray, an instance entry two per ray. Mesa 22.3
//!    counts those too (unless it unrolls them, which the bound does not assume), so the
//!    walk's own step count no longer bounds them. The packet therefore counts every
//!    iteration its calls cause (the walk's iteration that made the call included) and, before
//!    each call's worst case would take it past [`walk_budget`], stops taking nodes: the walk
//!    then only pops its stack and, in two levels, leaves its instance once. So a lane takes
//!    at most `walk_budget + PACKET_OVERSHOOT` iterations, and [`PACKET_OVERSHOOT`] ≤
//!    [`WALK_OVERSHOOT`]: the group bound above holds unchanged, with the same `walk_budget`.
//!    A node costs a packet up to `2 × (1 + rays)` iterations where a ray costs 1 (two children
//!    tested), so the packet gets fewer nodes per dispatch per ray; rays left unfinished go to
//!    the continuation as above.
//! 2. **Continuation.** [`resume_dispatches`] dispatches of a one-ray-per-invocation kernel
//!    (`shaders/bvh_resume.wgsl`) walk the unfinished rays again from the root, STACKLESS in
//!    the fixed depth-first order of the node layout, leaving a subtree through its escape
//!    index (`crate::accel::escape`), pruning with the carried hit under the same rule. The
//!    walk is one loop of one step per iteration, so a group's back-edges are the most steps a
//!    lane takes, at most budget + 1. Its state is one u32 per ray (the next node, or done),
//!    so it resumes exactly; it enters a leaf only when all its triangles fit in the budget
//!    left, so every dispatch that does not finish a ray takes more than budget − 1 −
//!    [`MAX_LEAF_LIMIT`] of its at most nodes + triangles steps. The answer is the one-pass
//!    walk's, bit for bit: the nearest hit under `bvh_keep` (ties to the smaller original id)
//!    does not depend on the order.
//! 3. **No cost when not needed.** Each continuation dispatch is indirect; an `arm` dispatch
//!    of one invocation before it (`shaders/resume_arm.wgsl`) writes its arguments: the full
//!    grid if the dispatch before left a ray unfinished, else zero workgroups, and clears the
//!    flag. One dispatch cannot both write its successor's arguments and be an indirect
//!    dispatch from the same buffer (wgpu tracks usage per buffer), nor clear the flag it sets,
//!    hence the separate arm. Everything is recorded into the caller's encoder; nothing is
//!    read back. On a scene where every walk fits, the continuation costs 2 ×
//!    [`resume_dispatches`] + 1 near-empty dispatches per view.

use crate::accel::config::MAX_LEAF_LIMIT;
use crate::accel::MAX_STACK;
use crate::error::{Error, Result};

/// The most SIMD lanes one llvmpipe invocation holds: its compute vectors are the native
/// vector width over 32 bits, 8 lanes with AVX2 and 16 with AVX-512.
pub const SIMD_LANES: u32 = 16;
/// Steps a first-pass walk may take after its budget check: one node, a full leaf of the
/// largest allowed size, a full stack of pops.
pub const WALK_OVERSHOOT: u32 = 1 + MAX_LEAF_LIMIT as u32 + MAX_STACK as u32;
/// Rays in the packet kernel's largest block (4x4; `PACKET_MAX` in the WGSL).
pub const PACKET_MAX_RAYS: u32 = 16;
/// Iterations a packet walk may take once its own count has reached [`walk_budget`]: the
/// walk's iteration in progress, a full two-level stack of pops, and one instance left (a
/// loop over the rays).
pub const PACKET_OVERSHOOT: u32 = 1 + 2 * MAX_STACK as u32 + PACKET_MAX_RAYS;
/// The default [`RayCasterOptions::bvh_budget`](crate::RayCasterOptions::bvh_budget): close
/// to Mesa 22.3's 65,535, with a margin for the entry points' own loops.
pub const DEFAULT_BVH_BUDGET: u32 = 60_000;
/// The largest allowed budget: under 65,535 with a margin for the entry points' own loops.
pub const MAX_BVH_BUDGET: u32 = 65_000;
/// The smallest allowed budget: a continuation dispatch must get through the largest leaf.
pub const MIN_BVH_BUDGET: u32 = 4 * (MAX_LEAF_LIMIT as u32 + 1);

/// Checks a [`RayCasterOptions::bvh_budget`](crate::RayCasterOptions::bvh_budget).
pub fn check_bvh_budget(budget: u32) -> Result<()> {
    if !(MIN_BVH_BUDGET..=MAX_BVH_BUDGET).contains(&budget) {
        return Err(Error::InvalidArgument(format!(
            "bvh_budget must be in {MIN_BVH_BUDGET}..={MAX_BVH_BUDGET}, got {budget}"
        )));
    }
    Ok(())
}

/// The first pass's step budget per invocation for `budget` on an adapter whose SIMD groups
/// have `lanes` lanes (see the module docs; [`SIMD_LANES`] where unknown or wider): a group takes
/// at most `lanes × (walk_budget + WALK_OVERSHOOT)` ≤ lanes × budget / (lanes + 1)
/// back-edges. 0 is allowed: every ray then goes to the continuation.
pub fn walk_budget(budget: u32, lanes: u32) -> u32 {
    let lanes = simd_lanes(lanes);
    (budget / (lanes + 1)).saturating_sub(WALK_OVERSHOOT)
}

/// The lanes the bound assumes for an adapter that reports `subgroup_max_size`: llvmpipe's
/// subgroup is its SIMD group (lavapipe reports the native vector width over 32 bits); any
/// other value, 0 (unknown) or wider than llvmpipe's widest, gets [`SIMD_LANES`].
pub fn simd_lanes(subgroup_max_size: u32) -> u32 {
    if (1..=SIMD_LANES).contains(&subgroup_max_size) {
        subgroup_max_size
    } else {
        SIMD_LANES
    }
}

/// The continuation dispatches a two-level plan records per round. Its walk bound
/// ([`crate::accel::TwoLevel::walk_bound`]) counts every instance's whole mesh, so that the
/// worst-case ray (one that meets every instance's box) is covered; for 10,000 instances of an
/// 82k-triangle mesh that is 41,000 dispatches, each costing an arm and an (empty) indirect
/// dispatch, and recording them all crashed lavapipe. Real rays meet a few instances and
/// finish in the first pass or the first few continuations. So a two-level plan records this
/// many, and whoever submits checks the pending flag ([`crate::RayCaster::read_pending`]) and
/// records another round while it is set: `Renderer` does so; an embedder calls
/// [`crate::RayCaster::encode_continuation`]. Each round that does not finish every ray takes
/// each unfinished ray at least `ROUND × (budget − 1 − 64)` steps further, so the rounds end.
pub const TWO_LEVEL_ROUND: u32 = 8;

/// Continuation dispatches that finish every ray of a BVH of `nodes` nodes and `triangles`
/// triangles at `budget` steps per ray per dispatch: each one that does not finish a ray takes
/// more than `budget − 1 − MAX_LEAF_LIMIT` of the walk's at most `nodes + triangles` steps.
pub fn resume_dispatches(nodes: u64, triangles: u64, budget: u32) -> u32 {
    let per = (budget as u64)
        .saturating_sub(1 + MAX_LEAF_LIMIT as u64)
        .max(1);
    ((nodes + triangles) / per + 1).min(u32::MAX as u64) as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn budgets_keep_a_group_under_mesa_22_3s_loop_limit() {
        for budget in [MIN_BVH_BUDGET, 1000, DEFAULT_BVH_BUDGET, MAX_BVH_BUDGET] {
            check_bvh_budget(budget).unwrap();
            // The first pass: `lanes` lanes, each at most walk_budget + overshoot steps.
            for reported in [0, 4, 8, 16, 32, 64] {
                let lanes = simd_lanes(reported) as u64;
                let walk = walk_budget(budget, reported) as u64;
                let first = lanes * (walk + WALK_OVERSHOOT as u64);
                assert!(first < 65_535, "{budget}, {reported}: first pass {first}");
            }
            // The continuation: one loop, at most budget + 1 iterations.
            assert!(budget as u64 + 1 < 65_535);
        }
        // The packet kernel's walk stays within the same per-lane bound.
        const { assert!(PACKET_OVERSHOOT <= WALK_OVERSHOOT) };
        assert!(walk_budget(DEFAULT_BVH_BUDGET, 16) > 3000);
        assert!(walk_budget(DEFAULT_BVH_BUDGET, 8) > 6000);
        for bad in [0, MIN_BVH_BUDGET - 1, MAX_BVH_BUDGET + 1] {
            assert!(check_bvh_budget(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn resume_dispatches_cover_the_whole_walk() {
        // Each unfinished dispatch takes more than budget - 1 - MAX_LEAF_LIMIT steps of at
        // most nodes + triangles; the count is enough for the slowest possible progress.
        for (nodes, tris, budget) in [(1, 0, 260), (35_000, 70_000, 60_000), (7, 12, 260)] {
            let n = resume_dispatches(nodes, tris, budget) as u64;
            let slowest = budget as u64 - MAX_LEAF_LIMIT as u64;
            assert!(n * slowest > nodes + tris, "{nodes} {tris} {budget}: {n}");
        }
        assert_eq!(resume_dispatches(35_000, 70_000, 60_000), 2);
    }
}
