//! The CPU form of the wide walk (shaders/wide_walk.wgsl), step for step: a stack of (child,
//! entry distance); at a wide node the four dequantized boxes are tested, the hit children
//! ordered near first, the nearest entered and the others pushed far first; a popped child is
//! skipped when its entry distance is already beyond the nearest hit. Its answers are the
//! brute-force loop's, bit for bit (tests/cpu/wide.rs), which is what the GPU kernel is then
//! held to against the plain list.

use glam::Vec3;

use super::bvh::{Bvh, LeafRay, TraversalStats, MAX_STACK};
use super::ray_box::{overlaps, RayBox};
use super::wide::{wide_box, wide_child, WideBvh, WideChild, WIDE};
use super::{Hit, TriangleTest};

/// Entries of the wide walk's stack: at most three pending siblings per wide level
/// (mirrored as `WIDE_STACK` in the WGSL).
pub const WIDE_STACK: usize = 3 * MAX_STACK;

impl WideBvh {
    /// The nearest hit with `t_min < t < t_max` of the ray `(origin, dir)`, ties to the lower
    /// original id, walking this wide tree over `bvh`'s triangles (the BVH it was collapsed
    /// from); adds the work to `stats` (a wide node entered counts one node and its children's
    /// boxes).
    pub fn intersect_counted(
        &self,
        bvh: &Bvh,
        positions: &[Vec3],
        (origin, dir): (Vec3, Vec3),
        (t_min, t_max): (f32, f32),
        test: impl TriangleTest,
        stats: &mut TraversalStats,
    ) -> Option<Hit> {
        let ray = RayBox::new(origin, dir, bvh.scene_scale());
        let leaf_ray = LeafRay {
            positions,
            origin,
            dir,
            t_min,
            t_max,
        };
        let mut best: Option<Hit> = None;
        let mut t_best = t_max;
        let mut stack = [(WideChild::Inner(0), 0f32); WIDE_STACK];
        let mut sp = 0usize;
        let mut cur = Some(WideChild::Inner(0));
        loop {
            let c = match cur.take() {
                Some(c) => c,
                None => {
                    if sp == 0 {
                        return best;
                    }
                    sp -= 1;
                    let (c, entry) = stack[sp];
                    // `<=` keeps ties (a tie at t_best with a smaller id must be seen).
                    if entry > t_best {
                        continue;
                    }
                    c
                }
            };
            stats.nodes_visited += 1;
            match c {
                WideChild::Leaf { first, count } => {
                    let leaf = first as usize..(first + count) as usize;
                    if let Some(h) = bvh.test_leaf(&leaf_ray, leaf, &test, best, stats) {
                        best = Some(h);
                        t_best = h.t;
                    }
                }
                WideChild::Inner(i) => {
                    let n = &self.nodes()[i as usize];
                    let mut hits: Vec<(WideChild, f32)> = Vec::with_capacity(WIDE);
                    for j in 0..WIDE {
                        let Some(child) = wide_child(n, j) else {
                            continue;
                        };
                        stats.boxes_tested += 1;
                        let (lo, hi) = wide_box(n, j);
                        let (tn, tf) = ray.interval(lo, hi);
                        if overlaps(tn, tf, t_min, t_best) {
                            hits.push((child, tn));
                        }
                    }
                    // Near first; the order among equal distances does not change the answer.
                    hits.sort_by(|a, b| a.1.total_cmp(&b.1));
                    if let Some((&(near, _), rest)) = hits.split_first() {
                        cur = Some(near);
                        for &e in rest.iter().rev() {
                            stack[sp] = e;
                            sp += 1;
                        }
                    }
                }
            }
        }
    }
}
