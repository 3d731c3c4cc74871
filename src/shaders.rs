//! WGSL sources and their composition. One `.wgsl` per entry point under `shaders/`, shared
//! declarations in `common.wgsl`, and one file per intersection method; the host prepends the
//! shared code and the chosen method (naga has no `#include`), so each module is a single,
//! self-contained WGSL text that the naga test can validate.
//!
//! # The method interface
//!
//! Every method file defines one function, and [`compose`] adds the glue that entry points
//! call:
//!
//! ```wgsl
//! fn intersect(orig: vec3<f32>, dir: vec3<f32>, tri: u32,
//!              a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> Isect
//! ```
//!
//! `tri` is the index into the uploaded triangle buffer; `a, b, c` are its vertices. A method
//! with per-triangle precomputation reads `tri_data[k * tri + i]` (`k` =
//! [`Method::vec4s_per_triangle`]) and may read the triangle's flags `triangles[tri].w`. So
//! every cast entry point declares, besides its own bindings:
//!
//! ```wgsl
//! @group(0) @binding(1) var<storage, read> positions: array<vec4<f32>>;
//! @group(0) @binding(2) var<storage, read> triangles: array<vec4<u32>>;
//! @group(0) @binding(4) var<storage, read> tri_data: array<vec4<f32>>;
//! ```
//!
//! `tri_data` is [`Method::precompute`] uploaded by [`crate::GpuScene::upload_for`] (a dummy
//! 16-byte buffer for methods that precompute nothing), indexed like the triangle buffer.

pub use crate::methods::Method;

/// Shared structs and helpers (`CastParams`, `Hit`, ray generation, the nearest-hit order).
pub const COMMON: &str = include_str!("../shaders/common.wgsl");
/// Brute-force cast entry point (`cast`).
pub const CAST_BRUTE: &str = include_str!("../shaders/cast_brute.wgsl");
/// BVH cast entry point (`cast_bvh`): traversal of `src/accel`'s nodes, the method in leaves.
pub const CAST_BVH: &str = include_str!("../shaders/cast_bvh.wgsl");
/// BVH cast entry point with subgroup-shared traversal (`cast_bvh_subgroup`).
pub const CAST_BVH_SUBGROUP: &str = include_str!("../shaders/cast_bvh_subgroup.wgsl");
/// BVH cast entry point with a 2x2 quad of rays per invocation (`cast_bvh_quad`).
pub const CAST_BVH_QUAD: &str = include_str!("../shaders/cast_bvh_quad.wgsl");
/// The BVH traversal (`bvh_trace`) and its bindings, shared by `cast_bvh` and BVH `cast_rays`.
pub const BVH_TRAVERSE: &str = include_str!("../shaders/bvh_traverse.wgsl");
/// Resolve entry point (`resolve`): carried hits → the caller's storage textures.
pub const RESOLVE: &str = include_str!("../shaders/resolve.wgsl");
/// Ray-batch entry point (`cast_rays`): arbitrary rays from a storage buffer.
pub const CAST_RAYS: &str = include_str!("../shaders/cast_rays.wgsl");
/// Möller–Trumbore with no fixed epsilon (the default).
pub const MT: &str = include_str!("../shaders/mt.wgsl");
/// Möller–Trumbore 1997, the paper's literal variant.
pub const MT97: &str = include_str!("../shaders/mt97.wgsl");
/// Möller–Trumbore 1997, back-face culling branch.
pub const MT97_CULL: &str = include_str!("../shaders/mt97_cull.wgsl");
/// Woop–Benthin–Wald 2013, shared part (ray shear, finish, pbrt-v4's t bound).
pub const WATERTIGHT_COMMON: &str = include_str!("../shaders/watertight_common.wgsl");
/// Woop–Benthin–Wald 2013 with the f64 fallback.
pub const WATERTIGHT: &str = include_str!("../shaders/watertight.wgsl");
/// Woop–Benthin–Wald 2013 with FMA differences of products instead of f64.
pub const WATERTIGHT_NOF64: &str = include_str!("../shaders/watertight_nof64.wgsl");
/// Baldwin–Weber 2016.
pub const BALDWIN_WEBER: &str = include_str!("../shaders/baldwin_weber.wgsl");
/// Havel–Herout 2010.
pub const HAVEL_HEROUT: &str = include_str!("../shaders/havel_herout.wgsl");
/// Möller–Trumbore in f64.
pub const MT_F64: &str = include_str!("../shaders/mt_f64.wgsl");
/// Ray-query entry point (`cast_ray_query`): primary rays through the driver's acceleration
/// structure (`EXPERIMENTAL_RAY_QUERY`), for `bench --suite accel --ray-query`. Self-contained.
pub const RAY_QUERY: &str = include_str!("../shaders/ray_query.wgsl");
/// All-hits count entry point over explicit rays (`cast_count`), for the accuracy suite.
pub const CAST_COUNT: &str = include_str!("../shaders/cast_count.wgsl");

