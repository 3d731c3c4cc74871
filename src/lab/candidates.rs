//! The default method's candidates of issue 10 that lost: lab intersectors, not product
//! [`Method`]s. Each is `mt`'s arithmetic (shaders/mt.wgsl, composed first) with another
//! acceptance, in `shaders/lab/`; they plug into the passes through the same `intersect()`
//! contract ([`Intersector`]), so `tuvcast bench candidates` and tests/gpu/candidates.rs run
//! them through the default path (the BVH) next to `mt` and `mt97`. Their CPU mirrors are in
//! [`crate::lab::mirror::candidates`].

use crate::methods::Method;
use crate::shaders::{self, Intersector};

/// Candidate A: `shaders/lab/mt_noscale.wgsl`.
pub const MT_NOSCALE: &str = include_str!("../../shaders/lab/mt_noscale.wgsl");
/// Candidate B: `shaders/lab/mt_rel_eps.wgsl`.
pub const MT_REL_EPS: &str = include_str!("../../shaders/lab/mt_rel_eps.wgsl");
/// Candidate C: `shaders/lab/mt_wide.wgsl`.
pub const MT_WIDE: &str = include_str!("../../shaders/lab/mt_wide.wgsl");

/// A lab candidate for the default method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Candidate {
    /// A: MT97's arithmetic with `det != 0` and inclusive bounds, no normalisation. Fails the
    /// 2^-40 end of the scale sweep: t's numerator (∝ length³) is subnormal there.
    MtNoScale,
    /// B: `mt` with `|det| > 2^-20·max|e1|·max|e2|` in mt's normalised frame: an angle
    /// threshold, refusing grazing hits.
    MtRelEps,
    /// C: `mt` with the barycentric bounds widened by 2^-20: neighbours overlap, so the
    /// nearest hit at a shared edge can be the other triangle.
    MtWide,
}

impl Candidate {
    pub const ALL: &'static [Candidate] =
        &[Candidate::MtNoScale, Candidate::MtRelEps, Candidate::MtWide];

    pub fn name(self) -> &'static str {
        self.intersector().name()
    }

    /// The letter the docs use (docs/methods.md, "The default").
    pub fn letter(self) -> char {
        match self {
            Candidate::MtNoScale => 'A',
            Candidate::MtRelEps => 'B',
            Candidate::MtWide => 'C',
        }
    }

    pub fn from_name(s: &str) -> Option<Candidate> {
        Candidate::ALL.iter().copied().find(|c| c.name() == s)
    }

    /// What it refuses, in words.
    pub fn refuses(self) -> &'static str {
        match self {
            Candidate::MtNoScale | Candidate::MtWide => "det == 0",
            Candidate::MtRelEps => "|det| <= 2^-20·max|e1|·max|e2| (normalised frame)",
        }
    }

    /// Its WGSL for the passes: shaders/mt.wgsl, then its own file. Each reads no per-triangle
    /// data (the scene is uploaded as for [`Method::Mt`]) and needs no device feature.
    pub fn intersector(self) -> Intersector {
        const A: &[&str] = &[shaders::MT, MT_NOSCALE];
        const B: &[&str] = &[shaders::MT, MT_REL_EPS];
        const C: &[&str] = &[shaders::MT, MT_WIDE];
        let (name, files, call) = match self {
            Candidate::MtNoScale => ("mt-noscale", A, "intersect_mt_noscale(orig, dir, a, b, c)"),
            Candidate::MtRelEps => ("mt-rel-eps", B, "intersect_mt_rel_eps(orig, dir, a, b, c)"),
            Candidate::MtWide => ("mt-wide", C, "intersect_mt_wide(orig, dir, a, b, c)"),
        };
        Intersector::lab(name, files, call, Method::Mt)
    }
}

impl From<Candidate> for Intersector {
    fn from(c: Candidate) -> Intersector {
        c.intersector()
    }
}

/// Every composed module of every candidate (`entry+name`), for the naga tests.
pub fn all_modules() -> Vec<(String, String)> {
    Candidate::ALL
        .iter()
        .flat_map(|c| shaders::modules_of(*c))
        .collect()
}
