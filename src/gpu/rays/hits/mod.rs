//! Beyond the first hit: per ray, whether anything lies in range (**any hit**), how many
//! surface crossings it has (**count**), and every crossing (**list**, count-then-fill), and
//! inside/outside of points by crossing parity or a vote (**occupancy**, [`occupancy`]).
//!
//! # One walk, many visitors
//!
//! Counting and listing need every crossing in (t_min, t_max), so the near-first order and
//! the shrinking t of the nearest-hit walk buy nothing. The queries walk a BVH with the
//! stackless, escape-order walk of the continuation (shaders/bvh_resume.wgsl,
//! tlas_resume.wgsl over two levels), which visits each leaf at most once and whose whole
//! state is the next node; its leaf test is a hook (`visit`) that each entry point supplies:
//! the nearest-hit continuation is one visitor (shaders/visit_nearest.wgsl), the queries'
//! (shaders/hits_bvh.wgsl) hand every accepted hit to the query's `found` (hits_any.wgsl: stop
//! at the first; hits_count.wgsl: count, the bound stays t_max; hits_fill.wgsl: write at
//! `offsets[r] + k`). Over the plain list ([`Accel::None`](crate::Accel::None)) the same
//! visitors run over chunked dispatches (shaders/hits_list.wgsl). Budgeted as every BVH walk
//! (Mesa 22.3's 65,535-iteration limit, [`crate::gpu::plan`]): the first dispatch starts each
//! ray at the root, and armed continuations resume it where it stopped; the per-ray state
//! between dispatches is the next node (the resume state) and a [`HitsCarry`] (hits so far, or
//! the fill's cursor, and flags) in a buffer of its own.
//!
//! # Semantics
//!
//! * Rays as for [`RayBatch`](crate::RayBatch) ([`super`]): `t` in units of the given
//!   direction, an accepted hit has `t_min < t < t_max` (both exclusive), the same method and
//!   acceptance rule as the nearest hit, so `any == (count > 0)` and the list's first entry is
//!   the nearest hit (ties to the smaller id). Invalid rays have no hits.
//! * Each triangle the method reports hit in range counts once. With a watertight method
//!   ([`Method::Watertight`](crate::Method::Watertight), `watertight-nof64`) a ray that
//!   crosses a closed mesh through a shared edge or vertex is reported by exactly one of the
//!   triangles there, so counts have the right parity. The other methods (`mt` and the
//!   Möller–Trumbore variants, Baldwin–Weber, Havel–Herout) decide each triangle on its own in
//!   floating point: a ray through an edge may be counted 0 or 2 times (a lost or doubled
//!   crossing, the parity wrong), which tests/gpu/hits_parity.rs shows.
//! * Lists are sorted per ray by (t, id); ids are the original (flattened) triangle ids (as
//!   [`RayHit::id`](crate::RayHit::id)), instance ids those of the render's instance target.
//!
//! # Buffer layouts (for [`HitQuery`])
//!
//! * rays: `count` [`RayDesc`](crate::RayDesc)s (32 bytes).
//! * any hit, count: `count` `u32`s (any: 1 for a hit, else 0).
//! * list: `offsets`, `count + 1` `u32`s, the exclusive scan of the counts
//!   ([`exclusive_scan`]); `list`, `offsets[count]` [`ListHit`]s (20 bytes: `t, u, v: f32,
//!   id, instance: u32`). The fill writes each ray's hits in visiting order, then the same
//!   encode sorts each segment by (t, id) on the GPU (shaders/hits_sort.wgsl: as many
//!   odd-even transposition rounds as [`QueryOutput::List`]'s `longest`); [`sort_segments`]
//!   is the same order on the host.
//!
//! Memory is exact: count pass → scan → the caller allocates `total` → fill pass; no cap per
//! ray. The scan is on the host (one readback of `count` words, which the caller needs anyway
//! for the total, and which gives `longest` for the sort).

mod caster;
mod closed;
mod occupancy;
mod query;

pub use crate::layout::{HitsCarry, ListHit};
pub use crate::shaders::HitsKind;
pub use caster::{HitCaster, HitList};
pub use closed::{geometry_is_closed, scene_is_closed};
pub use occupancy::{occupancy, sample_directions, Occupancy, OccupancyMethod, PARITY_DIRECTION};
pub use query::{HitQuery, QueryOutput, FLAG_BYTES};

use crate::error::{Error, Result};

/// The offsets of a list from per-ray counts: `offsets[0] = 0`, `offsets[r + 1] =
/// offsets[r] + counts[r]`; `counts.len() + 1` words. Fails where the total overflows `u32`
/// (split the batch).
pub fn exclusive_scan(counts: &[u32]) -> Result<Vec<u32>> {
    let mut out = Vec::with_capacity(counts.len() + 1);
    let mut sum = 0u32;
    out.push(0);
    for &c in counts {
        sum = sum.checked_add(c).ok_or_else(|| {
            Error::DeviceLimit(format!(
                "{} rays have more than {} hits in all: split the batch",
                counts.len(),
                u32::MAX
            ))
        })?;
        out.push(sum);
    }
    Ok(out)
}

/// Sorts each ray's segment `offsets[r] .. offsets[r + 1]` of `list` by (t, id), the output
/// contract of a list.
pub fn sort_segments(offsets: &[u32], list: &mut [ListHit]) {
    for w in offsets.windows(2) {
        list[w[0] as usize..w[1] as usize]
            .sort_by(|a, b| a.t.total_cmp(&b.t).then(a.id.cmp(&b.id)));
    }
}
