// The stack walks' step at an inner node, shared by the one-level walk (bvh_walk.wgsl) and the
// two-level one (tlas_walk.wgsl), over the packet interface of bvh_walk.wgsl: which children
// the packet takes, the preferred one entered and the other pushed. Composed after the walk,
// whose `WALK_STACK` sizes the stack.

// What `walk_inner` returns where the packet takes neither child: pop.
const WALK_POP: u32 = 0xffffffffu;

// Inner node `n` (at `node`): the child to enter next, with the other pushed on `stack` at
// `*sp` where both are taken; WALK_POP where neither is.
fn walk_inner(p: ptr<function, Packet>, node: u32, n: BvhNode, stack: ptr<function, array<u32, WALK_STACK>>, sp: ptr<function, u32>) -> u32 {
    let ia = node + 1u;
    let ib = n.index;
    let ea = packet_enters(p, load_node(ia));
    let eb = packet_enters(p, load_node(ib));
    let ha = packet_takes(ea);
    let hb = packet_takes(eb);
    if (ha && hb) {
        var far = ib;
        var far_e = eb;
        var near = ia;
        if (packet_prefers(eb, ea)) {
            far = ia;
            far_e = ea;
            near = ib;
        }
        (*stack)[*sp] = far;
        packet_push(p, *sp, far_e);
        *sp = *sp + 1u;
        return near;
    }
    if (ha) {
        return ia;
    }
    if (hb) {
        return ib;
    }
    return WALK_POP;
}