/// The method's WGSL (one or more files), and the call that `intersect` forwards to.
fn method_wgsl(method: Method) -> (&'static [&'static str], &'static str) {
    match method {
        Method::Mt => (&[MT], "intersect_mt(orig, dir, a, b, c)"),
        Method::Mt97 => (&[MT97], "intersect_mt97(orig, dir, a, b, c)"),
        Method::Mt97Cull => (&[MT97_CULL], "intersect_mt97_cull(orig, dir, tri, a, b, c)"),
        Method::Watertight => (
            &[WATERTIGHT_COMMON, WATERTIGHT],
            "intersect_watertight(orig, dir, a, b, c)",
        ),
        Method::WatertightNoF64 => (
            &[WATERTIGHT_COMMON, WATERTIGHT_NOF64],
            "intersect_watertight_nof64(orig, dir, a, b, c)",
        ),
        Method::BaldwinWeber => (&[BALDWIN_WEBER], "intersect_baldwin_weber(orig, dir, tri)"),
        Method::HavelHerout => (&[HAVEL_HEROUT], "intersect_havel_herout(orig, dir, tri)"),
        Method::MtF64 => (&[MT_F64], "intersect_mt_f64(orig, dir, a, b, c)"),
    }
}

/// `method`'s WGSL and the `intersect` glue, followed by the entry point's source `entry`:
/// the full text of a cast module. `common.wgsl` comes first.
pub fn compose(method: Method, entry: &str) -> String {
    let (parts, call) = method_wgsl(method);
    let src = parts.join("\n");
    format!(
        "{COMMON}\n{src}\nfn intersect(orig: vec3<f32>, dir: vec3<f32>, tri: u32, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> Isect {{\n    return {call};\n}}\n{entry}"
    )
}

/// The full WGSL of the brute-force cast module for `method`.
pub fn cast_module(method: Method) -> String {
    compose(method, CAST_BRUTE)
}

/// The full WGSL of the BVH cast module for `method`: common, the method and its glue, the
/// BVH node layout and slab test ([`crate::accel::BVH_WGSL`]), the traversal
/// (`bvh_traverse.wgsl`), then the entry point. `intersect`'s `tri` is the REORDERED index.
pub fn bvh_module(method: Method) -> String {
    compose(
        method,
        &format!("{}\n{BVH_TRAVERSE}\n{CAST_BVH}", crate::accel::BVH_WGSL),
    )
}

/// The full WGSL of the ray-batch module for `method`: common + method + `intersect` glue +
/// `cast_rays.wgsl`, composed exactly like [`cast_module`].
pub fn rays_module(method: Method) -> String {
    compose(method, CAST_RAYS)
}

/// [`bvh_module`] with the subgroup-shared traversal as entry point `cast_bvh_subgroup`
/// (needs `wgpu::Features::SUBGROUP`).
pub fn bvh_subgroup_module(method: Method) -> String {
    compose(
        method,
        &format!(
            "{}\n{BVH_TRAVERSE}\n{CAST_BVH_SUBGROUP}",
            crate::accel::BVH_WGSL
        ),
    )
}

/// [`bvh_module`] with the 2x2-quad traversal as entry point `cast_bvh_quad`.
pub fn bvh_quad_module(method: Method) -> String {
    compose(
        method,
        &format!(
            "{}\n{BVH_TRAVERSE}\n{CAST_BVH_QUAD}",
            crate::accel::BVH_WGSL
        ),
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
/// the BVH traversal (`bvh_traverse.wgsl`, bindings 6..12) in one dispatch per ray block.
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
    compose(
        method,
        &format!("{}\n{BVH_TRAVERSE}\n{body}", crate::accel::BVH_WGSL),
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
                (format!("cast_count+{}", m.name()), compose(*m, CAST_COUNT)),
                (format!("cast_bvh+{}", m.name()), bvh_module(*m)),
                (
                    format!("cast_bvh_subgroup+{}", m.name()),
                    bvh_subgroup_module(*m),
                ),
                (format!("cast_bvh_quad+{}", m.name()), bvh_quad_module(*m)),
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
    v.push(("ray_query".into(), RAY_QUERY.to_string()));
    v
}
