//! [`Tested`]: what a lab pass tests, a product [`Method`] or a lab [`Candidate`], with its
//! CPU mirror. The count pass ([`crate::lab::count::RayCounter`], through the
//! [`Intersector`]), its CPU twin ([`super::count_cpu()`]) and the stability suite take
//! either, so the candidates are scored by the same code as the methods.

use glam::Vec3;

use super::{candidates, intersect, Arith, Isect, TriInput};
use crate::lab::candidates::Candidate;
use crate::methods::Method;
use crate::shaders::Intersector;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Tested {
    Method(Method),
    Candidate(Candidate),
}

impl From<Method> for Tested {
    fn from(m: Method) -> Tested {
        Tested::Method(m)
    }
}

impl From<Candidate> for Tested {
    fn from(c: Candidate) -> Tested {
        Tested::Candidate(c)
    }
}

/// An intersector's product method or candidate, by its name (names are unique across both:
/// tests/gpu/candidates.rs). Every `Intersector` is made from one of the two, so one matches.
impl From<Intersector> for Tested {
    fn from(x: Intersector) -> Tested {
        match Method::from_name(x.name()) {
            Some(m) => Tested::Method(m),
            None => Tested::Candidate(
                Candidate::from_name(x.name())
                    .expect("every Intersector is a product method or a lab candidate"),
            ),
        }
    }
}

impl From<Tested> for Intersector {
    fn from(t: Tested) -> Intersector {
        t.intersector()
    }
}

impl Tested {
    pub fn name(self) -> &'static str {
        self.intersector().name()
    }

    pub fn intersector(self) -> Intersector {
        match self {
            Tested::Method(m) => m.into(),
            Tested::Candidate(c) => c.intersector(),
        }
    }

    /// The product method whose scene upload (per-triangle data) this reads.
    pub fn data_method(self) -> Method {
        self.intersector().data_method()
    }

    /// Whether only front faces count (the culling method).
    pub fn culls(self) -> bool {
        self == Tested::Method(Method::Mt97Cull)
    }

    /// The CPU mirror of its WGSL test, rounding as `A` says.
    pub fn mirror<A: Arith>(self, orig: Vec3, dir: Vec3, tri: &TriInput) -> Option<Isect> {
        let (a, b, c) = (tri.a, tri.b, tri.c);
        match self {
            Tested::Method(m) => intersect::<A>(m, orig, dir, tri),
            Tested::Candidate(Candidate::MtNoScale) => {
                candidates::mt_noscale::<A>(orig, dir, a, b, c)
            }
            Tested::Candidate(Candidate::MtRelEps) => {
                candidates::mt_rel_eps::<A>(orig, dir, a, b, c)
            }
            Tested::Candidate(Candidate::MtWide) => candidates::mt_wide::<A>(orig, dir, a, b, c),
        }
    }
}
