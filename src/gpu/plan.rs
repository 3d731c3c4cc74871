//! The dispatch planner: pure arithmetic (no wgpu, no device) that splits a view into pixel
//! tiles × triangle chunks, and a ray batch into ray blocks × triangle chunks.
//!
//! Why split at all: chunks keep every invocation under 65,535 loop iterations (Debian 12's
//! Mesa 22.3 lavapipe silently ends an invocation beyond that), and tiles / blocks bound each
//! dispatch's work so that a submission's run time can be bounded ([`Plan::split`]). A BVH
//! view has no triangle chunks: its walks bound themselves by a step budget, and what they
//! leave unfinished is finished by continuation dispatches (below).
//!
//! # The budget (BVH walks on Mesa 22.3)
//!
//! Mesa 22.3's llvmpipe ends every loop of an invocation (a SIMD group of up to 16 lanes)
//! after 65,535 back-edges in all. So a BVH view is planned as budgeted first passes (each
//! walk stops after [`walk_budget`] steps, a group of n lanes staying under n/(n+1) of the
//! budget), then
//! [`resume_dispatches`] pairs of an arm dispatch and an indirect, stackless continuation over
//! the whole image (at most budget + 1 iterations per group each, zero workgroups when no ray
//! is left unfinished), then the resolves. The bound argument in full: [`crate::gpu::budget`].

use std::ops::Range;

pub use crate::gpu::budget::*;

/// What a BVH ray is counted as (for splitting submissions only).
pub const BVH_TESTS_PER_RAY: u64 = 64;

/// Pixels (x, y) one brute-force cast workgroup covers: 8x8 invocations of a 4x2 pixel block.
pub const BRUTE_GROUP_PIXELS: [u32; 2] = [32, 16];
/// Pixels (x, y) one resolve workgroup covers: 8x8 invocations of one pixel.
pub const RESOLVE_GROUP_PIXELS: [u32; 2] = [8, 8];
/// Invocations (rays) per ray-batch or count workgroup.
pub const RAY_WORKGROUP: u32 = 64;
/// Pixels (x, y) one BVH continuation workgroup covers: 8x8 invocations of one pixel.
pub const RESUME_GROUP_PIXELS: [u32; 2] = [8, 8];

/// Workgroups of a continuation over `n` rays of [`RAY_WORKGROUP`], as (x, y): x at most
/// `max_per_dimension`.
pub fn resume_ray_groups(n: u32, max_per_dimension: u32) -> [u32; 2] {
    let g = n.div_ceil(RAY_WORKGROUP).max(1);
    let x = g.min(max_per_dimension.max(1));
    [x, g.div_ceil(x)]
}

/// A range of triangles `first .. first + count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Chunk {
    pub first: u32,
    pub count: u32,
}

/// A rectangle of pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    pub origin: [u32; 2],
    pub size: [u32; 2],
}

/// Consecutive chunks of at most `max_chunk` triangles covering `0..n`; one empty chunk
/// `(0, 0)` when there are no triangles, so every pixel or ray still gets its miss written.
pub fn chunks(n: u32, max_chunk: u32) -> Vec<Chunk> {
    if n == 0 {
        return vec![Chunk { first: 0, count: 0 }];
    }
    let chunk = n.clamp(1, max_chunk.max(1));
    (0..n.div_ceil(chunk))
        .map(|c| Chunk {
            first: c * chunk,
            count: chunk.min(n - c * chunk),
        })
        .collect()
}

/// Tiles of `side × side` pixels (smaller at the right and bottom edges) covering a
/// `w × h` image, row by row.
pub fn tiles(w: u32, h: u32, side: u32) -> Vec<Tile> {
    let (tw, th) = (side.max(1).min(w.max(1)), side.max(1).min(h.max(1)));
    let mut v = Vec::new();
    for ty in (0..h).step_by(th as usize) {
        for tx in (0..w).step_by(tw as usize) {
            v.push(Tile {
                origin: [tx, ty],
                size: [tw.min(w - tx), th.min(h - ty)],
            });
        }
    }
    v
}

fn groups(size: [u32; 2], per_group: [u32; 2]) -> [u32; 2] {
    [
        size[0].div_ceil(per_group[0]),
        size[1].div_ceil(per_group[1]),
    ]
}

