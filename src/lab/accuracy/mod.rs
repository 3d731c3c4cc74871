//! The exact reference and the accuracy metrics of the intersection methods: [`exact`] (the
//! reference), [`metrics`] (the figures), [`fma_probe`] (what the device does with FMAs).
//!
//! The reference takes the f32 rays and vertices the GPU receives as exact inputs. Inside or
//! outside is decided with exact predicates (the `robust` crate): the sign of
//! `d · ((P − o) × (Q − o))` for each edge PQ, as `orient3d(d, P − o, Q − o, 0)` (the f64
//! differences of f32 values are exact while their exponents lie within 29 bits of each other,
//! which every suite keeps). A ray hits a triangle where the three signs agree, zeros counting
//! as inside (so a ray through a shared edge hits both neighbours, and through a shared vertex
//! all of them); a zero-area triangle, or a ray in the triangle's plane, never hits. Whether
//! t > 0 is exact too (`orient3d(A, B, C, o)`); t, u and v themselves come from f64.
//!
//! Per method ([`Metrics`]): holes (the method reports fewer triangles than the reference has
//! surface crossings, or misses a ray the reference hits), false hits, double hits (more than
//! one triangle reported for one crossing), t relative error and (u, v) absolute error (p50,
//! p99, max; t also in f32 ulps), and non-finite outputs.

pub mod exact;
pub mod fma_probe;
pub mod metrics;

pub use exact::{crossings, exact_all, exact_hits, ExactHit};
pub use fma_probe::{probe_fma, FmaReport};
pub use metrics::{measure, ulp, Agreement, Dist, Metrics};

use glam::{DVec3, Vec3};

use crate::lab::count::Ray32;

/// Convenience: f32 ray from f64 origin and target (direction normalised in f64, rounded).
pub fn ray_to(orig: DVec3, target: DVec3) -> Ray32 {
    Ray32 {
        orig: orig.as_vec3(),
        dir: (target - orig).normalize().as_vec3(),
    }
}

/// Convenience: an f32 ray from f32 parts.
pub fn ray(orig: Vec3, dir: Vec3) -> Ray32 {
    Ray32 { orig, dir }
}
