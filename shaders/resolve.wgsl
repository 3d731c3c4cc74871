// Entry point: writes the carried nearest hits of one tile to the caller's storage textures.
// Composed after common.wgsl and instance_of.wgsl (src/shaders/mod.rs `resolve_module`);
// binds no scene buffers.
//
// Misses: depth = +inf, bary = (0, 0), id = 0xffffffff. Textures are indexed (col, row) with
// row 0 at the top, the same as the host arrays.

@group(0) @binding(0) var<uniform> params: CastParams;
@group(0) @binding(1) var<storage, read> hits: array<Hit>;
@group(0) @binding(2) var depth_out: texture_storage_2d<r32float, write>;
@group(0) @binding(3) var bary_out: texture_storage_2d<rg32float, write>;
@group(0) @binding(4) var ids_out: texture_storage_2d<r32uint, write>;
// The scene's instance table (`GpuScene`): per instance id, its first flattened triangle id,
// ascending, then the total; and the optional instance target (a 1x1 stand-in, never written,
// where the caller gave none: `params.instance_target` is 0 then).
@group(0) @binding(5) var<storage, read> instance_first: array<u32>;
@group(0) @binding(6) var instance_out: texture_storage_2d<r32uint, write>;

@compute @workgroup_size(8, 8, 1)
fn resolve(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= params.tile_size.x || gid.y >= params.tile_size.y) {
        return;
    }
    let px = params.tile_origin + gid.xy;
    if (px.x >= params.image_size.x || px.y >= params.image_size.y) {
        return;
    }
    let h = hits[px.y * params.image_size.x + px.x];
    var depth = bitcast<f32>(0x7f800000u);
    var uv = vec2<f32>(0.0, 0.0);
    if (h.id != MISS_ID) {
        depth = h.t;
        if (params.depth_kind == 1u) {
            depth = h.t * dot(ray_dir(params, px), params.forward.xyz);
        }
        uv = vec2<f32>(h.u, h.v);
    }
    textureStore(depth_out, vec2<i32>(px), vec4<f32>(depth, 0.0, 0.0, 0.0));
    textureStore(bary_out, vec2<i32>(px), vec4<f32>(uv, 0.0, 0.0));
    textureStore(ids_out, vec2<i32>(px), vec4<u32>(h.id, 0u, 0u, 0u));
    if (params.instance_target == 1u) {
        let inst = select(instance_of(h.id), MISS_ID, h.id == MISS_ID);
        textureStore(instance_out, vec2<i32>(px), vec4<u32>(inst, 0u, 0u, 0u));
    }
}
