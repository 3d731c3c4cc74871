// Entry point: primary rays through the BVH, a 2x2 pixel QUAD per invocation sharing one walk
// (composed like cast_bvh.wgsl, with this file's packet for bvh_walk.wgsl instead of
// trace_bvh.wgsl; src/shaders/mod.rs `bvh_quad_module`).
//
// The four rays walk one node stream: a child is entered when any of the four rays overlaps
// it, the nearer child first by the four rays' smallest entry distance, and a popped node is
// re-tested against all four rays' current best. Node loads, the stack and the leaf's triangle
// loads are shared by four rays; each ray still runs the same `intersect` with the same
// acceptance rule and visits a superset of the nodes its own traversal would, so every pixel's
// answer is bit-identical to cast_bvh and to the plain list.

@group(0) @binding(0) var<uniform> params: CastParams;
@group(0) @binding(3) var<storage, read_write> hits: array<Hit>;

const QUAD_INF: f32 = 0x1p+127f;
const QUAD: u32 = 4u;

// Lane j is pixel (j % 2, j / 2) of the quad; `live[j]` is false past the tile's edge (lane 0
// never is).
struct Packet {
    lanes: array<Lane, QUAD>,
    live: array<bool, QUAD>,
    // In two levels, each lane's world ray while the quad walks inside an instance
    // (tlas_quad.wgsl).
    worlds: array<WorldRay, QUAD>,
}

fn packet_enters(p: ptr<function, Packet>, n: BvhNode) -> NodeEntry {
    var e = QUAD_INF;
    for (var j = 0u; j < QUAD; j = j + 1u) {
        let lj = lane_entry((*p).lanes[j], n, (*p).live[j]);
        e = min(e, select(QUAD_INF, lj.t, lj.hit));
    }
    return NodeEntry(e < QUAD_INF, e);
}

// Re-tested on pop (packet_resumes): nothing to keep.
fn packet_push(p: ptr<function, Packet>, i: u32, e: NodeEntry) {}

fn packet_resumes(p: ptr<function, Packet>, node: u32, i: u32) -> WalkStep {
    let n = load_node(node);
    return walk_step_if(packet_takes(packet_enters(p, n)), node, n);
}

fn packet_leaf(p: ptr<function, Packet>, first: u32, end: u32) {
    for (var k = first; k < end; k = k + 1u) {
        let v = load_tri_verts(k);
        for (var j = 0u; j < QUAD; j = j + 1u) {
            let l = (*p).lanes[j];
            let h = intersect(l.o, l.d, k, v.a, v.b, v.c);
            (*p).lanes[j].best = lane_keep(l, h, k, (*p).live[j]);
        }
    }
}

@compute @workgroup_size(8, 8, 1)
fn cast_bvh_quad(@builtin(global_invocation_id) gid: vec3<u32>) {
    let q = 2u * gid.xy;
    if (q.x >= params.tile_size.x || q.y >= params.tile_size.y) {
        return;
    }
    let start = Hit(params.t_max, 0.0, 0.0, MISS_ID);
    var p: Packet;
    for (var j = 0u; j < QUAD; j = j + 1u) {
        let g = q + vec2<u32>(j & 1u, j >> 1u);
        let px = params.tile_origin + g;
        p.lanes[j] = lane(ray_origin(params, px), ray_dir(params, px), params.t_min, params.t_max, start);
        p.live[j] = g.x < params.tile_size.x && g.y < params.tile_size.y;
    }
    // One budget for the quad: an unfinished walk leaves all four rays to the continuation.
    let finished = walk_packet(&p, resume.head.walk_budget);
    let w = params.image_size.x;
    for (var j = 0u; j < QUAD; j = j + 1u) {
        let px = params.tile_origin + q + vec2<u32>(j & 1u, j >> 1u);
        if (p.live[j]) {
            let i = px.y * w + px.x;
            hits[i] = p.lanes[j].best.hit;
            first_pass_done(i, finished);
        }
    }
}
