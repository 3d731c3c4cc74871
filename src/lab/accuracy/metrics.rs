//! The accuracy figures of one method on one set of rays, scored against the exact reference
//! ([`measure`] into [`Metrics`]), and how two runs of a method agree ray by ray
//! ([`Agreement`]).

use super::exact::{crossings, ExactHit};
use crate::frame::MISS_ID;
use crate::lab::count::CountOut;

/// p50, p99 and max of a sample (zeros where it is empty).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Dist {
    pub p50: f64,
    pub p99: f64,
    pub max: f64,
    pub n: usize,
}

impl Dist {
    pub fn of(mut v: Vec<f64>) -> Dist {
        if v.is_empty() {
            return Dist::default();
        }
        v.sort_by(f64::total_cmp);
        let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
        Dist {
            p50: q(0.5),
            p99: q(0.99),
            max: *v.last().unwrap(),
            n: v.len(),
        }
    }
}

/// One method's figures on one set of rays.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Metrics {
    pub rays: usize,
    /// Rays left out of the hole and double-hit counts because two of their reference
    /// crossings lie within 1e-4·t of each other: the ray grazes a silhouette edge, entering
    /// and leaving at almost one point, and any f32 rounding may turn that into a miss.
    pub silhouette: usize,
    /// Rays the reference says hit something.
    pub ref_hit_rays: usize,
    /// Rays where the method reports fewer triangles than the reference has crossings, or
    /// no hit at all where the reference has one.
    pub holes: usize,
    /// Rays the reference says miss everything that the method reports a hit on.
    pub false_hits: usize,
    /// Rays where the method reports more triangles than the reference has crossings.
    pub double_hits: usize,
    /// Rays whose nearest hit is a triangle the reference does not hit (mostly the edge
    /// neighbour of the right one); t errors are then taken against the nearest crossing.
    pub other_triangle: usize,
    /// Tests that returned a hit with non-finite t, u or v (must be 0).
    pub nonfinite: u64,
    pub t_rel: Dist,
    pub t_ulps: Dist,
    pub t_abs: Dist,
    pub uv_abs: Dist,
}

impl Metrics {
    pub fn hole_rate(&self) -> f64 {
        self.holes as f64 / self.ref_hit_rays.max(1) as f64
    }
    pub fn double_hit_rate(&self) -> f64 {
        self.double_hits as f64 / self.ref_hit_rays.max(1) as f64
    }
}

/// The f32 ulp at |x|.
pub fn ulp(x: f64) -> f64 {
    let x = (x.abs() as f32).max(f32::MIN_POSITIVE);
    (f32::from_bits(x.to_bits() + 1) - x) as f64
}

/// Scores `out` (one per ray) against the exact reference `exact` (one hit list per ray).
/// With `cull`, only the reference's front-face hits count (for culling methods).
pub fn measure(out: &[CountOut], exact: &[Vec<ExactHit>], cull: bool) -> Metrics {
    let mut m = Metrics {
        rays: out.len(),
        ..Default::default()
    };
    let (mut t_rel, mut t_ulps, mut t_abs, mut uv) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (o, ex) in out.iter().zip(exact) {
        m.nonfinite += o.nonfinite as u64;
        let ex: Vec<ExactHit> = ex.iter().copied().filter(|h| !cull || h.front).collect();
        let cross = crossings(&ex);
        let hit = o.id != MISS_ID;
        if cross == 0 {
            m.false_hits += usize::from(hit);
            continue;
        }
        m.ref_hit_rays += 1;
        let mut ts: Vec<f64> = ex.iter().map(|h| h.t).collect();
        ts.sort_by(f64::total_cmp);
        let silhouette = ts
            .windows(2)
            .any(|w| w[1] - w[0] > 1e-9 * w[1].abs() && w[1] - w[0] < 1e-4 * w[1].abs());
        if silhouette {
            m.silhouette += 1;
        } else if !hit || (o.count as usize) < cross {
            m.holes += 1;
        } else if o.count as usize > cross {
            m.double_hits += 1;
        }
        if hit {
            let (t_ref, uv_ref) = match ex.iter().find(|h| h.id == o.id) {
                Some(h) => (h.t, Some((h.u, h.v))),
                None => {
                    m.other_triangle += 1;
                    (ts[0], None)
                }
            };
            let e = (o.t as f64 - t_ref).abs();
            t_abs.push(e);
            t_rel.push(e / t_ref.abs().max(1e-30));
            t_ulps.push(e / ulp(t_ref));
            if let Some((u, v)) = uv_ref {
                uv.push((o.u as f64 - u).abs().max((o.v as f64 - v).abs()));
            }
        }
    }
    m.t_rel = Dist::of(t_rel);
    m.t_ulps = Dist::of(t_ulps);
    m.t_abs = Dist::of(t_abs);
    m.uv_abs = Dist::of(uv);
    m
}

/// How two runs of the same method compare, ray by ray.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Agreement {
    pub rays: usize,
    /// Same nearest id and count.
    pub classification: usize,
    /// Same id and count and bit-identical t, u, v.
    pub bitwise: usize,
}

impl Agreement {
    pub fn of(x: &[CountOut], y: &[CountOut]) -> Agreement {
        let mut a = Agreement {
            rays: x.len(),
            ..Default::default()
        };
        for (p, q) in x.iter().zip(y) {
            if p.id == q.id && p.count == q.count {
                a.classification += 1;
                if p.t.to_bits() == q.t.to_bits()
                    && p.u.to_bits() == q.u.to_bits()
                    && p.v.to_bits() == q.v.to_bits()
                {
                    a.bitwise += 1;
                }
            }
        }
        a
    }
    pub fn classification_rate(&self) -> f64 {
        self.classification as f64 / self.rays.max(1) as f64
    }
    pub fn bitwise_rate(&self) -> f64 {
        self.bitwise as f64 / self.rays.max(1) as f64
    }
}
