// The wide walk's hooks (wide_walk.wgsl) for the 2x2 quad packet of cast_bvh_quad.wgsl: its
// loops over the four rays are counted, one in `wide_keeps`, one in each of a node's four
// `packet_enters`, and per triangle of `packet_leaf` the triangle loop's step plus one over the
// rays.

const WIDE_POP_STEPS: u32 = QUAD;
const WIDE_NODE_STEPS: u32 = 4u * QUAD;
const WIDE_LEAF_STEPS: u32 = 1u + QUAD;

// Whether any live ray of the quad may still accept a hit at or beyond t (inclusive: ties).
fn wide_keeps(p: ptr<function, Packet>, t: f32) -> bool {
    var keep = false;
    for (var j = 0u; j < QUAD; j = j + 1u) {
        keep = keep || ((*p).live[j] && t <= (*p).lanes[j].best.hit.t);
    }
    return keep;
}
