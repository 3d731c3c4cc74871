//! WGSL sources and their composition. One `.wgsl` per entry point under `shaders/`, shared
//! declarations in `common.wgsl`, and one file per intersection method; the host prepends the
//! shared code and the chosen method (naga has no `#include`), so each module is a single,
//! self-contained WGSL text that the naga test can validate.

/// Shared structs and helpers (`CastParams`, `Hit`, ray generation, the nearest-hit order).
pub const COMMON: &str = include_str!("../shaders/common.wgsl");
/// Brute-force cast entry point (`cast`).
pub const CAST_BRUTE: &str = include_str!("../shaders/cast_brute.wgsl");
/// BVH cast entry point (`cast_bvh`): traversal of `src/accel`'s nodes, the method in leaves.
pub const CAST_BVH: &str = include_str!("../shaders/cast_bvh.wgsl");
/// BVH cast entry point with subgroup-shared traversal (`cast_bvh_subgroup`).
pub const CAST_BVH_SUBGROUP: &str = include_str!("../shaders/cast_bvh_subgroup.wgsl");
/// The BVH traversal (`bvh_trace`) and its bindings, shared by `cast_bvh` and BVH `cast_rays`.
pub const BVH_TRAVERSE: &str = include_str!("../shaders/bvh_traverse.wgsl");
/// Resolve entry point (`resolve`): carried hits → the caller's storage textures.
pub const RESOLVE: &str = include_str!("../shaders/resolve.wgsl");
/// Ray-batch entry point (`cast_rays`): arbitrary rays from a storage buffer.
pub const CAST_RAYS: &str = include_str!("../shaders/cast_rays.wgsl");
/// Möller–Trumbore 1997.
pub const MT97: &str = include_str!("../shaders/mt97.wgsl");

/// A ray/triangle intersection method, selected when the pipeline is created.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize)]
#[non_exhaustive]
pub enum Method {
    /// Möller–Trumbore 1997, double-sided, with the paper's epsilon on the determinant.
    #[default]
    Mt97,
}

impl Method {
    pub const ALL: &'static [Method] = &[Method::Mt97];

    pub fn name(self) -> &'static str {
        match self {
            Method::Mt97 => "mt97",
        }
    }

    pub fn from_name(s: &str) -> Option<Method> {
        Method::ALL.iter().copied().find(|m| m.name() == s)
    }

    /// The method's WGSL, and the call that `intersect` forwards to.
    fn wgsl(self) -> (&'static str, &'static str) {
        match self {
            Method::Mt97 => (MT97, "intersect_mt97(orig, dir, a, b, c)"),
        }
    }

    /// GPU bytes per triangle that the method itself needs beyond the shared vertex and index
    /// buffers (its precomputation). MT97 stores nothing: "minimum storage".
    pub fn extra_bytes_per_triangle(self) -> usize {
        match self {
            Method::Mt97 => 0,
        }
    }

    /// What the method precomputes per triangle, in words.
    pub fn precomputes(self) -> &'static str {
        match self {
            Method::Mt97 => "nothing (vertices and indices only)",
        }
    }
}

/// The method's WGSL followed by the `intersect` glue every cast entry point calls.
fn method_with_glue(method: Method) -> String {
    let (src, call) = method.wgsl();
    format!(
        "{src}\nfn intersect(orig: vec3<f32>, dir: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> Isect {{\n    return {call};\n}}\n"
    )
}

/// The full WGSL of the brute-force cast module for `method`.
pub fn cast_module(method: Method) -> String {
    format!("{COMMON}\n{}{CAST_BRUTE}", method_with_glue(method))
}

/// The full WGSL of the BVH cast module for `method`: common, the BVH node layout and slab
/// test ([`crate::accel::BVH_WGSL`]), the method and its glue, then the traversal.
pub fn bvh_module(method: Method) -> String {
    format!(
        "{COMMON}\n{}\n{}{BVH_TRAVERSE}\n{CAST_BVH}",
        crate::accel::BVH_WGSL,
        method_with_glue(method)
    )
}

/// The full WGSL of the ray-batch module for `method`: common + method + `intersect` glue +
/// `cast_rays.wgsl`, composed exactly like [`cast_module`].
pub fn rays_module(method: Method) -> String {
    format!("{COMMON}\n{}{CAST_RAYS}", method_with_glue(method))
}

/// [`bvh_module`] with the subgroup-shared traversal as entry point `cast_bvh_subgroup`
/// (needs `wgpu::Features::SUBGROUP`).
pub fn bvh_subgroup_module(method: Method) -> String {
    format!(
        "{COMMON}\n{}\n{}{BVH_TRAVERSE}\n{CAST_BVH_SUBGROUP}",
        crate::accel::BVH_WGSL,
        method_with_glue(method)
    )
}

/// The pieces of `cast_rays.wgsl` that [`rays_bvh_module`] replaces: the brute-force loop's
/// call, and the hit triangle's lookup for the normal (by reordered index with a BVH).
const RAYS_BVH_EDITS: [(&str, &str); 2] = [
    (
        "best = nearest_in_range(o, dir, t_min, best, rparams.tri_first, rparams.tri_count);",
        "let traced = bvh_trace(o, dir, t_min, t_max, best);\n    best = traced.hit;",
    ),
    (
        "let tri = triangles[best.id];\n    let a = positions[tri.x].xyz;\n    let b = positions[tri.y].xyz;\n    let c = positions[tri.z].xyz;",
        "let tri = load_tri(traced.slot);\n    let a = load_pos(tri.x);\n    let b = load_pos(tri.y);\n    let c = load_pos(tri.z);",
    ),
];

/// The ray-batch module over a BVH scene: [`rays_module`] with the triangle loop replaced by
/// the BVH traversal (`bvh_traverse.wgsl`, bindings 5..11) in one dispatch per ray block.
/// Panics if `cast_rays.wgsl` no longer contains the replaced lines (the naga test sees it).
pub fn rays_bvh_module(method: Method) -> String {
    let mut body = CAST_RAYS.to_string();
    for (from, to) in RAYS_BVH_EDITS {
        assert!(
            body.contains(from),
            "cast_rays.wgsl changed: {from:?} not found"
        );
        body = body.replace(from, to);
    }
    format!(
        "{COMMON}\n{}\n{}{BVH_TRAVERSE}\n{body}",
        crate::accel::BVH_WGSL,
        method_with_glue(method)
    )
}

/// The full WGSL of the resolve module.
pub fn resolve_module() -> String {
    format!("{COMMON}\n{RESOLVE}")
}

/// Every composed module with a label, for validation tests.
pub fn all_modules() -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = Method::ALL
        .iter()
        .flat_map(|m| {
            [
                (format!("cast_brute+{}", m.name()), cast_module(*m)),
                (format!("cast_bvh+{}", m.name()), bvh_module(*m)),
                (
                    format!("cast_bvh_subgroup+{}", m.name()),
                    bvh_subgroup_module(*m),
                ),
            ]
        })
        .collect();
    v.extend(Method::ALL.iter().flat_map(|m| {
        [
            (format!("cast_rays+{}", m.name()), rays_module(*m)),
            (format!("cast_rays_bvh+{}", m.name()), rays_bvh_module(*m)),
        ]
    }));
    v.push(("resolve".into(), resolve_module()));
    v
}
