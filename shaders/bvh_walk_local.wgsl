// The walk's decisions for a packet held by ONE invocation (trace_bvh.wgsl's single ray,
// cast_bvh_quad.wgsl's four): its own view of a node is the packet's (bvh_walk.wgsl, the
// packet interface). A subgroup-wide packet (cast_bvh_subgroup.wgsl) brings its own.

fn packet_takes(e: NodeEntry) -> bool {
    return e.hit;
}

fn packet_prefers(b: NodeEntry, a: NodeEntry) -> bool {
    return b.t < a.t;
}
