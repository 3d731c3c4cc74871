//! Composition: the pieces of each module in order, the method's `intersect` glue and the
//! traversal plug-in (see the module docs of [`crate::shaders`]), and the list of every module.

use super::sources::*;
use super::Intersector;
use crate::methods::Method;

/// The BVH pieces every BVH module shares: node layout and slab test, the resume state,
/// bindings 6..=14, a lane's tests.
const BVH_COMMON: [&str; 4] = [BVH_NODES, RESUME_STATE, BVH_BINDINGS, BVH_LANE];
/// [`BVH_COMMON`] and the one-level stack walk.
const BVH_BASE: [&str; 6] = [
    BVH_NODES,
    RESUME_STATE,
    BVH_BINDINGS,
    BVH_LANE,
    BVH_WALK,
    WALK_INNER,
];

/// A traversal: what defines `trace()` (and `load_tri`, `load_pos`) in a module.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Traversal {
    /// Brute force over a chunk of the plain triangle list (`trace_list.wgsl`).
    List,
    /// The BVH, one ray per walk (`trace_bvh.wgsl` over `bvh_walk.wgsl`, bindings 6..=14).
    Bvh,
    /// Two levels, one ray per walk (`trace_bvh.wgsl` over `tlas_walk.wgsl`, bindings
    /// 6..=15).
    TwoLevel,
}

impl Traversal {
    /// The traversal's WGSL files, in order.
    fn wgsl(self) -> Vec<&'static str> {
        match self {
            Traversal::List => vec![TRACE_LIST],
            Traversal::Bvh => [&BVH_BASE[..], &[BVH_WALK_LOCAL, TRACE_BVH]].concat(),
            Traversal::TwoLevel => [
                &BVH_COMMON[..],
                &[
                    TLAS_BINDINGS,
                    TLAS_WALK,
                    WALK_INNER,
                    BVH_WALK_LOCAL,
                    TRACE_BVH,
                    TLAS_LANE,
                ],
            ]
            .concat(),
        }
    }
}

/// `common.wgsl`, the scene's bindings, the method's WGSL and the `intersect` glue, then
/// `parts`. `method` is a product [`Method`] or a lab candidate (an [`Intersector`]).
fn compose_parts(method: impl Into<Intersector>, parts: &[&str]) -> String {
    let src = method.into().wgsl();
    let rest = parts.join("\n");
    format!("{COMMON}\n{SCENE_BINDINGS}\n{src}\n{rest}")
}

/// `method`'s WGSL and the `intersect` glue, followed by the entry point's source `entry`:
/// the full text of a cast module. `common.wgsl` and `scene_bindings.wgsl` come first.
pub fn compose(method: impl Into<Intersector>, entry: &str) -> String {
    compose_parts(method, &[entry])
}

/// [`compose`] with `traversal` plugged in ahead of `entry`, which calls its `trace()`.
pub fn compose_traced(method: impl Into<Intersector>, traversal: Traversal, entry: &str) -> String {
    compose_parts(method, &[&traversal.wgsl()[..], &[entry]].concat())
}

/// The full WGSL of the brute-force cast module for `method` (4x2 rays per invocation, its
/// own loop over the chunk: see `cast_brute.wgsl`).
pub fn cast_module(method: impl Into<Intersector>) -> String {
    compose(method, CAST_BRUTE)
}

/// The full WGSL of the BVH cast module for `method`: `cast_bvh.wgsl` over
/// [`Traversal::Bvh`]. `intersect`'s `tri` is the REORDERED index.
pub fn bvh_module(method: impl Into<Intersector>) -> String {
    compose_traced(method, Traversal::Bvh, CAST_BVH)
}

/// The continuation of the BVH cast modules (entry point `resume_bvh`): the stackless walk
/// of `bvh_resume.wgsl`, one ray per invocation, for rays a first pass left unfinished
/// (src/gpu/plan.rs, the budget).
pub fn bvh_resume_module(method: impl Into<Intersector>) -> String {
    compose_traced(
        method,
        Traversal::Bvh,
        &format!("{BVH_RESUME}\n{VISIT_NEAREST}\n{CAST_BVH_RESUME}"),
    )
}

