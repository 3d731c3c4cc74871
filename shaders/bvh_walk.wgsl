// The BVH's stack-and-pop traversal, written once for every BVH kernel (src/shaders/mod.rs,
// the traversal interface). Composed after common.wgsl, src/accel/bvh.wgsl (node struct, slab
// test), scene_bindings.wgsl, bvh_bindings.wgsl, bvh_lane.wgsl and the method with its `intersect` glue; the
// kernel's file, composed after this one, supplies the ray packet that the walk serves:
//
//   struct Packet                  (or `alias Packet = ...`) the rays and their nearest hits
//   fn packet_enters(p: ptr<function, Packet>, n: BvhNode) -> NodeEntry
//       this invocation's view of node n: whether its rays can accept a hit in it, and from
//       which entry distance;
//   fn packet_takes(e: NodeEntry) -> bool
//       whether the walk enters a node so seen (for a subgroup-wide walk: any lane's view);
//   fn packet_prefers(b: NodeEntry, a: NodeEntry) -> bool
//       whether, both taken, child b is entered before child a (the nearer first);
//       (these two come from bvh_walk_local.wgsl for a packet held by one invocation)
//   fn packet_push(p: ptr<function, Packet>, i: u32, e: NodeEntry)
//       a far child seen as `e` is pushed at stack entry i (a one-ray packet keeps e.t);
//   fn packet_resumes(p: ptr<function, Packet>, node: u32, i: u32) -> WalkStep
//       the node popped from entry i with its record (`load_node`) where it is still worth
//       entering, else WALK_POP (`walk_step_if`, walk_inner.wgsl): a one-ray packet compares
//       the kept distance with its nearest hit and loads the node only then, a many-ray one
//       loads and re-tests it (so it keeps nothing: a per-lane stack store costs as much as a
//       node test); either way the record it gives is the next step's, not loaded again;
//   fn packet_leaf(p: ptr<function, Packet>, first: u32, end: u32)
//       tests reordered triangles first..end against the packet's rays.
//
// Same answers as the plain triangle list, bit for bit: the leaves run the same `intersect`, a
// hit is accepted under the same rule (`bvh_keep`: t_min < t < t_max, then `closer` on the
// ORIGINAL id from `tri_ids`), and a box is skipped only when the widened slab test proves that
// none of its triangles can be accepted (see src/accel/ray_box.rs). A packet's rays visit a
// superset of the nodes each one's own traversal would, so every ray's answer is the same.
//
// One fetch per node visited: the root is loaded once, and every later node's record comes
// from the step that chose it (`walk_inner`'s box tests, or `packet_resumes` on a pop).
//
// Bounds (the modules are created without naga's checks): every node is entered at most once
// per walk, so the loop runs at most `node_count` times; the stack never holds more than the
// tree's depth, which the host checks is <= BVH_MAX_STACK; leaves hold few triangles.
//
// The budget (Mesa 22.3's llvmpipe ends every loop of an invocation once the invocation's
// loops have taken 65,535 back-edges in all; an invocation there is a SIMD group of W <= 16
// lanes, and a loop iterates while any of its lanes is in it). The walk counts its steps:
// one per node entered, one per triangle tested, one per stack entry popped, i.e. one per
// iteration of each of its three loops. It stops, unfinished, at the first node it would enter
// with `budget` steps taken, so an invocation takes at most budget + 1 + MAX_LEAF (64) +
// BVH_MAX_STACK steps. A group's back-edges are at most the outer loop's (the most any lane
// takes) plus, for each outer iteration, the leaf and pop loops' (the most any lane takes in
// that iteration, at most the sum over lanes): in all at most W times the most steps any lane
// takes. The host gives budget = its budget / (W + 1) - 97 (src/gpu/budget.rs `walk_budget`, W
// the adapter's subgroup size, 16 where unknown), so a group stays under W / (W + 1) of the
// host's budget, itself at most 65,000. An unfinished walk keeps
// its nearest hit so far (a real hit: an upper bound), and the host's continuation finishes it
// (bvh_resume.wgsl). A subgroup-wide walk counts the same steps in every lane, so it stops in
// uniform control flow.

// Entries of the walk's stack (and of a packet's per-entry store): the tree's depth bound.
const WALK_STACK: u32 = BVH_MAX_STACK;

// The world-space form of normal `n` of the triangle in `t.slot`: one BVH is in world space.
fn world_normal(t: Traced, n: vec3<f32>) -> vec3<f32> {
    return n;
}

// The walk of the packet, at most `budget` steps (the bound above); whether it finished.
fn walk_packet(p: ptr<function, Packet>, budget: u32) -> bool {
    var n = load_node(0u);
    if (!packet_takes(packet_enters(p, n))) {
        return true;
    }
    // Pending far children (the packet keeps what else it needs per entry).
    var stack_node: array<u32, WALK_STACK>;
    var sp = 0u;
    var node = 0u;
    var steps = 0u;
    for (var it = 0u; it < bvh.node_count; it = it + 1u) {
        if (steps >= budget) {
            return false;
        }
        steps = steps + 1u;
        if (n.count != BVH_INNER) {
            packet_leaf(p, n.index, n.index + n.count);
            steps = steps + n.count;
        } else {
            let next = walk_inner(p, node, n, &stack_node, &sp);
            if (next.at != WALK_POP) {
                node = next.at;
                n = next.node;
                continue;
            }
        }
        // Pop the next pending node that the packet can still accept a hit in.
        var found = false;
        while (sp > 0u) {
            sp = sp - 1u;
            steps = steps + 1u;
            let r = packet_resumes(p, stack_node[sp], sp);
            if (r.at != WALK_POP) {
                node = r.at;
                n = r.node;
                found = true;
                break;
            }
        }
        if (!found) {
            return true;
        }
    }
    // Only a tree with more node entries than nodes gets here; `build` makes none.
    return true;
}
