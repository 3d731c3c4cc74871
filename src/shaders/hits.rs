//! The all-hits query modules (any hit, count, fill): one walk, many visitors. Each module is
//! a walk (the triangle list's chunked loop, or the stackless BVH walk over one or two levels)
//! composed with one query's visitor file, whose `found` the walk calls for every accepted hit
//! (see `shaders/hits_common.wgsl`). The host side: [`crate::gpu::rays::hits`].

use super::compose::{compose_traced, Traversal};
use super::sources::*;
use super::Intersector;

/// An all-hits query: what its visitor does with each accepted hit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum HitsKind {
    /// Whether any hit lies in range: the first ends the walk (`hits_any.wgsl`).
    Any,
    /// How many hits lie in range (`hits_count.wgsl`).
    Count,
    /// Every hit in range written into the ray's segment of a list (`hits_fill.wgsl`).
    Fill,
}

impl HitsKind {
    pub const ALL: [HitsKind; 3] = [HitsKind::Any, HitsKind::Count, HitsKind::Fill];

    pub fn name(self) -> &'static str {
        match self {
            HitsKind::Any => "any",
            HitsKind::Count => "count",
            HitsKind::Fill => "fill",
        }
    }

    /// The visitor's files (the fill also bisects the instance table).
    fn visitor(self) -> &'static [&'static str] {
        match self {
            HitsKind::Any => &[HITS_ANY],
            HitsKind::Count => &[HITS_COUNT],
            HitsKind::Fill => &[LIST_HIT, INSTANCE_OF, HITS_FILL],
        }
    }
}

/// The entry point of a query module over `traversal`: `hits_list` for the list, `hits_bvh`
/// for one or two levels.
pub fn hits_entry(traversal: Traversal) -> &'static str {
    match traversal {
        Traversal::List => "hits_list",
        Traversal::Bvh | Traversal::TwoLevel => "hits_bvh",
    }
}

/// The full WGSL of query `kind` over `traversal` for `method`.
pub fn hits_module(method: impl Into<Intersector>, kind: HitsKind, traversal: Traversal) -> String {
    let query = [&[RAY_SETUP, HITS_COMMON][..], kind.visitor()].concat();
    let parts: Vec<&str> = match traversal {
        Traversal::List => [&query[..], &[HITS_LIST]].concat(),
        Traversal::Bvh => [&[BVH_RESUME][..], &query, &[HITS_BVH]].concat(),
        Traversal::TwoLevel => [&[TLAS_RESUME][..], &query, &[HITS_BVH]].concat(),
    };
    compose_traced(method, traversal, &parts.join("\n"))
}

/// The list sort's module (entry point `sort_round`), self-contained: no method, no scene.
pub fn hits_sort_module() -> String {
    format!("{LIST_HIT}\n{HITS_SORT}")
}

/// Every query module of `method`, labelled `hits_<kind>_<list|bvh|tlas>+<method>`, for the
/// validation tests ([`super::modules_of`]).
pub fn hits_modules_of(method: Intersector) -> Vec<(String, String)> {
    let walks = [
        ("list", Traversal::List),
        ("bvh", Traversal::Bvh),
        ("tlas", Traversal::TwoLevel),
    ];
    let mut v = Vec::new();
    for kind in HitsKind::ALL {
        for (walk, t) in walks {
            let label = format!("hits_{}_{walk}+{}", kind.name(), method.name());
            v.push((label, hits_module(method, kind, t)));
        }
    }
    v
}
