// Entry point: primary rays against a plain triangle list, one chunk of triangles per dispatch.
// Composed after common.wgsl and the intersection method's file (src/shaders.rs).
//
// Each dispatch covers one pixel tile and at most `max_chunk` triangles, because Debian 12's
// Mesa 22.3 lavapipe silently ends an invocation after 65,535 loop iterations; the nearest hit
// is carried between chunks in `hits`.
//
// Each invocation casts the 8 rays of a 4x2 pixel block, so each triangle is loaded once per 8
// rays and the method's per-triangle terms (edges, and with a shared origin the origin terms
// too) are common subexpressions of the 8 inlined tests. The same per-ray arithmetic runs as
// with one ray per invocation, so results are bit-identical to it. Measured on Mesa 25
// lavapipe at 1024x768: 1 ray per invocation 0.26, 2x2 quads 0.89-0.92, 4x2 blocks
// 1.21-1.27 G tests/s (`tuvcast bench`).

@group(0) @binding(0) var<uniform> params: CastParams;
@group(0) @binding(1) var<storage, read> positions: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> triangles: array<vec4<u32>>;
@group(0) @binding(3) var<storage, read_write> hits: array<Hit>;
// The method's per-triangle data (src/shaders.rs: the method interface); 16 dummy bytes where
// the method has none.
@group(0) @binding(4) var<storage, read> tri_data: array<vec4<f32>>;

fn keep(h: Isect, id: u32, best: Hit) -> Hit {
    // t_min < t < t_max, both ends excluded (the explicit `< t_max`: `closer` alone would take
    // t == t_max, since the start has t_max and the miss id).
    if (h.hit && h.t > params.t_min && h.t < params.t_max && closer(h.t, id, best)) {
        return Hit(h.t, h.u, h.v, id);
    }
    return best;
}

fn start(pixel: u32, inside: bool) -> Hit {
    if (params.first_chunk == 0u && inside) {
        return hits[pixel];
    }
    return Hit(params.t_max, 0.0, 0.0, MISS_ID);
}

@compute @workgroup_size(8, 8, 1)
fn cast_primary(@builtin(global_invocation_id) gid: vec3<u32>) {
    let q = params.tile_origin + vec2<u32>(4u, 2u) * gid.xy;
    let tile_end = params.tile_origin + params.tile_size;
    if (q.x >= tile_end.x || q.y >= tile_end.y) {
        return;
    }
    let w = params.image_size.x;
    let p0 = q + vec2<u32>(0u, 0u);
    let in0 = p0.x < tile_end.x && p0.y < tile_end.y;
    let p1 = q + vec2<u32>(1u, 0u);
    let in1 = p1.x < tile_end.x && p1.y < tile_end.y;
    let p2 = q + vec2<u32>(2u, 0u);
    let in2 = p2.x < tile_end.x && p2.y < tile_end.y;
    let p3 = q + vec2<u32>(3u, 0u);
    let in3 = p3.x < tile_end.x && p3.y < tile_end.y;
    let p4 = q + vec2<u32>(0u, 1u);
    let in4 = p4.x < tile_end.x && p4.y < tile_end.y;
    let p5 = q + vec2<u32>(1u, 1u);
    let in5 = p5.x < tile_end.x && p5.y < tile_end.y;
    let p6 = q + vec2<u32>(2u, 1u);
    let in6 = p6.x < tile_end.x && p6.y < tile_end.y;
    let p7 = q + vec2<u32>(3u, 1u);
    let in7 = p7.x < tile_end.x && p7.y < tile_end.y;
    let d0 = ray_dir(params, p0);
    let d1 = ray_dir(params, p1);
    let d2 = ray_dir(params, p2);
    let d3 = ray_dir(params, p3);
    let d4 = ray_dir(params, p4);
    let d5 = ray_dir(params, p5);
    let d6 = ray_dir(params, p6);
    let d7 = ray_dir(params, p7);
    var b0 = start(p0.y * w + p0.x, in0);
    var b1 = start(p1.y * w + p1.x, in1);
    var b2 = start(p2.y * w + p2.x, in2);
    var b3 = start(p3.y * w + p3.x, in3);
    var b4 = start(p4.y * w + p4.x, in4);
    var b5 = start(p5.y * w + p5.x, in5);
    var b6 = start(p6.y * w + p6.x, in6);
    var b7 = start(p7.y * w + p7.x, in7);
    let end = params.tri_first + params.tri_count;
    if (params.shared_origin != 0u) {
        // Pinhole: one origin for all eight rays.
        let o = ray_origin(params, p0);
        for (var i = params.tri_first; i < end; i = i + 1u) {
            let tri = triangles[i];
            let a = positions[tri.x].xyz;
            let b = positions[tri.y].xyz;
            let c = positions[tri.z].xyz;
            b0 = keep(intersect(o, d0, i, a, b, c), i, b0);
            b1 = keep(intersect(o, d1, i, a, b, c), i, b1);
            b2 = keep(intersect(o, d2, i, a, b, c), i, b2);
            b3 = keep(intersect(o, d3, i, a, b, c), i, b3);
            b4 = keep(intersect(o, d4, i, a, b, c), i, b4);
            b5 = keep(intersect(o, d5, i, a, b, c), i, b5);
            b6 = keep(intersect(o, d6, i, a, b, c), i, b6);
            b7 = keep(intersect(o, d7, i, a, b, c), i, b7);
        }
    } else {
        let o0 = ray_origin(params, p0);
        let o1 = ray_origin(params, p1);
        let o2 = ray_origin(params, p2);
        let o3 = ray_origin(params, p3);
        let o4 = ray_origin(params, p4);
        let o5 = ray_origin(params, p5);
        let o6 = ray_origin(params, p6);
        let o7 = ray_origin(params, p7);
        for (var i = params.tri_first; i < end; i = i + 1u) {
            let tri = triangles[i];
            let a = positions[tri.x].xyz;
            let b = positions[tri.y].xyz;
            let c = positions[tri.z].xyz;
            b0 = keep(intersect(o0, d0, i, a, b, c), i, b0);
            b1 = keep(intersect(o1, d1, i, a, b, c), i, b1);
            b2 = keep(intersect(o2, d2, i, a, b, c), i, b2);
            b3 = keep(intersect(o3, d3, i, a, b, c), i, b3);
            b4 = keep(intersect(o4, d4, i, a, b, c), i, b4);
            b5 = keep(intersect(o5, d5, i, a, b, c), i, b5);
            b6 = keep(intersect(o6, d6, i, a, b, c), i, b6);
            b7 = keep(intersect(o7, d7, i, a, b, c), i, b7);
        }
    }
    if (in0) {
        hits[p0.y * w + p0.x] = b0;
    }
    if (in1) {
        hits[p1.y * w + p1.x] = b1;
    }
    if (in2) {
        hits[p2.y * w + p2.x] = b2;
    }
    if (in3) {
        hits[p3.y * w + p3.x] = b3;
    }
    if (in4) {
        hits[p4.y * w + p4.x] = b4;
    }
    if (in5) {
        hits[p5.y * w + p5.x] = b5;
    }
    if (in6) {
        hits[p6.y * w + p6.x] = b6;
    }
    if (in7) {
        hits[p7.y * w + p7.x] = b7;
    }
}
