// The continuation of a walk that ran out of budget (src/gpu/plan.rs, "the budget"): one ray,
// STACKLESS, in the fixed depth-first order of the node layout (first child first), leaving a
// subtree through its escape index (src/accel/escape.rs, binding 13). Composed after
// bvh_walk.wgsl (Lane, lane_entry, lane_test). Its whole state between dispatches is the next
// node (`resume.next`) and the nearest hit so far, carried in the pass's output.
//
// The leaf's per-triangle test is a hook, `fn visit(l: ptr<function, Lane>, k: u32) -> bool`,
// that the entry point's module supplies (composition: one walk, many visitors): it tests
// reordered triangle k against the lane and returns true to end the walk there (any hit). The
// nearest-hit visitor (visit_nearest.wgsl) keeps `best`, which the box test bounds; the
// all-hits visitors (hits_bvh.wgsl) leave `best` at t_max, so every box in range is entered.
// A walk ended by its visitor returns BVH_DONE.
//
// Same answer as the stack walk, bit for bit (nearest-hit visitor): the nearest hit under `bvh_keep` does not depend
// on the order triangles are tested in, a subtree is skipped under the same inclusive box test
// against the nearest hit so far (a real hit, so no accepted hit is lost), and each node is
// entered, each triangle tested, at most once per walk.
//
// The budget: ONE loop, each iteration one step (a node entered or skipped, or a triangle
// tested), so a SIMD group's back-edges are the most steps any of its lanes takes, at most
// `budget` + 1. A leaf is entered only if all its triangles fit in the budget left, so the
// state never points inside a leaf, and a dispatch that does not finish a ray has taken more
// than budget - 1 - MAX_LEAF steps of it: the host records enough dispatches for the whole tree
// (src/gpu/plan.rs `resume_dispatches`).

// Walks lane `l` (of ray `ray`, whose state the two-level walk keeps more of; one level needs
// only `start`) from node `start` for at most `budget` steps; the node to resume at, or
// BVH_DONE once the walk is over.
fn resume_walk(l: ptr<function, Lane>, ray: u32, start: u32, budget: u32) -> u32 {
    var node = start;
    var steps = 0u;
    // The leaf's triangles still to test: k .. end.
    var k = 0u;
    var end = 0u;
    loop {
        if (k < end) {
            let stop = visit(l, k);
            k = k + 1u;
            steps = steps + 1u;
            if (stop) {
                node = BVH_DONE;
                break;
            }
            continue;
        }
        if (node == BVH_DONE || steps >= budget) {
            break;
        }
        let n = load_node(node);
        if (!lane_entry(*l, n, true).hit) {
            node = escapes[node];
        } else if (n.count == BVH_INNER) {
            node = node + 1u;
        } else if (steps + 1u + n.count > budget) {
            break;
        } else {
            k = n.index;
            end = k + n.count;
            node = escapes[node];
        }
        steps = steps + 1u;
    }
    return node;
}
