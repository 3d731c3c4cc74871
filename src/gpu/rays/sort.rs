//! Reordering a host ray batch before its upload ([`RaySort`]), so that neighbouring
//! invocations (and the rays of one workgroup) walk mostly the same BVH nodes, then scattering
//! the hits back to the caller's order.
//!
//! The key groups rays likely to visit the same nodes: the direction's octant first (rays of
//! one octant visit children in the same near-far order), then a 6-D Morton code of the origin
//! (in the box of the batch's origins) and of the unit direction, 10 bits per coordinate. Every
//! ray is cast on its own, so the order changes no answer, only which rays share a cache line
//! and a SIMD lane group (tests/gpu/rays_sort.rs checks bit-identity on every accel).
//!
//! `Auto` sorts when sorting makes neighbours more alike than they already are: the batch's
//! *coherence* is the mean number of leading bits that adjacent keys share, in the caller's
//! order. Sorted, `n` keys share about `log2(n)` leading bits with their neighbours (the
//! first `log2(n)` bits of a sorted sequence of `n` well-spread keys change between
//! neighbours only at the boundaries of a `n`-way split), so `Auto` sorts when the input's
//! coherence is below `log2(n)`: an image's primary rays (one origin, directions a pixel apart)
//! share far more and are left alone, random rays share almost none and are sorted. The
//! measurement behind sorting at all is `tuvcast bench rays` (docs/rays.md, "Speed").

use rayon::prelude::*;

use super::RayDesc;
pub use crate::gpu::pass::RaySort;

/// Bits per coordinate of the Morton code: 6 coordinates × 10 bits + 3 octant bits = 63.
const BITS: u32 = 10;
/// The key's used bits (the top one is always 0).
const KEY_BITS: u32 = 3 + 6 * BITS;

/// Spreads the low [`BITS`] bits of `x` so that bit `i` lands on bit `6 i`.
fn spread6(x: u32) -> u64 {
    (0..BITS).fold(0u64, |acc, i| acc | (((x >> i) & 1) as u64) << (6 * i))
}

/// `v` in `[lo, lo + extent]` quantised to `0..2^BITS` (a degenerate extent maps to 0).
fn quantise(v: f32, lo: f32, inv_extent: f32) -> u32 {
    let max = ((1u32 << BITS) - 1) as f32;
    ((v - lo) * inv_extent * max).clamp(0.0, max) as u32
}

/// The box of the finite origins of `rays`: (lower corner, 1 / extent per axis, 0 where flat).
fn origin_box(rays: &[RayDesc]) -> ([f32; 3], [f32; 3]) {
    let (lo, hi) = rays
        .par_iter()
        .filter(|r| r.origin.iter().all(|x| x.is_finite()))
        .map(|r| (r.origin, r.origin))
        .reduce(
            || ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]),
            |(a, b), (c, d)| {
                (
                    std::array::from_fn(|k| a[k].min(c[k])),
                    std::array::from_fn(|k| b[k].max(d[k])),
                )
            },
        );
    let inv = std::array::from_fn(|k| {
        let e = hi[k] - lo[k];
        if e > 0.0 && e.is_finite() {
            1.0 / e
        } else {
            0.0
        }
    });
    (lo, inv)
}

/// One ray's key (invalid rays last: `u64::MAX`).
fn key(r: &RayDesc, lo: [f32; 3], inv: [f32; 3]) -> u64 {
    if r.is_invalid() {
        return u64::MAX;
    }
    let d = r.dir;
    // Normalised by the largest component first, as the shaders do, so no overflow.
    let m = d.iter().fold(0f32, |a, x| a.max(x.abs()));
    let u = d.map(|x| x / m);
    let len = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
    let octant = (0..3).fold(0u64, |acc, k| acc | u64::from(u[k] < 0.0) << k);
    let mut code = 0u64;
    for k in 0..3 {
        // Origins: most significant within each bit level; then directions in [-1, 1].
        let o = quantise(r.origin[k], lo[k], inv[k]);
        let dq = quantise(u[k] / len, -1.0, 0.5);
        code |= spread6(o) << (5 - k);
        code |= spread6(dq) << (2 - k);
    }
    octant << (6 * BITS) | code
}

/// Every ray's sort key.
pub fn sort_keys(rays: &[RayDesc]) -> Vec<u64> {
    let (lo, inv) = origin_box(rays);
    rays.par_iter().map(|r| key(r, lo, inv)).collect()
}

/// The mean number of leading key bits adjacent rays share, in this order (0 to
/// [`KEY_BITS`]; a batch of one ray is fully coherent).
pub fn coherence(keys: &[u64]) -> f64 {
    if keys.len() < 2 {
        return KEY_BITS as f64;
    }
    let shared: u64 = keys
        .par_windows(2)
        .map(|w| {
            let common = (w[0] ^ w[1]).leading_zeros().saturating_sub(64 - KEY_BITS);
            u64::from(common)
        })
        .sum();
    shared as f64 / (keys.len() - 1) as f64
}

