// Entry point: primary rays against a plain triangle list, one chunk of triangles per dispatch.
// Composed after common.wgsl, scene_bindings.wgsl and the intersection method's file
// (src/shaders/mod.rs `cast_module`).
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
// 1.21-1.27 G tests/s (`tuvcast bench`). The block's rays are arrays walked by loops of
// constant trip count, which the compiler unrolls into the same eight inlined tests as a
// hand-unrolled body.

@group(0) @binding(0) var<uniform> params: CastParams;
@group(0) @binding(3) var<storage, read_write> hits: array<Hit>;

// Rays per invocation: a 4x2 pixel block, ray j at (j % 4, j / 4).
const BLOCK: u32 = 8u;

// One invocation's rays and their nearest hits so far.
struct Block {
    o: array<vec3<f32>, BLOCK>,
    d: array<vec3<f32>, BLOCK>,
    best: array<Hit, BLOCK>,
}

fn keep(h: Isect, id: u32, best: Hit) -> Hit {
    if (in_range(h, params.t_min, params.t_max) && closer(h.t, id, best)) {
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

// The chunk's triangles against the block's rays: each triangle loaded once for all of them.
fn cast_block(blk: ptr<function, Block>) {
    let end = params.tri_first + params.tri_count;
    for (var i = params.tri_first; i < end; i = i + 1u) {
        let tri = triangles[i];
        let a = positions[tri.x].xyz;
        let b = positions[tri.y].xyz;
        let c = positions[tri.z].xyz;
        for (var j = 0u; j < BLOCK; j = j + 1u) {
            (*blk).best[j] = keep(intersect((*blk).o[j], (*blk).d[j], i, a, b, c), i, (*blk).best[j]);
        }
    }
}

@compute @workgroup_size(8, 8, 1)
fn cast_primary(@builtin(global_invocation_id) gid: vec3<u32>) {
    let q = params.tile_origin + vec2<u32>(4u, 2u) * gid.xy;
    let tile_end = params.tile_origin + params.tile_size;
    if (q.x >= tile_end.x || q.y >= tile_end.y) {
        return;
    }
    let w = params.image_size.x;
    var px: array<vec2<u32>, BLOCK>;
    var inside: array<bool, BLOCK>;
    var blk: Block;
    for (var j = 0u; j < BLOCK; j = j + 1u) {
        px[j] = q + vec2<u32>(j & 3u, j >> 2u);
        inside[j] = px[j].x < tile_end.x && px[j].y < tile_end.y;
        blk.d[j] = ray_dir(params, px[j]);
        blk.best[j] = start(px[j].y * w + px[j].x, inside[j]);
    }
    // Two calls of one loop, so that the pinhole's copy sees a single origin and shares the
    // method's origin terms across the block.
    if (params.shared_origin != 0u) {
        let o = ray_origin(params, px[0]);
        for (var j = 0u; j < BLOCK; j = j + 1u) {
            blk.o[j] = o;
        }
        cast_block(&blk);
    } else {
        for (var j = 0u; j < BLOCK; j = j + 1u) {
            blk.o[j] = ray_origin(params, px[j]);
        }
        cast_block(&blk);
    }
    for (var j = 0u; j < BLOCK; j = j + 1u) {
        if (inside[j]) {
            hits[px[j].y * w + px[j].x] = blk.best[j];
        }
    }
}
