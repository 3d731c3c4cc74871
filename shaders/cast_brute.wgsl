// Entry point: primary rays against a plain triangle list, one chunk of triangles per dispatch.
// Composed after common.wgsl and the intersection method's file (src/shaders.rs).
//
// Each dispatch covers one pixel tile and at most `max_chunk` triangles, because Debian 12's
// Mesa 22.3 lavapipe silently ends an invocation after 65,535 loop iterations; the nearest hit
// is carried between chunks in `hits`.
//
// Each invocation casts the 4 rays of a 2x2 pixel quad, so each triangle is loaded once per 4
// rays and the method's per-triangle terms (edges, and with a shared origin the origin terms
// too) are common subexpressions of the 4 inlined tests. The same per-ray arithmetic runs as
// with one ray per invocation, so results are bit-identical to it.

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
    let q = params.tile_origin + 2u * gid.xy;
    let tile_end = params.tile_origin + params.tile_size;
    if (q.x >= tile_end.x || q.y >= tile_end.y) {
        return;
    }
    let p0 = q;
    let p1 = q + vec2<u32>(1u, 0u);
    let p2 = q + vec2<u32>(0u, 1u);
    let p3 = q + vec2<u32>(1u, 1u);
    let in1 = p1.x < tile_end.x;
    let in2 = p2.y < tile_end.y;
    let in3 = in1 && in2;
    let w = params.image_size.x;
    let d0 = ray_dir(params, p0);
    let d1 = ray_dir(params, p1);
    let d2 = ray_dir(params, p2);
    let d3 = ray_dir(params, p3);
    var b0 = start(p0.y * w + p0.x, true);
    var b1 = start(p1.y * w + p1.x, in1);
    var b2 = start(p2.y * w + p2.x, in2);
    var b3 = start(p3.y * w + p3.x, in3);
    let end = params.tri_first + params.tri_count;
    if (params.shared_origin != 0u) {
        // Pinhole: one origin for all four rays.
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
        }
    } else {
        let o0 = ray_origin(params, p0);
        let o1 = ray_origin(params, p1);
        let o2 = ray_origin(params, p2);
        let o3 = ray_origin(params, p3);
        for (var i = params.tri_first; i < end; i = i + 1u) {
            let tri = triangles[i];
            let a = positions[tri.x].xyz;
            let b = positions[tri.y].xyz;
            let c = positions[tri.z].xyz;
            b0 = keep(intersect(o0, d0, i, a, b, c), i, b0);
            b1 = keep(intersect(o1, d1, i, a, b, c), i, b1);
            b2 = keep(intersect(o2, d2, i, a, b, c), i, b2);
            b3 = keep(intersect(o3, d3, i, a, b, c), i, b3);
        }
    }
    hits[p0.y * w + p0.x] = b0;
    if (in1) {
        hits[p1.y * w + p1.x] = b1;
    }
    if (in2) {
        hits[p2.y * w + p2.x] = b2;
    }
    if (in3) {
        hits[p3.y * w + p3.x] = b3;
    }
}
