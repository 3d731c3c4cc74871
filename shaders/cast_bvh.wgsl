// Entry point: primary rays through a BVH (src/accel), one ray per invocation. Composed after
// common.wgsl, src/accel/bvh.wgsl, the intersection method with its `intersect` glue and
// shaders/bvh_traverse.wgsl (src/shaders.rs `bvh_module`).

@group(0) @binding(0) var<uniform> params: CastParams;
@group(0) @binding(1) var<storage, read> positions: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> triangles: array<vec4<u32>>;
@group(0) @binding(3) var<storage, read_write> hits: array<Hit>;
@group(0) @binding(4) var<storage, read> tri_data: array<vec4<f32>>;

@compute @workgroup_size(8, 8, 1)
fn cast_bvh(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= params.tile_size.x || gid.y >= params.tile_size.y) {
        return;
    }
    let px = params.tile_origin + gid.xy;
    let start = Hit(params.t_max, 0.0, 0.0, MISS_ID);
    let best = bvh_trace(ray_origin(params, px), ray_dir(params, px), params.t_min, params.t_max, start);
    hits[px.y * params.image_size.x + px.x] = best.hit;
}
