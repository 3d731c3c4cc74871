//! One method over the whole stability suite: the per-case results ([`super::CaseResult`])
//! pooled per suite and over every suite but `surface`, as the methods bench reports them.

use super::{Case, CaseResult};
use crate::lab::accuracy::{measure, ExactHit, Metrics};
use crate::lab::count::CountOut;

/// The rays and answers gathered case by case ([`Pool::add`]), then scored ([`Pool::summary`]).
#[derive(Default)]
pub struct Pool {
    /// Per suite, in first-seen order: the GPU's answers and the exact reference, ray by ray.
    suites: Vec<(String, Vec<CountOut>, Vec<Vec<ExactHit>>)>,
    far: Vec<(f64, Metrics)>,
    self_hits: usize,
    agree: usize,
    plain_bits: usize,
    fused_bits: usize,
    rays: usize,
}

/// What [`Pool::summary`] reports.
#[derive(Clone, Debug)]
pub struct Summary {
    /// Each suite's rays scored together, in first-seen order.
    pub per_suite: Vec<(String, Metrics)>,
    /// Every suite but `surface` scored together (its self-intersections are counted apart).
    pub all: Metrics,
    /// The `far` cases' GPU metrics by offset.
    pub far: Vec<(f64, Metrics)>,
    /// Suite 6: rays whose nearest hit is their start triangle.
    pub self_hits: usize,
    /// Over every ray: the GPU and the plain mirror classify alike.
    pub classification: f64,
    /// Over every ray: the GPU's answer is bit-identical to the plain / the fused mirror's.
    pub bitwise_plain: f64,
    pub bitwise_fused: f64,
}

impl Pool {
    /// Adds one case's result `r`, with the exact reference `exact` it was scored against.
    pub fn add(&mut self, case: &Case, exact: &[Vec<ExactHit>], r: CaseResult) {
        self.agree += r.gpu_vs_cpu_plain.classification;
        self.plain_bits += r.gpu_vs_cpu_plain.bitwise;
        self.fused_bits += r.gpu_vs_cpu_fused.bitwise;
        self.rays += r.gpu_vs_cpu_plain.rays;
        self.self_hits += r.self_hits;
        if case.suite == "far" {
            self.far.push((case.param, r.gpu));
        }
        match self.suites.iter_mut().find(|p| p.0 == case.suite) {
            Some(p) => {
                p.1.extend(r.gpu_out);
                p.2.extend(exact.iter().cloned());
            }
            None => self
                .suites
                .push((case.suite.to_string(), r.gpu_out, exact.to_vec())),
        }
    }

    /// Scores the pooled rays; `cull`: only front-face reference hits count.
    pub fn summary(self, cull: bool) -> Summary {
        let per_suite = self
            .suites
            .iter()
            .map(|(s, o, e)| (s.clone(), measure(o, e, cull)))
            .collect();
        let kept = || self.suites.iter().filter(|p| p.0 != "surface");
        let all_out: Vec<CountOut> = kept().flat_map(|p| p.1.iter().copied()).collect();
        let all_ex: Vec<Vec<ExactHit>> = kept().flat_map(|p| p.2.iter().cloned()).collect();
        let rate = |n: usize| n as f64 / self.rays.max(1) as f64;
        Summary {
            per_suite,
            all: measure(&all_out, &all_ex, cull),
            far: self.far.clone(),
            self_hits: self.self_hits,
            classification: rate(self.agree),
            bitwise_plain: rate(self.plain_bits),
            bitwise_fused: rate(self.fused_bits),
        }
    }
}

impl Summary {
    /// The metrics of suite `name`, if it ran.
    pub fn suite(&self, name: &str) -> Option<&Metrics> {
        self.per_suite.iter().find(|p| p.0 == name).map(|p| &p.1)
    }
}
