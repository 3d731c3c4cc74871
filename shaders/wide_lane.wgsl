// The wide walk's packet for ONE ray (wide_walk.wgsl, the packet interface): the lane itself.
// Its tests are straight-line code, so its only loop is the leaf's, one step a triangle.

alias WidePacket = Lane;

const WIDE_POP_STEPS: u32 = 0u;
const WIDE_NODE_STEPS: u32 = 0u;
const WIDE_LEAF_STEPS: u32 = 1u;

fn wide_sees(p: ptr<function, Lane>, b: BvhNode, live: bool) -> NodeEntry {
    return lane_entry(*p, b, live);
}

// Inclusive: a tie at the nearest distance (a smaller id) must still be seen.
fn wide_keeps(p: ptr<function, Lane>, t: f32) -> bool {
    return t <= (*p).best.hit.t;
}

fn wide_leaf(p: ptr<function, Lane>, first: u32, end: u32) {
    (*p).best = lane_leaf(*p, first, end, true);
}
