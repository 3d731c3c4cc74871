//! The ray/box slab test, in f32, exactly as the WGSL traversal evaluates it.
//!
//! The BVH may skip a box only when no triangle inside it can be accepted by the brute-force
//! loop. An exact slab test is not enough for that, for two reasons:
//!
//! 1. The slab arithmetic itself rounds. pbrt's bound covers it: each slab distance
//!    `(bound − o) · (1/d)` is off by at most γ(3) relative, so widening the final interval by
//!    2·γ(3) on each end ([`GAMMA3_2`]) makes it contain the exact one.
//! 2. The triangle test rounds too. A Möller–Trumbore in f32 can accept a ray that, exactly,
//!    passes a hair outside the triangle (a shared edge, a vertex), and report a `t` a few ulps
//!    before the box's entry distance. Where the edge lies in a face of the box (axis-aligned
//!    geometry: grids, walls, cubes) such a ray misses the exact box, and with a ray nearly
//!    parallel to that face no relative widening of `t` helps. So the box is also widened *in
//!    space*, by `δ = PAD_REL · (max|origin| + scene_scale)` on every side, where
//!    `scene_scale` is the largest coordinate magnitude of the geometry. A test's rounding
//!    error is a few ulps of the coordinates it subtracts (`origin − A`, `B − A`), which is
//!    far below δ (2^-14 ≈ 6e-5 relative, about 1000 ulps). Only at extreme grazing angles,
//!    where the test's error grows like 1/cos of the incidence angle, could it outgrow δ.
//!
//! Zero direction components: instead of `1/0 = ∞` (and `0·∞ = NaN` for an origin on a slab
//! plane, which WGSL does not define), components smaller than [`DIR_MIN`] are replaced by
//! ±[`DIR_MIN`]. The ray then drifts by at most `DIR_MIN·t` across that axis, far inside δ for
//! any real scene, and every quantity stays finite (for coordinates below ~2^60).
//! The box's own bounds need no rounding: they are min/max of the f32 vertices, which is exact.
//!
//! Scale: no constant here has a length unit. δ is relative to the origin and the scene
//! (scaling both by 2^k scales δ, and `pad_t`, by 2^k exactly), γ(3) is relative to t, and
//! [`DIR_MIN`] applies to the unit direction, which scaling does not change. So a scene and
//! its camera scaled by a power of two visit the same boxes (tests/gpu/scale_sweep.rs).

use glam::Vec3;

use super::bvh::BvhNode;

/// Smallest direction component magnitude used for the reciprocal (2^-60).
pub const DIR_MIN: f32 = 1.0 / (1u64 << 60) as f32;
/// Spatial widening of every box, relative to `max|origin| + scene_scale` (2^-14).
pub const PAD_REL: f32 = 1.0 / 16384.0;
/// 2·γ(3), with γ(n) = n·u / (1 − n·u) and u = 2^-24 (pbrt's conservative slab widening).
pub const GAMMA3_2: f32 = 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);

/// Per-ray values for the slab test, computed once per ray.
#[derive(Clone, Copy, Debug)]
pub struct RayBox {
    pub origin: Vec3,
    /// `1 / d`, with tiny components of `d` replaced by ±[`DIR_MIN`].
    pub inv_dir: Vec3,
    /// The spatial widening δ expressed per axis in `t`: `δ · |inv_dir|`.
    pub pad_t: Vec3,
}

impl RayBox {
    pub fn new(origin: Vec3, dir: Vec3, scene_scale: f32) -> Self {
        // `c < 0` rather than copysign: WGSL has no copysign, and −0 must go the same way on
        // both sides (to +DIR_MIN).
        let d = dir.map(|c| {
            if c.abs() >= DIR_MIN {
                c
            } else if c < 0.0 {
                -DIR_MIN
            } else {
                DIR_MIN
            }
        });
        let inv_dir = d.recip();
        let delta = PAD_REL * (origin.abs().max_element() + scene_scale);
        RayBox {
            origin,
            inv_dir,
            pad_t: inv_dir.abs() * delta,
        }
    }

