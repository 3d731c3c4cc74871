// The two-level walk (src/shaders/mod.rs, the traversal interface; the layout:
// tlas_bindings.wgsl): bvh_walk.wgsl's stack walk, generic over the same ray packet, over the
// combined node array. In a top-level leaf the packet moves into its instance's object space
// (`packet_enter_instance`) and walks the mesh's BVH, nearer child first, with one stack for
// both levels; when the walk pops back below the entries it had on entering, the packet
// returns to world space (`packet_leave_instance`). Hits compare in world t throughout and ids
// are the flattened scene's (`id_base`), so the acceptance rule is the one-level walk's.
//
// The packet supplies, besides bvh_walk.wgsl's interface:
//   fn packet_enter_instance(p: ptr<function, Packet>, slot: u32)
//       every ray of the packet into instance `slot`'s space, keeping its world ray;
//   fn packet_leave_instance(p: ptr<function, Packet>)
//       every ray back to its world ray.
// (tlas_lane.wgsl for trace_bvh.wgsl's one ray, tlas_quad.wgsl for cast_bvh_quad.wgsl's four.)
//
// Bounds (the modules are created without naga's checks): each top-level node is entered at
// most once per walk, and each instance's nodes at most once per entry of the instance, which
// happens at most once; the stack holds at most the top level's depth plus a mesh's, each
// <= BVH_MAX_STACK (the host checks both), so WALK_STACK is twice the one-level one. The budget
// is bvh_walk.wgsl's, counted the same way (a node entered, a triangle tested, an entry
// popped), so the host's bound holds unchanged.

const WALK_STACK: u32 = 2u * BVH_MAX_STACK;

// Walks the packet from the top-level root for at most `budget` steps; whether it finished.
// The packet ends in world space either way.
fn walk_packet(p: ptr<function, Packet>, budget: u32) -> bool {
    // One fetch per node visited (bvh_walk.wgsl): `n` is always node `node`'s record.
    var n = load_node(0u);
    if (!packet_takes(packet_enters(p, n))) {
        return true;
    }
    var stack_node: array<u32, WALK_STACK>;
    var sp = 0u;
    // Inside an instance, stack entries from `base` up are its own.
    var inside = false;
    var base = 0u;
    var node = 0u;
    var steps = 0u;
    loop {
        if (steps >= budget) {
            if (inside) {
                packet_leave_instance(p);
            }
            return false;
        }
        steps = steps + 1u;
        if (n.count == BVH_INNER) {
            let next = walk_inner(p, node, n, &stack_node, &sp);
            if (next.at != WALK_POP) {
                node = next.at;
                n = next.node;
                continue;
            }
        } else if (is_top(node)) {
            // A top-level leaf holds one instance (or none, in an empty scene's root).
            if (n.count == 1u) {
                packet_enter_instance(p, n.index);
                let root = instances[n.index].root;
                let nr = load_node(root);
                if (packet_takes(packet_enters(p, nr))) {
                    inside = true;
                    base = sp;
                    node = root;
                    n = nr;
                    continue;
                }
                packet_leave_instance(p);
            }
        } else {
            packet_leaf(p, n.index, n.index + n.count);
            steps = steps + n.count;
        }
        // Pop the next pending node the packet can still accept a hit in, leaving the
        // instance when the pops reach the top level's entries.
        var found = false;
        while (sp > 0u) {
            if (inside && sp == base) {
                packet_leave_instance(p);
                inside = false;
            }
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
            if (inside) {
                packet_leave_instance(p);
            }
            return true;
        }
    }
    // Unreachable: every path through the loop continues or returns.
    return true;
}
