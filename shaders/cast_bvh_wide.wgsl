// Entry point: primary rays through the 4-wide quantized BVH, one ray per invocation: the
// budgeted walk of wide_walk.wgsl per pixel (src/shaders/mod.rs `bvh_wide_module`). A ray
// left unfinished keeps its nearest hit so far in `hits`, and the binary continuation
// (cast_bvh_resume.wgsl, the same for every kernel) finishes it from the root.

@group(0) @binding(0) var<uniform> params: CastParams;
@group(0) @binding(3) var<storage, read_write> hits: array<Hit>;

@compute @workgroup_size(8, 8, 1)
fn cast_bvh_wide(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= params.tile_size.x || gid.y >= params.tile_size.y) {
        return;
    }
    let px = params.tile_origin + gid.xy;
    let start = Hit(params.t_max, 0.0, 0.0, MISS_ID);
    var l = lane(ray_origin(params, px), ray_dir(params, px), params.t_min, params.t_max, start);
    let finished = wide_walk(&l, resume.head.walk_budget);
    let i = px.y * params.image_size.x + px.x;
    hits[i] = l.best.hit;
    first_pass_done(i, finished);
}
