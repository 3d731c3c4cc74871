// Entry point: primary rays against a plain triangle list, one chunk of triangles per dispatch.
// Composed after common.wgsl and the intersection method's file (src/shaders.rs).
//
// Each dispatch covers one pixel tile and at most `MAX_CHUNK` triangles, because Debian 12's
// Mesa 22.3 lavapipe silently ends an invocation after 65,535 loop iterations; the nearest hit
// is carried between chunks in `hits`.

@group(0) @binding(0) var<uniform> params: CastParams;
@group(0) @binding(1) var<storage, read> positions: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> triangles: array<vec4<u32>>;
@group(0) @binding(3) var<storage, read_write> hits: array<Hit>;

@compute @workgroup_size(8, 8, 1)
fn cast_primary(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= params.tile_size.x || gid.y >= params.tile_size.y) {
        return;
    }
    let px = params.tile_origin + gid.xy;
    if (px.x >= params.image_size.x || px.y >= params.image_size.y) {
        return;
    }
    let pixel = px.y * params.image_size.x + px.x;
    let orig = ray_origin(params, px);
    let dir = ray_dir(params, px);

    var best = Hit(params.t_max, 0.0, 0.0, MISS_ID);
    if (params.first_chunk == 0u) {
        best = hits[pixel];
    }
    let end = params.tri_first + params.tri_count;
    for (var i = params.tri_first; i < end; i = i + 1u) {
        let tri = triangles[i];
        let h = intersect(orig, dir, positions[tri.x].xyz, positions[tri.y].xyz, positions[tri.z].xyz);
        if (h.hit && h.t > params.t_min && closer(h.t, i, best)) {
            best = Hit(h.t, h.u, h.v, i);
        }
    }
    hits[pixel] = best;
}
