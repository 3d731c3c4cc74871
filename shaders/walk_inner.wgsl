// The stack walks' step at an inner node, shared by the one-level walk (bvh_walk.wgsl) and the
// two-level one (tlas_walk.wgsl), over the packet interface of bvh_walk.wgsl: which children
// the packet takes, the preferred one entered and the other pushed. Composed after the walk,
// whose `WALK_STACK` sizes the stack.
//
// One fetch per node visited: the two children's records, loaded for their box tests, already
// hold their `index` and `count`, so the step hands the entered child's record on to the next
// step (`WalkStep`) instead of the walk loading it again (on lavapipe every word fetched at a
// varying address costs a per-lane loop: an inner step loads 16 words, not 24).

// What `walk_inner` returns where the packet takes neither child: pop.
const WALK_POP: u32 = 0xffffffffu;

// Where the walk goes next: node `at` with its record `node`, or WALK_POP (`node` unread).
// Also what a packet's `packet_resumes` gives for a popped node.
struct WalkStep {
    at: u32,
    node: BvhNode,
}

// Node `at` (record `n`) where `take`, else WALK_POP.
fn walk_step_if(take: bool, at: u32, n: BvhNode) -> WalkStep {
    return WalkStep(select(WALK_POP, at, take), n);
}

// Inner node `n` (at `node`): the child to enter next, with its record, and the other pushed
// on `stack` at `*sp` where both are taken; WALK_POP where neither is.
fn walk_inner(p: ptr<function, Packet>, node: u32, n: BvhNode, stack: ptr<function, array<u32, WALK_STACK>>, sp: ptr<function, u32>) -> WalkStep {
    let ia = node + 1u;
    let ib = n.index;
    let na = load_node(ia);
    let nb = load_node(ib);
    let ea = packet_enters(p, na);
    let eb = packet_enters(p, nb);
    let ha = packet_takes(ea);
    let hb = packet_takes(eb);
    if (ha && hb) {
        var far = ib;
        var far_e = eb;
        var near = WalkStep(ia, na);
        if (packet_prefers(eb, ea)) {
            far = ia;
            far_e = ea;
            near = WalkStep(ib, nb);
        }
        (*stack)[*sp] = far;
        packet_push(p, *sp, far_e);
        *sp = *sp + 1u;
        return near;
    }
    if (ha) {
        return WalkStep(ia, na);
    }
    return walk_step_if(hb, ib, nb);
}