/// What `Auto` compares a batch's [`coherence`] with: the leading bits `n` sorted, well-spread
/// keys share with their neighbours, about `log2(n)`.
pub fn sorted_coherence(n: usize) -> f64 {
    (n.max(1) as f64).log2()
}

/// The order to cast `rays` in under `mode`: `None` for the caller's order, else the
/// permutation (`order[i]` = the caller's index of the `i`-th ray cast).
pub fn cast_order(rays: &[RayDesc], mode: RaySort) -> Option<Vec<u32>> {
    if mode == RaySort::Off || rays.len() < 2 {
        return None;
    }
    let keys = sort_keys(rays);
    if mode == RaySort::Auto && coherence(&keys) >= sorted_coherence(rays.len()) {
        return None;
    }
    let mut order: Vec<u32> = (0..rays.len() as u32).collect();
    // By key, ties by index: one order for one input, whatever the sort's internals.
    order.par_sort_unstable_by_key(|&i| (keys[i as usize], i));
    Some(order)
}

/// `rays` in `order`.
pub fn gather(rays: &[RayDesc], order: &[u32]) -> Vec<RayDesc> {
    order.par_iter().map(|&i| rays[i as usize]).collect()
}

/// `cast` (one result per ray of `order`) back in the caller's order.
pub fn scatter<T: Copy + Default + Send + Sync>(cast: &[T], order: &[u32]) -> Vec<T> {
    let mut out = vec![T::default(); cast.len()];
    for (&i, h) in order.iter().zip(cast) {
        out[i as usize] = *h;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::procedural::SplitMix64;

    fn random_rays(n: usize, seed: u64) -> Vec<RayDesc> {
        let mut g = SplitMix64(seed);
        let mut f = || g.next_f32() * 2.0 - 1.0;
        (0..n)
            .map(|_| RayDesc::new([f(), f(), f()], [f(), f(), f()]))
            .collect()
    }

    #[test]
    fn octants_lead_the_key() {
        let lo = [0.0; 3];
        let inv = [1.0; 3];
        let k = |d| key(&RayDesc::new([0.5; 3], d), lo, inv) >> (6 * BITS);
        assert_eq!(k([1.0, 1.0, 1.0]), 0);
        assert_eq!(k([-1.0, 1.0, 1.0]), 1);
        assert_eq!(k([1.0, 1.0, -1.0]), 4);
        let bad = RayDesc::new([0.5; 3], [0.0; 3]);
        assert_eq!(key(&bad, lo, inv), u64::MAX, "invalid rays go last");
    }

    #[test]
    fn spread_interleaves_every_sixth_bit() {
        assert_eq!(spread6(0b1011), 1 | 1 << 6 | 1 << 18);
        assert_eq!(spread6(1023).count_ones(), 10);
        const { assert!(KEY_BITS < 64) };
    }

    #[test]
    fn gather_then_scatter_is_the_identity() {
        let rays = random_rays(1000, 7);
        let order = cast_order(&rays, RaySort::On).unwrap();
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..1000).collect::<Vec<u32>>(), "a permutation");
        let back = scatter(&gather(&rays, &order), &order);
        assert_eq!(back, rays);
    }

    #[test]
    fn auto_sorts_random_rays_and_leaves_coherent_ones() {
        let rays = random_rays(1 << 14, 3);
        let keys = sort_keys(&rays);
        assert!(coherence(&keys) < 2.0, "{}", coherence(&keys));
        assert!(cast_order(&rays, RaySort::Auto).is_some());
        // Primary rays: one origin, directions a pixel apart, row by row.
        let (w, h) = (128, 128);
        let primary: Vec<RayDesc> = (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as f32 / w as f32, (i / w) as f32 / h as f32);
                RayDesc::new([0.0, 0.0, 3.0], [x - 0.5, y - 0.5, -1.0])
            })
            .collect();
        let c = coherence(&sort_keys(&primary));
        assert!(c >= sorted_coherence(primary.len()), "{c}");
        assert!(cast_order(&primary, RaySort::Auto).is_none());
        assert!(cast_order(&primary, RaySort::On).is_some());
        assert!(cast_order(&rays, RaySort::Off).is_none());
        // Sorted, random rays reach about the log2(n) the rule expects.
        let mut sorted = keys.clone();
        sorted.sort_unstable();
        let s = coherence(&sorted);
        assert!((s - sorted_coherence(rays.len())).abs() < 3.0, "{s}");
    }
}