/// Which pipeline a dispatch runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    /// The brute-force triangle loop over one chunk.
    Brute,
    /// The configured BVH traversal kernel (the budgeted first pass).
    Bvh,
    /// Arms the next continuation's indirect arguments (one invocation).
    Arm,
    /// The BVH continuation, indirect, one ray per invocation over the whole image.
    Resume,
    /// The resolve pass (carried hits → targets).
    Resolve,
}

/// One dispatch: its pipeline, its parameter slot, its workgroups and its ray–triangle tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dispatch {
    pub kernel: Kernel,
    pub slot: u32,
    pub groups: [u32; 2],
    pub tests: u64,
}

/// The parameters one slot of a view needs beyond the view's own: its tile and chunk.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ViewSlot {
    pub tile: Tile,
    pub chunk: Chunk,
    /// The first chunk of its tile (start from "no hit").
    pub first_chunk: bool,
}

/// A prepared view: its parameter slots and its dispatches, in order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Plan {
    pub(crate) slots: Vec<ViewSlot>,
    pub(crate) dispatches: Vec<Dispatch>,
}

impl Plan {
    /// Brute force: per tile, one dispatch per chunk, then a resolve. Square tiles (a multiple
    /// of 16 on a side) are sized so tile pixels × chunk stays within `max_tests_per_dispatch`.
    pub fn brute(
        w: u32,
        h: u32,
        triangles: u32,
        max_chunk: u32,
        max_tests_per_dispatch: u64,
    ) -> Plan {
        let chunk = triangles.clamp(1, max_chunk.max(1));
        let side = ((max_tests_per_dispatch / chunk as u64) as f64).sqrt() as u32;
        let side = (side / 16 * 16).clamp(16, 16 * 2048);
        let chunks = chunks(triangles, max_chunk);
        let mut plan = Plan::default();
        for tile in tiles(w, h, side) {
            let first_slot = plan.slots.len() as u32;
            for (ci, &chunk) in chunks.iter().enumerate() {
                plan.dispatches.push(Dispatch {
                    kernel: Kernel::Brute,
                    slot: plan.slots.len() as u32,
                    groups: groups(tile.size, BRUTE_GROUP_PIXELS),
                    tests: tile.size[0] as u64 * tile.size[1] as u64 * chunk.count as u64,
                });
                plan.slots.push(ViewSlot {
                    tile,
                    chunk,
                    first_chunk: ci == 0,
                });
            }
            plan.push_resolve(tile, first_slot);
        }
        plan
    }

    /// BVH: per tile of at most `max_pixels` (a multiple of 16 on a side), one first-pass
    /// dispatch of `group_pixels` per workgroup over all triangles; then `resumes` times an
    /// arm and a continuation over the whole image (its own last slot), and a last arm that
    /// clears the flag; then a resolve per tile. Arm and continuation dispatches count no
    /// tests: they do work only for rays the first passes left unfinished.
    pub fn bvh(
        w: u32,
        h: u32,
        triangles: u32,
        max_pixels: u32,
        group_pixels: [u32; 2],
        resumes: u32,
    ) -> Plan {
        let side = (max_pixels as f64).sqrt() as u32 / 16 * 16;
        let all = Chunk {
            first: 0,
            count: triangles,
        };
        let mut plan = Plan::default();
        let tiles = tiles(w, h, side);
        for &tile in &tiles {
            let slot = plan.slots.len() as u32;
            plan.slots.push(ViewSlot {
                tile,
                chunk: all,
                first_chunk: true,
            });
            plan.dispatches.push(Dispatch {
                kernel: Kernel::Bvh,
                slot,
                groups: groups(tile.size, group_pixels),
                tests: tile.size[0] as u64 * tile.size[1] as u64 * BVH_TESTS_PER_RAY,
            });
        }
        let image = plan.slots.len() as u32;
        let whole = Tile {
            origin: [0, 0],
            size: [w, h],
        };
        plan.slots.push(ViewSlot {
            tile: whole,
            chunk: all,
            first_chunk: false,
        });
        let arm = Dispatch {
            kernel: Kernel::Arm,
            slot: image,
            groups: [1, 1],
            tests: 0,
        };
        let resume = Dispatch {
            kernel: Kernel::Resume,
            slot: image,
            groups: groups(whole.size, RESUME_GROUP_PIXELS),
            tests: 0,
        };
        for _ in 0..resumes {
            plan.dispatches.extend([arm, resume]);
        }
        plan.dispatches.push(arm);
        for (slot, &tile) in (0..).zip(&tiles) {
            plan.push_resolve(tile, slot);
        }
        plan
    }