/// The two-level cast module for `method` (entry point `cast_bvh`): `cast_bvh.wgsl` over
/// [`Traversal::TwoLevel`], one ray per invocation.
pub fn tlas_module(method: impl Into<Intersector>) -> String {
    compose_traced(method, Traversal::TwoLevel, CAST_BVH)
}

/// The two-level cast module with the 2x2-quad walk (entry point `cast_bvh_quad`): the quad's
/// packet over `tlas_walk.wgsl`, with `tlas_quad.wgsl`'s instance hooks.
pub fn tlas_quad_module(method: impl Into<Intersector>) -> String {
    tlas_packet_walk(method, CAST_BVH_QUAD, TLAS_QUAD)
}

/// The two-level cast module with the block walk (entry point `cast_bvh_packet`): the block's
/// packet over `tlas_walk.wgsl`, with `tlas_packet.wgsl`'s instance hooks.
pub fn tlas_packet_module(method: impl Into<Intersector>) -> String {
    tlas_packet_walk(method, CAST_BVH_PACKET, TLAS_PACKET)
}

/// A two-level module whose entry point `entry` brings its own packet to `tlas_walk.wgsl`, with
/// its instance hooks `hooks`.
fn tlas_packet_walk(method: impl Into<Intersector>, entry: &str, hooks: &str) -> String {
    let parts = [
        TLAS_BINDINGS,
        TLAS_WALK,
        WALK_INNER,
        BVH_WALK_LOCAL,
        entry,
        hooks,
    ];
    compose_parts(method, &[&BVH_COMMON[..], &parts].concat())
}

/// The two-level continuation (entry point `resume_bvh`): `tlas_resume.wgsl`.
pub fn tlas_resume_module(method: impl Into<Intersector>) -> String {
    compose_traced(
        method,
        Traversal::TwoLevel,
        &format!("{TLAS_RESUME}\n{VISIT_NEAREST}\n{CAST_BVH_RESUME}"),
    )
}

/// The ray-batch module over a two-level scene (entry points `cast_rays_bvh`, `resume_rays`).
pub fn rays_tlas_module(method: impl Into<Intersector>) -> String {
    let entry =
        format!("{TLAS_RESUME}\n{VISIT_NEAREST}\n{RAY_SETUP}\n{RAYS_COMMON}\n{CAST_RAYS_BVH}");
    compose_traced(method, Traversal::TwoLevel, &entry)
}

/// The arm pass between continuation dispatches (entry point `arm_resume`): the resume
/// state's header and the indirect arguments, nothing else.
pub fn resume_arm_module() -> String {
    format!("{RESUME_STATE}\n{RESUME_ARM}")
}

/// [`bvh_module`] with the subgroup-shared walk as entry point `cast_bvh_subgroup` (its own
/// packet for `bvh_walk.wgsl`; needs `wgpu::Features::SUBGROUP`).
pub fn bvh_subgroup_module(method: impl Into<Intersector>) -> String {
    compose_parts(method, &[&BVH_BASE[..], &[CAST_BVH_SUBGROUP]].concat())
}

/// [`bvh_module`] with the 2x2-quad walk as entry point `cast_bvh_quad` (its own packet for
/// `bvh_walk.wgsl`).
pub fn bvh_quad_module(method: impl Into<Intersector>) -> String {
    compose_parts(
        method,
        &[&BVH_BASE[..], &[BVH_WALK_LOCAL, CAST_BVH_QUAD]].concat(),
    )
}

/// [`bvh_module`] with the block walk as entry point `cast_bvh_packet` (its own packet for
/// `bvh_walk.wgsl`: up to 4x4 rays, first-active-ray and frustum culling).
pub fn bvh_packet_module(method: impl Into<Intersector>) -> String {
    compose_parts(
        method,
        &[&BVH_BASE[..], &[BVH_WALK_LOCAL, CAST_BVH_PACKET]].concat(),
    )
}

