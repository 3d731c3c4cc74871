// Traversal: the BVH, one ray per walk (src/shaders/mod.rs, the traversal interface). The
// packet of bvh_walk.wgsl is a single lane; it keeps each pushed child's entry distance, so a
// popped node is re-entered by comparing that distance with the nearest hit so far, without
// loading the node again.

alias Packet = Lane;

fn packet_enters(p: ptr<function, Packet>, n: BvhNode) -> NodeEntry {
    return lane_entry(*p, n, true);
}

fn packet_resumes(p: ptr<function, Packet>, node: u32, t: f32) -> bool {
    return t <= (*p).best.hit.t;
}

fn packet_leaf(p: ptr<function, Packet>, first: u32, end: u32) {
    (*p).best = lane_leaf(*p, first, end, true);
}

// The nearest hit of one ray with t_min < t < t_max, ties to the smaller original id, starting
// from `start`. The BVH covers the whole scene, so `span` is not read: the host plans one
// chunk (the walk bounds its own loop iterations). `slot` is the reordered index.
fn trace(o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32, start: Hit, span: vec2<u32>) -> Traced {
    var p = lane(o, d, t_min, t_max, start);
    bvh_walk(&p);
    return p.best;
}
