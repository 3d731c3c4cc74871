// Primary rays through wgpu's EXPERIMENTAL_RAY_QUERY (VK_KHR_ray_query): the driver's own
// acceleration structure, for `tuvcast bench accel --ray-query` (src/cli/bench/rayquery.rs).
// Same ray generation as common.wgsl (`RayGen` affine form, unit direction); writes the
// committed hit's t, +inf on a miss. Self-contained: not composed with common.wgsl.
enable wgpu_ray_query;

struct RqParams {
    o0: vec4<f32>,
    o_dx: vec4<f32>,
    o_dy: vec4<f32>,
    d0: vec4<f32>,
    d_dx: vec4<f32>,
    d_dy: vec4<f32>,
    image_size: vec2<u32>,
    t_min: f32,
    t_max: f32,
}

@group(0) @binding(0) var acc: acceleration_structure;
@group(0) @binding(1) var<uniform> params: RqParams;
@group(0) @binding(2) var<storage, read_write> out_t: array<f32>;

@compute @workgroup_size(8, 8, 1)
fn cast_ray_query(@builtin(global_invocation_id) gid: vec3<u32>) {
    if gid.x >= params.image_size.x || gid.y >= params.image_size.y {
        return;
    }
    let fx = f32(gid.x);
    let fy = f32(gid.y);
    let orig = params.o0.xyz + fx * params.o_dx.xyz + fy * params.o_dy.xyz;
    let dir = normalize(params.d0.xyz + fx * params.d_dx.xyz + fy * params.d_dy.xyz);
    var rq: ray_query;
    // Opaque geometry, both faces (tuvcast's default MT97 is double-sided).
    rayQueryInitialize(&rq, acc, RayDesc(RAY_FLAG_FORCE_OPAQUE, 0xffu, params.t_min, params.t_max, orig, dir));
    while rayQueryProceed(&rq) {
    }
    let hit = rayQueryGetCommittedIntersection(&rq);
    var t = bitcast<f32>(0x7f800000u);
    if hit.kind != RAY_QUERY_INTERSECTION_NONE {
        t = hit.t;
    }
    out_t[gid.y * params.image_size.x + gid.x] = t;
}
