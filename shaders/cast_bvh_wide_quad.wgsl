// Entry point: primary rays through the 4-wide quantized BVH, a 2x2 pixel QUAD per invocation
// sharing one wide walk (wide_walk.wgsl with this file's packet; src/shaders/mod.rs
// `bvh_wide_quad_module`). A child is entered when any of the four rays overlaps its box, the
// nearer first by the four's smallest entry distance; a popped child is skipped only when its
// entry distance is beyond all four nearest hits. Each ray runs the same `intersect` with the
// same acceptance rule on a superset of the leaves its own walk would test, so every pixel is
// bit-identical to the plain list. One budget for the quad: an unfinished walk leaves its
// four rays to the binary continuation.

@group(0) @binding(0) var<uniform> params: CastParams;
@group(0) @binding(3) var<storage, read_write> hits: array<Hit>;

const WIDE_QUAD: u32 = 4u;

// Lane j is pixel (j % 2, j / 2) of the quad; `live[j]` is false past the tile's edge (lane 0
// never is).
struct WidePacket {
    lanes: array<Lane, WIDE_QUAD>,
    live: array<bool, WIDE_QUAD>,
}

// The loops over the four rays: one in `wide_keeps`, one in each of a node's four
// `wide_sees`, and per triangle of a leaf the triangle loop's own step plus one over the rays.
const WIDE_POP_STEPS: u32 = WIDE_QUAD;
const WIDE_NODE_STEPS: u32 = 4u * WIDE_QUAD;
const WIDE_LEAF_STEPS: u32 = 1u + WIDE_QUAD;

fn wide_sees(p: ptr<function, WidePacket>, b: BvhNode, live: bool) -> NodeEntry {
    var e = WIDE_FAR;
    for (var j = 0u; j < WIDE_QUAD; j = j + 1u) {
        let lj = lane_entry((*p).lanes[j], b, live && (*p).live[j]);
        e = min(e, select(WIDE_FAR, lj.t, lj.hit));
    }
    return NodeEntry(e < WIDE_FAR, e);
}

fn wide_keeps(p: ptr<function, WidePacket>, t: f32) -> bool {
    var keep = false;
    for (var j = 0u; j < WIDE_QUAD; j = j + 1u) {
        keep = keep || ((*p).live[j] && t <= (*p).lanes[j].best.hit.t);
    }
    return keep;
}

fn wide_leaf(p: ptr<function, WidePacket>, first: u32, end: u32) {
    for (var k = first; k < end; k = k + 1u) {
        let v = load_tri_verts(k);
        for (var j = 0u; j < WIDE_QUAD; j = j + 1u) {
            let l = (*p).lanes[j];
            let h = intersect(l.o, l.d, k, v.a, v.b, v.c);
            (*p).lanes[j].best = lane_keep(l, h, k, (*p).live[j]);
        }
    }
}

@compute @workgroup_size(8, 8, 1)
fn cast_bvh_wide_quad(@builtin(global_invocation_id) gid: vec3<u32>) {
    let q = 2u * gid.xy;
    if (q.x >= params.tile_size.x || q.y >= params.tile_size.y) {
        return;
    }
    let start = Hit(params.t_max, 0.0, 0.0, MISS_ID);
    var p: WidePacket;
    for (var j = 0u; j < WIDE_QUAD; j = j + 1u) {
        let g = q + vec2<u32>(j & 1u, j >> 1u);
        let px = params.tile_origin + g;
        p.lanes[j] = lane(ray_origin(params, px), ray_dir(params, px), params.t_min, params.t_max, start);
        p.live[j] = g.x < params.tile_size.x && g.y < params.tile_size.y;
    }
    let finished = wide_walk(&p, resume.head.walk_budget);
    for (var j = 0u; j < WIDE_QUAD; j = j + 1u) {
        let px = params.tile_origin + q + vec2<u32>(j & 1u, j >> 1u);
        if (p.live[j]) {
            let i = px.y * params.image_size.x + px.x;
            hits[i] = p.lanes[j].best.hit;
            first_pass_done(i, finished);
        }
    }
}
