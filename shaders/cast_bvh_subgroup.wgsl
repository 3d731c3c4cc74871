// Entry point: primary rays through the BVH with SUBGROUP-SHARED traversal. Composed like
// cast_bvh.wgsl, with this file's packet for bvh_walk.wgsl instead of trace_bvh.wgsl
// (src/shaders/mod.rs `bvh_subgroup_module`); needs wgpu::Features::SUBGROUP.
//
// The lanes of a subgroup (8 on lavapipe: a 4x2 pixel block here) walk ONE node stream: a child
// is entered when any lane's ray overlaps it (`subgroupAny`), the nearer child first by the
// lanes' smallest entry distance (`subgroupMin`), and a popped node is re-tested against every
// lane's current best. The node index, the stack and the leaf's triangle indices are then
// subgroup-uniform, so the compiler loads them once per subgroup instead of gathering per lane.
// Each lane still tests its own ray with the same `intersect` and the same acceptance rule, and
// visits a superset of the nodes its own traversal would (never skipping one its ray overlaps),
// so every pixel's answer is bit-identical to cast_bvh and to the plain list.

@group(0) @binding(0) var<uniform> params: CastParams;
@group(0) @binding(3) var<storage, read_write> hits: array<Hit>;

const SG_INF: f32 = 0x1p+127f;

// This invocation's lane; `live` is false past the tile's edge (it still takes part in the
// subgroup operations, but never steers the walk).
struct Packet {
    lane: Lane,
    live: bool,
}

// This lane's view; the subgroup operations come in `packet_takes` and `packet_prefers`, so
// that the smallest entry distance is only reduced where two children are both taken.
fn packet_enters(p: ptr<function, Packet>, n: BvhNode) -> NodeEntry {
    return lane_entry((*p).lane, n, (*p).live);
}

fn packet_takes(e: NodeEntry) -> bool {
    return subgroupAny(e.hit);
}

fn packet_prefers(b: NodeEntry, a: NodeEntry) -> bool {
    return subgroupMin(select(SG_INF, b.t, b.hit)) < subgroupMin(select(SG_INF, a.t, a.hit));
}

// Re-tested on pop (packet_resumes): nothing to keep.
fn packet_push(p: ptr<function, Packet>, i: u32, e: NodeEntry) {}

fn packet_resumes(p: ptr<function, Packet>, node: u32, i: u32) -> WalkStep {
    let n = load_node(node);
    return walk_step_if(packet_takes(packet_enters(p, n)), node, n);
}

fn packet_leaf(p: ptr<function, Packet>, first: u32, end: u32) {
    (*p).lane.best = lane_leaf((*p).lane, first, end, (*p).live);
}

// 64 invocations cover an 8x8 pixel tile; each subgroup of 8 a 4x2 block of it.
@compute @workgroup_size(64, 1, 1)
fn cast_bvh_subgroup(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let s = lid >> 3u;
    let local = vec2<u32>((s & 1u) * 4u + (lid & 3u), (s >> 1u) * 2u + ((lid >> 2u) & 1u));
    let g = wg.xy * 8u + local;
    let live = g.x < params.tile_size.x && g.y < params.tile_size.y;
    let px = params.tile_origin + select(vec2<u32>(0u), g, live);
    let start = Hit(params.t_max, 0.0, 0.0, MISS_ID);
    var p = Packet(lane(ray_origin(params, px), ray_dir(params, px), params.t_min, params.t_max, start), live);
    // The walk is subgroup-uniform, so is its step count: the subgroup stops as one.
    let finished = walk_packet(&p, resume.head.walk_budget);
    if (live) {
        let i = px.y * params.image_size.x + px.x;
        hits[i] = p.lane.best.hit;
        first_pass_done(i, finished);
    }
}
