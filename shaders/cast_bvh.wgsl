// Entry point: primary rays through a BVH (src/accel), one ray per invocation: the budgeted
// walk of trace_bvh.wgsl per pixel (src/shaders/mod.rs `bvh_module`). A ray left unfinished
// keeps its nearest hit so far in `hits` for the continuation (cast_bvh_resume.wgsl).

@group(0) @binding(0) var<uniform> params: CastParams;
@group(0) @binding(3) var<storage, read_write> hits: array<Hit>;

@compute @workgroup_size(8, 8, 1)
fn cast_bvh(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= params.tile_size.x || gid.y >= params.tile_size.y) {
        return;
    }
    let px = params.tile_origin + gid.xy;
    let start = Hit(params.t_max, 0.0, 0.0, MISS_ID);
    let w = trace_budgeted(ray_origin(params, px), ray_dir(params, px), params.t_min, params.t_max, start, resume.head.walk_budget);
    let i = px.y * params.image_size.x + px.x;
    hits[i] = w.traced.hit;
    first_pass_done(i, w.finished);
}
