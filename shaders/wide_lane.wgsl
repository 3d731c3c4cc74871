// The wide walk's hooks (wide_walk.wgsl) for the one-ray packet of trace_bvh.wgsl. Its node
// tests are straight-line code, so its only loop is the leaf's, one step a triangle.

const WIDE_POP_STEPS: u32 = 0u;
const WIDE_NODE_STEPS: u32 = 0u;
const WIDE_LEAF_STEPS: u32 = 1u;

// Inclusive: a tie at the nearest distance (a smaller id) must still be seen.
fn wide_keeps(p: ptr<function, Packet>, t: f32) -> bool {
    return t <= (*p).lane.best.hit.t;
}