    fn push_resolve(&mut self, tile: Tile, slot: u32) {
        self.dispatches.push(Dispatch {
            kernel: Kernel::Resolve,
            slot,
            groups: groups(tile.size, RESOLVE_GROUP_PIXELS),
            tests: 0,
        });
    }

    pub fn dispatch_count(&self) -> usize {
        self.dispatches.len()
    }
    /// The dispatches of one more round of the continuation: from the first continuation to
    /// the end (continuations and arms, the last arm, the resolves); empty for a plan without
    /// one. Not from the first arm: the plan's last arm has already armed the next
    /// continuation from the pending flag, and cleared the flag, so an arm first would find it
    /// clear and arm nothing.
    pub fn continuation(&self) -> std::ops::Range<usize> {
        let first = (self.dispatches.iter()).position(|d| d.kernel == Kernel::Resume);
        first.unwrap_or(self.dispatches.len())..self.dispatches.len()
    }
    /// Ray–triangle tests of the whole view (pixels × triangles). For a BVH scene this is an
    /// estimate used to split submissions: [`BVH_TESTS_PER_RAY`] per pixel.
    pub fn total_tests(&self) -> u64 {
        self.dispatches.iter().map(|d| d.tests).sum()
    }
    /// The dispatches, in order.
    pub fn dispatches(&self) -> &[Dispatch] {
        &self.dispatches
    }
    /// The parameter slots, in order.
    pub fn slots(&self) -> &[ViewSlot] {
        &self.slots
    }
    /// Splits the dispatches into consecutive ranges of at most `budget` tests each (at least
    /// one dispatch per range), so a caller can bound each submission's run time.
    pub fn split(&self, budget: u64) -> Vec<Range<usize>> {
        let mut out = Vec::new();
        let (mut start, mut acc) = (0, 0u64);
        for (i, d) in self.dispatches.iter().enumerate() {
            if i > start && acc + d.tests > budget {
                out.push(start..i);
                start = i;
                acc = 0;
            }
            acc += d.tests;
        }
        if start < self.dispatches.len() {
            out.push(start..self.dispatches.len());
        }
        out
    }
}

/// One ray-batch dispatch: a block of rays × a chunk of triangles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RayStep {
    pub ray_first: u32,
    pub ray_count: u32,
    pub chunk: Chunk,
    pub first_chunk: bool,
    pub last_chunk: bool,
    /// Workgroups of [`RAY_WORKGROUP`] rays.
    pub groups: u32,
}

