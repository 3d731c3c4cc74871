//! The WGSL texts, one constant per file under `shaders/` (and the BVH's node layout from
//! `src/accel`), embedded at build time.

/// Shared structs and helpers (`CastParams`, `Hit`, `Traced`, ray generation, the nearest-hit
/// order and the accepted range).
pub const COMMON: &str = include_str!("../../shaders/common.wgsl");
/// The scene's bindings 1, 2 and 4 (`positions`, `triangles`, `tri_data`), in every cast module.
pub const SCENE_BINDINGS: &str = include_str!("../../shaders/scene_bindings.wgsl");

/// Brute-force cast entry point (`cast_primary`).
pub const CAST_BRUTE: &str = include_str!("../../shaders/cast_brute.wgsl");
/// BVH cast entry point (`cast_bvh`): `trace()` per pixel.
pub const CAST_BVH: &str = include_str!("../../shaders/cast_bvh.wgsl");
/// BVH cast entry point with subgroup-shared traversal (`cast_bvh_subgroup`).
pub const CAST_BVH_SUBGROUP: &str = include_str!("../../shaders/cast_bvh_subgroup.wgsl");
/// BVH cast entry point with a 2x2 quad of rays per invocation (`cast_bvh_quad`).
pub const CAST_BVH_QUAD: &str = include_str!("../../shaders/cast_bvh_quad.wgsl");
/// BVH cast entry point with a block of up to 4x4 rays per invocation, first-active-ray and
/// frustum culling (`cast_bvh_packet`; the side is its override `PACKET_SIDE`).
pub const CAST_BVH_PACKET: &str = include_str!("../../shaders/cast_bvh_packet.wgsl");
/// Ray-batch entry point over the triangle list (`cast_rays`): arbitrary rays from a storage
/// buffer, `trace()` each, in triangle chunks. Composed after [`RAYS_COMMON`].
pub const CAST_RAYS: &str = include_str!("../../shaders/cast_rays.wgsl");
/// Ray-batch entry points over the BVH: the budgeted first pass (`cast_rays_bvh`) and its
/// continuation (`resume_rays`). Composed after [`RAYS_COMMON`] and [`BVH_RESUME`].
pub const CAST_RAYS_BVH: &str = include_str!("../../shaders/cast_rays_bvh.wgsl");
/// The input rays (`RayDesc`, binding 5) and their set-up (`ray_setup`), shared by every
/// ray-batch entry point.
pub const RAY_SETUP: &str = include_str!("../../shaders/ray_setup.wgsl");
/// The all-hits queries' structs, bindings and per-ray state (`HitsCarry`,
/// `query_begin`); composed after [`RAY_SETUP`].
pub const HITS_COMMON: &str = include_str!("../../shaders/hits_common.wgsl");
/// The any-hit query's visitor and output.
pub const HITS_ANY: &str = include_str!("../../shaders/hits_any.wgsl");
/// The count query's visitor and output.
pub const HITS_COUNT: &str = include_str!("../../shaders/hits_count.wgsl");
/// One hit of a list (`ListHit`), for the fill and the sort.
pub const LIST_HIT: &str = include_str!("../../shaders/list_hit.wgsl");
/// Entry point (`sort_round`): one odd-even transposition round over every ray's segment of a
/// hit list. Composed after [`LIST_HIT`].
pub const HITS_SORT: &str = include_str!("../../shaders/hits_sort.wgsl");
/// The fill query's visitor and output (the list, the offsets).
pub const HITS_FILL: &str = include_str!("../../shaders/hits_fill.wgsl");
/// All-hits entry point over the triangle list (`hits_list`), in chunks.
pub const HITS_LIST: &str = include_str!("../../shaders/hits_list.wgsl");
/// All-hits entry point over a BVH (`hits_bvh`), and the all-hits `visit` hook of the
/// stackless walk.
pub const HITS_BVH: &str = include_str!("../../shaders/hits_bvh.wgsl");
/// The nearest-hit `visit` hook of the stackless walk, for the nearest-hit continuations.
pub const VISIT_NEAREST: &str = include_str!("../../shaders/visit_nearest.wgsl");
/// The ray batches' structs, bindings and per-ray output, shared by both entries.
pub const RAYS_COMMON: &str = include_str!("../../shaders/rays_common.wgsl");
/// BVH continuation entry point over the image (`resume_bvh`): one ray per invocation.
pub const CAST_BVH_RESUME: &str = include_str!("../../shaders/cast_bvh_resume.wgsl");
/// The stackless, resumable walk of one ray along escape indices (`resume_walk`).
pub const BVH_RESUME: &str = include_str!("../../shaders/bvh_resume.wgsl");
/// The resume state's structs (`ResumeHead`, `Resume`) and `BVH_DONE`.
pub const RESUME_STATE: &str = include_str!("../../shaders/resume_state.wgsl");
/// Entry point (`arm_resume`): the next continuation's indirect arguments from the pending flag.
pub const RESUME_ARM: &str = include_str!("../../shaders/resume_arm.wgsl");
/// All-hits count entry point over explicit rays (`cast_count`), for the accuracy suite.
pub const CAST_COUNT: &str = include_str!("../../shaders/cast_count.wgsl");
/// The instance of a flattened triangle id by bisection of the bound instance table
/// (`instance_of`), for the resolve and the list fill.
pub const INSTANCE_OF: &str = include_str!("../../shaders/instance_of.wgsl");
/// Resolve entry point (`resolve`): carried hits → the caller's storage textures.
pub const RESOLVE: &str = include_str!("../../shaders/resolve.wgsl");
/// Ray-query entry point (`cast_ray_query`): primary rays through the driver's acceleration
/// structure (`EXPERIMENTAL_RAY_QUERY`), for `bench --suite accel --ray-query`. Self-contained.
pub const RAY_QUERY: &str = include_str!("../../shaders/ray_query.wgsl");