    /// The widened entry and exit distances `(t_near, t_far)` of the box. Empty when
    /// `t_near > t_far`.
    #[inline]
    pub fn interval(&self, min: Vec3, max: Vec3) -> (f32, f32) {
        let t0 = (min - self.origin) * self.inv_dir;
        let t1 = (max - self.origin) * self.inv_dir;
        let near = t0.min(t1) - self.pad_t;
        let far = t0.max(t1) + self.pad_t;
        let tn = near.max_element();
        let tf = far.min_element();
        // Scale rather than add |t|·γ: ∞ − ∞ would be NaN, ∞ · (1 ± γ) is not.
        let tn = tn
            * if tn >= 0.0 {
                1.0 - GAMMA3_2
            } else {
                1.0 + GAMMA3_2
            };
        let tf = tf
            * if tf >= 0.0 {
                1.0 + GAMMA3_2
            } else {
                1.0 - GAMMA3_2
            };
        (tn, tf)
    }

    #[inline]
    pub fn node_interval(&self, node: &BvhNode) -> (f32, f32) {
        self.interval(Vec3::from(node.aabb_min), Vec3::from(node.aabb_max))
    }
}

/// Whether a widened interval can hold an accepted hit: non-empty, and overlapping
/// `[t_min, t_max]` with both ends included (a tie at `t_max` must still be visited).
#[inline]
pub fn overlaps(t_near: f32, t_far: f32, t_min: f32, t_max: f32) -> bool {
    t_near <= t_far && t_far >= t_min && t_near <= t_max
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constants() {
        assert_eq!(DIR_MIN, 2f32.powi(-60));
        assert_eq!(PAD_REL, 2f32.powi(-14));
        let u = 2f64.powi(-24);
        let g3 = 3.0 * u / (1.0 - 3.0 * u);
        assert!(((GAMMA3_2 as f64) - 2.0 * g3).abs() < 1e-12);
    }

    #[test]
    fn zero_direction_components_stay_finite() {
        // Origin on the box's planes, direction along one axis only.
        let r = RayBox::new(Vec3::new(1.0, 0.0, -5.0), Vec3::new(0.0, 0.0, 1.0), 1.0);
        let (tn, tf) = r.interval(Vec3::new(0.0, -1.0, 0.0), Vec3::new(1.0, 0.0, 0.0));
        assert!(tn.is_finite() && tf.is_finite());
        assert!(overlaps(tn, tf, 0.0, f32::INFINITY));
        assert!(tn <= 5.0 && tf >= 5.0);
        // Same, negative zero.
        let r = RayBox::new(Vec3::new(1.0, 0.0, -5.0), Vec3::new(-0.0, -0.0, 1.0), 1.0);
        let (tn, tf) = r.interval(Vec3::new(0.0, -1.0, 0.0), Vec3::new(1.0, 0.0, 0.0));
        assert!(overlaps(tn, tf, 0.0, f32::INFINITY));
        // Beside the box, parallel: a miss.
        let r = RayBox::new(Vec3::new(1.5, 0.0, -5.0), Vec3::new(0.0, 0.0, 1.0), 1.0);
        let (tn, tf) = r.interval(Vec3::new(0.0, -1.0, 0.0), Vec3::new(1.0, 0.0, 0.0));
        assert!(!overlaps(tn, tf, 0.0, f32::INFINITY));
    }

    #[test]
    fn flat_box_is_hit() {
        // A zero-thickness box (one axis-aligned triangle) seen face on.
        let r = RayBox::new(Vec3::new(0.3, 0.3, 2.0), Vec3::new(0.0, 0.0, -1.0), 1.0);
        let (tn, tf) = r.interval(Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 1.0, 0.0));
        assert!(overlaps(tn, tf, 0.0, 2.0));
        assert!(tn <= 2.0 && tf >= 2.0);
    }
}
