// Traversal: the BVH, one ray per walk (src/shaders/mod.rs, the traversal interface), over
// one level (bvh_walk.wgsl) or two (tlas_walk.wgsl, with tlas_lane.wgsl). The packet of the
// walk is a single lane; it keeps each pushed child's entry distance, so a
// popped node is re-entered by comparing that distance with the nearest hit so far, and loaded
// only where it is.

struct Packet {
    lane: Lane,
    // Entry distance of each pending far child, by stack entry (WALK_STACK: the walk's).
    stack_t: array<f32, WALK_STACK>,
    // In two levels, the world ray while the lane walks inside an instance (tlas_lane.wgsl).
    world: WorldRay,
}

fn packet_enters(p: ptr<function, Packet>, n: BvhNode) -> NodeEntry {
    return lane_entry((*p).lane, n, true);
}

fn packet_push(p: ptr<function, Packet>, i: u32, e: NodeEntry) {
    (*p).stack_t[i] = e.t;
}

// The kept distance decides, so a node that is not re-entered is not loaded.
fn packet_resumes(p: ptr<function, Packet>, node: u32, i: u32) -> WalkStep {
    if ((*p).stack_t[i] <= (*p).lane.best.hit.t) {
        return WalkStep(node, load_node(node));
    }
    return walk_step_if(false, node, BvhNode());
}

fn packet_leaf(p: ptr<function, Packet>, first: u32, end: u32) {
    (*p).lane.best = lane_leaf((*p).lane, first, end, true);
}

// One ray's walk within a step budget (bvh_walk.wgsl, the budget): its nearest hit so far and
// whether the walk finished (`Walked`, bvh_lane.wgsl). The BVH's entry points call this with
// their budget.
fn trace_budgeted(o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32, start: Hit, budget: u32) -> Walked {
    var p: Packet;
    p.lane = lane(o, d, t_min, t_max, start);
    let finished = walk_packet(&p, budget);
    return Walked(p.lane.best, finished);
}

// The traversal contract's `trace()` (src/shaders/mod.rs): the nearest hit of one ray with
// t_min < t < t_max, ties to the smaller original id, starting from `start`; `slot` is the
// reordered index. The BVH covers the whole scene, so `span` is not read. Unbudgeted (only the
// node count bounds it), so no entry point calls it: they call `trace_budgeted`, whose
// unfinished rays the host's continuation completes.
fn trace(o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32, start: Hit, span: vec2<u32>) -> Traced {
    return trace_budgeted(o, d, t_min, t_max, start, 0xffffffffu).traced;
}