/// Traversal: the plain triangle list (`trace`, `load_tri`, `load_pos`).
pub const TRACE_LIST: &str = include_str!("../../shaders/trace_list.wgsl");
/// One ray's state in a BVH walk and its tests (`Lane`, `lane_entry`, `lane_keep`,
/// `lane_test`, `lane_leaf`), shared by one- and two-level walks.
pub const BVH_LANE: &str = include_str!("../../shaders/bvh_lane.wgsl");
/// Two levels: the instances (binding 15) and a lane's move into and out of one.
pub const TLAS_BINDINGS: &str = include_str!("../../shaders/tlas_bindings.wgsl");
/// The stack walks' inner-node step (`walk_inner`), shared by [`BVH_WALK`] and [`TLAS_WALK`].
pub const WALK_INNER: &str = include_str!("../../shaders/walk_inner.wgsl");
/// The two-level walk, generic over the ray packet (`walk_packet`).
pub const TLAS_WALK: &str = include_str!("../../shaders/tlas_walk.wgsl");
/// The two-level walk's instance hooks for the one-ray packet of [`TRACE_BVH`].
pub const TLAS_LANE: &str = include_str!("../../shaders/tlas_lane.wgsl");
/// The two-level walk's instance hooks for the quad packet of [`CAST_BVH_QUAD`].
pub const TLAS_QUAD: &str = include_str!("../../shaders/tlas_quad.wgsl");
/// The two-level walk's instance hooks for the block packet of [`CAST_BVH_PACKET`].
pub const TLAS_PACKET: &str = include_str!("../../shaders/tlas_packet.wgsl");
/// The stackless, resumable two-level walk (`resume_walk`).
pub const TLAS_RESUME: &str = include_str!("../../shaders/tlas_resume.wgsl");
/// Traversal: the BVH, one ray per walk (`trace` over [`BVH_WALK`]).
pub const TRACE_BVH: &str = include_str!("../../shaders/trace_bvh.wgsl");
/// The BVH's bindings 6..=14 and its split-array loads (`load_node`, `load_tri`, `load_pos`).
pub const BVH_BINDINGS: &str = include_str!("../../shaders/bvh_bindings.wgsl");
/// The BVH's budgeted stack-and-pop walk, generic over a ray packet (`bvh_walk`).
pub const BVH_WALK: &str = include_str!("../../shaders/bvh_walk.wgsl");
/// The walk's child choice for a packet held by one invocation (`packet_takes`,
/// `packet_prefers`), for [`TRACE_BVH`] and [`CAST_BVH_QUAD`].
pub const BVH_WALK_LOCAL: &str = include_str!("../../shaders/bvh_walk_local.wgsl");
/// The 4-wide quantized nodes' struct, bindings 20 and 21 and dequantized boxes
/// (`load_wide`, `wide_box`).
pub const WIDE_BINDINGS: &str = include_str!("../../shaders/wide_bindings.wgsl");
/// The budgeted walk over the 4-wide nodes: a `walk_packet` over the binary walk's packets.
pub const WIDE_WALK: &str = include_str!("../../shaders/wide_walk.wgsl");
/// The wide walk's hooks for the one-ray packet of [`TRACE_BVH`].
pub const WIDE_LANE: &str = include_str!("../../shaders/wide_lane.wgsl");
/// The wide walk's hooks for the quad packet of [`CAST_BVH_QUAD`].
pub const WIDE_QUAD: &str = include_str!("../../shaders/wide_quad.wgsl");
/// The BVH node layout and the ray/box test ([`crate::accel::BVH_WGSL`]).
pub const BVH_NODES: &str = crate::accel::BVH_WGSL;