/// A ray batch of `count` rays: per block of rays, one dispatch per triangle chunk. A BVH
/// scene is one chunk (the traversal bounds itself), counted as [`BVH_TESTS_PER_RAY`] tests
/// per ray. Blocks are sized so rays × chunk stays within `max_tests_per_dispatch`, and at most
/// `max_groups` workgroups.
pub fn ray_steps(
    count: u32,
    triangles: u32,
    bvh: bool,
    max_chunk: u32,
    max_tests_per_dispatch: u64,
    max_groups: u32,
) -> Vec<RayStep> {
    let (chunk, chunks) = if bvh {
        let all = Chunk {
            first: 0,
            count: triangles,
        };
        (BVH_TESTS_PER_RAY as u32, vec![all])
    } else {
        (
            triangles.clamp(1, max_chunk.max(1)),
            chunks(triangles, max_chunk),
        )
    };
    let wg = RAY_WORKGROUP as u64;
    let by_tests = (max_tests_per_dispatch / chunk as u64).max(wg);
    let block = ((by_tests.min(max_groups.max(1) as u64 * wg) / wg * wg) as u32).max(RAY_WORKGROUP);
    let mut steps = Vec::new();
    let mut first = 0u32;
    while first < count {
        let size = block.min(count - first);
        for (ci, &chunk) in chunks.iter().enumerate() {
            steps.push(RayStep {
                ray_first: first,
                ray_count: size,
                chunk,
                first_chunk: ci == 0,
                last_chunk: ci + 1 == chunks.len(),
                groups: size.div_ceil(RAY_WORKGROUP),
            });
        }
        first += size;
    }
    steps
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pixel of a `w × h` image lies in exactly one tile.
    fn covers_once(w: u32, h: u32, tiles: &[Tile]) {
        let mut seen = vec![0u8; (w * h) as usize];
        for t in tiles {
            assert!(t.size[0] > 0 && t.size[1] > 0, "empty tile {t:?}");
            for y in t.origin[1]..t.origin[1] + t.size[1] {
                for x in t.origin[0]..t.origin[0] + t.size[0] {
                    assert!(x < w && y < h, "tile {t:?} outside {w}x{h}");
                    seen[(y * w + x) as usize] += 1;
                }
            }
        }
        assert!(seen.iter().all(|&s| s == 1), "{w}x{h}: not covered once");
    }

    /// Chunks are consecutive, non-empty (unless n == 0), within budget, and cover 0..n.
    fn tile_the_list(n: u32, max: u32, cs: &[Chunk]) {
        if n == 0 {
            assert_eq!(cs, [Chunk { first: 0, count: 0 }]);
            return;
        }
        let mut next = 0;
        for c in cs {
            assert_eq!(c.first, next);
            assert!(c.count > 0 && c.count <= max);
            next += c.count;
        }
        assert_eq!(next, n);
    }

    #[test]
    fn chunks_tile_the_triangle_list() {
        for (n, max) in [
            (0, 10),
            (1, 10),
            (10, 10),
            (11, 10),
            (65_534, 32_768),
            (100_001, 7),
        ] {
            tile_the_list(n, max, &chunks(n, max));
        }
    }

    #[test]
    fn tiles_cover_every_pixel_once() {
        for (w, h, side) in [
            (1, 1, 16),
            (17, 1, 16),
            (33, 31, 16),
            (64, 48, 64),
            (5, 300, 32),
        ] {
            covers_once(w, h, &tiles(w, h, side));
        }
    }

    #[test]
    fn brute_plan_covers_every_pixel_for_every_chunk_within_budget() {
        for (w, h, n, max_chunk, budget) in [
            (1, 1, 0, 32_768, 1 << 28),
            (1, 1, 1, 32_768, 1 << 28),
            (37, 23, 1000, 300, 1 << 16),
            (640, 480, 100_000, 32_768, 1 << 28),
            (31, 97, 5, 2, 4096),
        ] {
            let p = Plan::brute(w, h, n, max_chunk, budget);
            let chunk = n.clamp(1, max_chunk);
            // Per tile: its chunks in order (the first marked), then one resolve on its first slot.
            let mut tiles_seen = Vec::new();
            let mut i = 0;
            while i < p.dispatches.len() {
                let first = p.dispatches[i].slot;
                let tile = p.slots[first as usize].tile;
                let mut cs = Vec::new();
                while p.dispatches[i].kernel == Kernel::Brute {
                    let s = p.slots[p.dispatches[i].slot as usize];
                    assert_eq!(s.tile, tile);
                    assert_eq!(s.first_chunk, cs.is_empty());
                    let pixels = tile.size[0] as u64 * tile.size[1] as u64;
                    assert_eq!(p.dispatches[i].tests, pixels * s.chunk.count as u64);
                    // Square tiles of a multiple of 16 keep pixels × chunk in budget, except
                    // where the budget is below one 16x16 tile.
                    assert!(pixels * chunk as u64 <= budget.max(256 * chunk as u64));
                    let g = p.dispatches[i].groups;
                    assert_eq!(g, [tile.size[0].div_ceil(32), tile.size[1].div_ceil(16)]);
                    cs.push(s.chunk);
                    i += 1;
                }
                tile_the_list(n, max_chunk, &cs);
                let r = p.dispatches[i];
                assert_eq!((r.kernel, r.slot, r.tests), (Kernel::Resolve, first, 0));
                assert_eq!(
                    r.groups,
                    [tile.size[0].div_ceil(8), tile.size[1].div_ceil(8)]
                );
                tiles_seen.push(tile);
                i += 1;
            }
            covers_once(w, h, &tiles_seen);
            assert_eq!(p.total_tests(), w as u64 * h as u64 * n as u64);
        }
    }

    #[test]
    fn bvh_plan_is_first_passes_then_the_continuation_chain_then_resolves() {
        for (w, h, max_px, g, resumes) in [
            (1, 1, 256, [8, 8], 1),
            (1000, 3, 1 << 18, [16, 16], 3),
            (513, 257, 4096, [8, 8], 0),
        ] {
            let p = Plan::bvh(w, h, 77, max_px, g, resumes);
            let tiles = p.slots.len() - 1;
            let image = tiles as u32;
            assert_eq!(p.slots[tiles].tile.size, [w, h]);
            assert_eq!(p.dispatches.len(), 2 * tiles + 2 * resumes as usize + 1);
            let mut ts = Vec::new();
            for k in 0..tiles {
                let (d, s) = (p.dispatches[k], p.slots[k]);
                assert_eq!((d.kernel, d.slot), (Kernel::Bvh, k as u32));
                assert_eq!(
                    s.chunk,
                    Chunk {
                        first: 0,
                        count: 77
                    }
                );
                assert!(s.tile.size[0] as u64 * s.tile.size[1] as u64 <= max_px as u64);
                assert_eq!(
                    d.groups,
                    [s.tile.size[0].div_ceil(g[0]), s.tile.size[1].div_ceil(g[1])]
                );
                let r = p.dispatches[tiles + 2 * resumes as usize + 1 + k];
                assert_eq!((r.kernel, r.slot), (Kernel::Resolve, k as u32));
                ts.push(s.tile);
            }
            covers_once(w, h, &ts);
            let chain: Vec<Kernel> = p.dispatches[tiles..tiles + 2 * resumes as usize + 1]
                .iter()
                .map(|d| {
                    assert_eq!((d.slot, d.tests), (image, 0));
                    d.kernel
                })
                .collect();
            let mut want = vec![Kernel::Arm];
            for _ in 0..resumes {
                want.splice(0..0, [Kernel::Arm, Kernel::Resume]);
            }
            assert_eq!(chain, want);
        }
    }

    #[test]
    fn resume_grids_cover_every_ray_within_the_dimension_limit() {
        assert_eq!(resume_ray_groups(1, 65_535), [1, 1]);
        assert_eq!(resume_ray_groups(64 * 65_536, 65_535), [65_535, 2]);
    }

    #[test]
    fn ray_steps_cover_every_ray_for_every_chunk() {
        for (count, n, bvh, max_chunk, budget, max_groups) in [
            (0, 10, false, 32_768, 1 << 28, 65_535),
            (1, 0, false, 32_768, 1 << 28, 65_535),
            (1000, 100_000, false, 32_768, 1 << 22, 65_535),
            (200_000, 5, false, 2, 1 << 28, 100),
            (12_345, 1_000_000, true, 32_768, 1 << 20, 65_535),
        ] {
            let steps = ray_steps(count, n, bvh, max_chunk, budget, max_groups);
            let per_ray = if bvh {
                BVH_TESTS_PER_RAY
            } else {
                n.clamp(1, max_chunk) as u64
            };
            let mut next = 0;
            let mut i = 0;
            while i < steps.len() {
                let s = steps[i];
                assert_eq!(s.ray_first, next);
                assert!(s.groups <= max_groups && s.groups == s.ray_count.div_ceil(64));
                assert!(s.ray_count as u64 * per_ray <= budget.max(64 * per_ray));
                let mut cs = Vec::new();
                while i < steps.len() && steps[i].ray_first == s.ray_first {
                    assert_eq!(steps[i].first_chunk, cs.is_empty());
                    cs.push(steps[i].chunk);
                    i += 1;
                }
                assert!(steps[i - 1].last_chunk);
                if bvh {
                    assert_eq!(cs, [Chunk { first: 0, count: n }]);
                } else {
                    tile_the_list(n, max_chunk, &cs);
                }
                next += s.ray_count;
            }
            assert_eq!(next, count);
        }
    }

    #[test]
    fn split_respects_the_budget_and_keeps_order() {
        let p = Plan::brute(100, 100, 1000, 100, 1 << 20);
        for budget in [1, 10_000, 1 << 20, u64::MAX] {
            let ranges = p.split(budget);
            let mut next = 0;
            for r in &ranges {
                assert_eq!(r.start, next);
                assert!(r.end > r.start);
                let tests: u64 = p.dispatches[r.clone()].iter().map(|d| d.tests).sum();
                assert!(r.len() == 1 || tests <= budget);
                next = r.end;
            }
            assert_eq!(next, p.dispatch_count());
        }
    }
}