/// The 4-wide BVH cast module (entry point `cast_bvh`): `cast_bvh.wgsl` and the one-ray packet
/// of `trace_bvh.wgsl`, walked by `wide_walk.wgsl` over the quantized wide nodes (bindings 20
/// and 21) instead of `bvh_walk.wgsl`.
pub fn bvh_wide_module(method: impl Into<Intersector>) -> String {
    wide_walk(method, &[WIDE_LANE, BVH_WALK_LOCAL, TRACE_BVH, CAST_BVH])
}

/// The 4-wide BVH cast module with the 2x2 quad (entry point `cast_bvh_quad`): the quad's
/// packet, walked by `wide_walk.wgsl` over the quantized wide nodes.
pub fn bvh_wide_quad_module(method: impl Into<Intersector>) -> String {
    wide_walk(method, &[WIDE_QUAD, BVH_WALK_LOCAL, CAST_BVH_QUAD])
}

/// The BVH pieces, the wide nodes and walk, then `rest` (a packet, its wide hooks and an entry).
fn wide_walk(method: impl Into<Intersector>, rest: &[&str]) -> String {
    let walk = [WIDE_BINDINGS, WIDE_WALK, WALK_INNER];
    compose_parts(method, &[&BVH_COMMON[..], &walk, rest].concat())
}

/// The full WGSL of the ray-batch module for `method`: `cast_rays.wgsl` over
/// [`Traversal::List`], in chunks of triangles.
pub fn rays_module(method: impl Into<Intersector>) -> String {
    compose_traced(
        method,
        Traversal::List,
        &format!("{RAY_SETUP}\n{RAYS_COMMON}\n{CAST_RAYS}"),
    )
}

/// The ray-batch module over a BVH scene: `cast_rays_bvh.wgsl` over [`Traversal::Bvh`]
/// (bindings 6..=14), a budgeted first pass per ray block (`cast_rays_bvh`) and the
/// continuation over the batch (`resume_rays`).
pub fn rays_bvh_module(method: impl Into<Intersector>) -> String {
    let entry =
        format!("{BVH_RESUME}\n{VISIT_NEAREST}\n{RAY_SETUP}\n{RAYS_COMMON}\n{CAST_RAYS_BVH}");
    compose_traced(method, Traversal::Bvh, &entry)
}

/// The full WGSL of the all-hits count module for `method`: `compose(method, CAST_COUNT)`.
pub fn count_module(method: impl Into<Intersector>) -> String {
    compose(method, CAST_COUNT)
}

/// The full WGSL of the resolve module.
pub fn resolve_module() -> String {
    format!("{COMMON}\n{INSTANCE_OF}\n{RESOLVE}")
}

/// A per-method module builder, as listed by [`modules_of`].
type ModuleFn = fn(Intersector) -> String;

/// Every per-method module of `method` with a label (`entry+name`), for validation tests.
pub fn modules_of(method: impl Into<Intersector>) -> Vec<(String, String)> {
    let x = method.into();
    let per_method: [(&str, ModuleFn); 16] = [
        ("cast_brute", cast_module),
        ("cast_count", count_module),
        ("cast_bvh", bvh_module),
        ("cast_bvh_resume", bvh_resume_module),
        ("cast_bvh_subgroup", bvh_subgroup_module),
        ("cast_bvh_quad", bvh_quad_module),
        ("cast_bvh_packet", bvh_packet_module),
        ("cast_bvh_wide", bvh_wide_module),
        ("cast_bvh_wide_quad", bvh_wide_quad_module),
        ("cast_rays", rays_module),
        ("cast_rays_bvh", rays_bvh_module),
        ("cast_tlas", tlas_module),
        ("cast_tlas_quad", tlas_quad_module),
        ("cast_tlas_packet", tlas_packet_module),
        ("cast_tlas_resume", tlas_resume_module),
        ("cast_rays_tlas", rays_tlas_module),
    ];
    let mut v: Vec<(String, String)> = per_method
        .iter()
        .map(|(entry, module)| (format!("{entry}+{}", x.name()), module(x)))
        .collect();
    v.extend(super::hits::hits_modules_of(x));
    v
}