/// Möller–Trumbore with no fixed epsilon (the default).
pub const MT: &str = include_str!("../../shaders/mt.wgsl");
/// Möller–Trumbore 1997, the paper's literal variant.
pub const MT97: &str = include_str!("../../shaders/mt97.wgsl");
/// Möller–Trumbore 1997, back-face culling branch.
pub const MT97_CULL: &str = include_str!("../../shaders/mt97_cull.wgsl");
/// Woop–Benthin–Wald 2013, shared part (ray shear, finish, pbrt-v4's t bound).
pub const WATERTIGHT_COMMON: &str = include_str!("../../shaders/watertight_common.wgsl");
/// Woop–Benthin–Wald 2013 with the f64 fallback.
pub const WATERTIGHT: &str = include_str!("../../shaders/watertight.wgsl");
/// Woop–Benthin–Wald 2013 with FMA differences of products instead of f64.
pub const WATERTIGHT_NOF64: &str = include_str!("../../shaders/watertight_nof64.wgsl");
/// Baldwin–Weber 2016.
pub const BALDWIN_WEBER: &str = include_str!("../../shaders/baldwin_weber.wgsl");
/// Havel–Herout 2010.
pub const HAVEL_HEROUT: &str = include_str!("../../shaders/havel_herout.wgsl");
/// Möller–Trumbore in f64.
pub const MT_F64: &str = include_str!("../../shaders/mt_f64.wgsl");

/// The point queries' geometry: Ericson's closest point on a triangle, the point-box bound and
/// the candidate order (src/gpu/points/).
pub const POINT_CLOSEST: &str = include_str!("../../shaders/point_closest.wgsl");
/// The point queries' parameters, bindings 0, 3, 5 and 20..=22, carry and output.
pub const POINT_COMMON: &str = include_str!("../../shaders/point_common.wgsl");
/// Point-query entry point over the triangle list (`cast_points`), in triangle chunks.
pub const CAST_POINTS: &str = include_str!("../../shaders/cast_points.wgsl");
/// Point-query entry points over one or two BVH levels: the budgeted near-first first pass
/// (`cast_points_bvh`) and the stackless continuation (`resume_points`).
pub const CAST_POINTS_BVH: &str = include_str!("../../shaders/cast_points_bvh.wgsl");
