// Traversal: two levels, one ray per walk (src/shaders/mod.rs, the traversal interface; the
// layout: tlas_bindings.wgsl). The stack walk of bvh_walk.wgsl over the combined node array:
// in a top-level leaf the lane moves into its instance's object space (`enter_instance`) and
// walks the mesh's BVH, nearer child first, with one stack for both levels; when the walk pops
// back below the entries it had on entering, the lane returns to world space. Hits compare in
// world t throughout (the object-space ray keeps the parameter), ids are the flattened
// scene's (`id_base`), so the acceptance rule is the one-level walk's.
//
// Bounds (the modules are created without naga's checks): each top-level node is entered at
// most once per walk, and each instance's nodes at most once per entry of the instance, which
// happens at most once; the stack holds at most the top level's depth plus a mesh's, each
// <= BVH_MAX_STACK (the host checks both). The budget is bvh_walk.wgsl's, counted the same way
// (a node entered, a triangle tested, an entry popped), so the host's bound holds unchanged.

const TL_MAX_STACK: u32 = 64u;

// Walks lane `l` from the top-level root for at most `budget` steps; whether it finished. The
// lane ends in world space either way.
fn tlas_walk(l: ptr<function, Lane>, budget: u32) -> bool {
    if (!lane_entry(*l, load_node(0u), true).hit) {
        return true;
    }
    let world = world_ray(*l);
    var stack_node: array<u32, TL_MAX_STACK>;
    var stack_t: array<f32, TL_MAX_STACK>;
    var sp = 0u;
    // Inside an instance, stack entries from `base` up are its own.
    var inside = false;
    var base = 0u;
    var node = 0u;
    var steps = 0u;
    loop {
        if (steps >= budget) {
            leave_instance(l, world);
            return false;
        }
        let n = load_node(node);
        steps = steps + 1u;
        if (n.count == BVH_INNER) {
            let ia = node + 1u;
            let ib = n.index;
            let ea = lane_entry(*l, load_node(ia), true);
            let eb = lane_entry(*l, load_node(ib), true);
            if (ea.hit && eb.hit) {
                if (eb.t < ea.t) {
                    stack_node[sp] = ia;
                    stack_t[sp] = ea.t;
                    node = ib;
                } else {
                    stack_node[sp] = ib;
                    stack_t[sp] = eb.t;
                    node = ia;
                }
                sp = sp + 1u;
                continue;
            }
            if (ea.hit) {
                node = ia;
                continue;
            }
            if (eb.hit) {
                node = ib;
                continue;
            }
        } else if (is_top(node)) {
            // A top-level leaf holds one instance (or none, in an empty scene's root).
            if (n.count == 1u) {
                enter_instance(l, world, n.index);
                let root = instances[n.index].root;
                if (lane_entry(*l, load_node(root), true).hit) {
                    inside = true;
                    base = sp;
                    node = root;
                    continue;
                }
                leave_instance(l, world);
            }
        } else {
            (*l).best = lane_leaf(*l, n.index, n.index + n.count, true);
            steps = steps + n.count;
        }
        // Pop the next pending node the ray can still accept a hit in, leaving the instance
        // when the pops reach the top level's entries.
        var found = false;
        while (sp > 0u) {
            if (inside && sp == base) {
                leave_instance(l, world);
                inside = false;
            }
            sp = sp - 1u;
            steps = steps + 1u;
            if (stack_t[sp] <= (*l).best.hit.t) {
                node = stack_node[sp];
                found = true;
                break;
            }
        }
        if (!found) {
            leave_instance(l, world);
            return true;
        }
    }
    // Unreachable: every path through the loop continues or returns.
    return true;
}

// One ray's walk within a step budget (the budget: bvh_walk.wgsl). The two-level entry points
// call this with their budget, as the one-level ones call trace_bvh.wgsl's.
fn trace_budgeted(o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32, start: Hit, budget: u32) -> Walked {
    var l = lane(o, d, t_min, t_max, start);
    let finished = tlas_walk(&l, budget);
    return Walked(l.best, finished);
}

// The traversal contract's `trace()` (src/shaders/mod.rs): as trace_bvh.wgsl's, over two
// levels; `slot` is the reordered index and `inst` the instance's slot. Unbudgeted, so no entry
// point calls it.
fn trace(o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32, start: Hit, span: vec2<u32>) -> Traced {
    return trace_budgeted(o, d, t_min, t_max, start, 0xffffffffu).traced;
}