/// Every composed module of the product with a label (`entry+method`, `entry` alone where no
/// method is composed), for validation tests. The lab's candidates add theirs
/// (`lab::candidates::all_modules`).
pub fn all_modules() -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = Method::ALL.iter().flat_map(|m| modules_of(*m)).collect();
    v.push(("resolve".into(), resolve_module()));
    v.push(("resume_arm".into(), resume_arm_module()));
    v.push(("hits_sort".into(), super::hits::hits_sort_module()));
    v.push(("ray_query".into(), RAY_QUERY.to_string()));
    v
}

/// The point-query module over the triangle list (entry point `cast_points`): no method, the
/// scene's bindings and the point files (src/gpu/points/).
pub fn points_module() -> String {
    format!("{COMMON}\n{SCENE_BINDINGS}\n{POINT_CLOSEST}\n{POINT_COMMON}\n{CAST_POINTS}")
}

/// The point-query module over one or two BVH levels (entry points `cast_points_bvh` and
/// `resume_points`). Composed with the default method only because the BVH and two-level
/// bindings' files come with a lane's ray tests, which it never calls.
pub fn points_bvh_module() -> String {
    let parts = [
        &BVH_COMMON[..],
        &[TLAS_BINDINGS, POINT_CLOSEST, POINT_COMMON, CAST_POINTS_BVH],
    ]
    .concat();
    compose_parts(Method::Mt, &parts)
}

/// The point-query modules with their labels, validated by tests/cpu/shaders.rs.
pub fn point_modules() -> Vec<(String, String)> {
    vec![
        ("cast_points".into(), points_module()),
        ("cast_points_bvh".into(), points_bvh_module()),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (name, type) of each argument and the result type of `name` in `module`; a named type
    /// by its name, others by their shape (no handles, so modules can be compared).
    fn signature(module: &naga::Module, name: &str) -> (Vec<(String, String)>, String) {
        let ty = |h: naga::Handle<naga::Type>| {
            let t = &module.types[h];
            t.name.clone().unwrap_or_else(|| format!("{:?}", t.inner))
        };
        let (_, f) = module
            .functions
            .iter()
            .find(|(_, f)| f.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no fn {name}"));
        let args = f
            .arguments
            .iter()
            .map(|a| (a.name.clone().unwrap_or_default(), ty(a.ty)))
            .collect();
        (
            args,
            f.result.as_ref().map(|r| ty(r.ty)).unwrap_or_default(),
        )
    }

    /// Every traversal implements the same contract (module docs): `trace`, `load_tri` and
    /// `load_pos` with the same signatures, so an entry point composes with any of them.
    #[test]
    fn traversals_implement_one_trace_contract() {
        let parse = |t: Traversal| {
            let entry = format!("{RAY_SETUP}\n{RAYS_COMMON}\n{CAST_RAYS}");
            let src = compose_traced(Method::Mt97, t, &entry);
            naga::front::wgsl::parse_str(&src)
                .unwrap_or_else(|e| panic!("{t:?}: {}", e.emit_to_string(&src)))
        };
        let list = parse(Traversal::List);
        let bvh = parse(Traversal::Bvh);
        let two = parse(Traversal::TwoLevel);
        for name in ["trace", "load_tri", "load_pos", "world_normal"] {
            assert_eq!(signature(&list, name), signature(&bvh, name), "{name}");
            assert_eq!(signature(&list, name), signature(&two, name), "{name}");
        }
        let (args, result) = signature(&list, "trace");
        assert_eq!(result, "Traced");
        let names: Vec<&str> = args.iter().map(|a| a.0.as_str()).collect();
        assert_eq!(names, ["o", "d", "t_min", "t_max", "start", "span"]);
    }
}
