// The continuation of a two-level walk that ran out of budget: bvh_resume.wgsl's stackless walk
// over the combined node array (tlas_bindings.wgsl). The escape indices of each mesh's BVH end
// in BVH_DONE, which here means "leave the instance": the walk goes on at the escape of the
// top-level leaf it entered from. So a ray's state between dispatches is two words: the next
// node (`resume.next[ray]`), and while that node is inside an instance, the top-level leaf
// (`resume.next[resume.head.rays + ray]`), from which the instance is found again.
//
// The leaf's test is bvh_resume.wgsl's `visit` hook, in the instance's space (the lane's `inst`
// and `id_base` say which); a walk its visitor ends returns BVH_DONE from wherever it is.
//
// Same answer as the stack walk (the argument of bvh_resume.wgsl, per level), and the same
// budget: one loop, one step per iteration (a node entered or skipped, a triangle tested, an
// instance left), a leaf entered only when all its triangles fit.

fn resume_walk(l: ptr<function, Lane>, ray: u32, start: u32, budget: u32) -> u32 {
    let world = world_ray(*l);
    let leaf_at = resume.head.rays + ray;
    var node = start;
    var leaf = 0u;
    var inside = false;
    if (node != BVH_DONE && !is_top(node)) {
        leaf = resume.next[leaf_at];
        *l = entered(*l, world, load_node(leaf).index);
        inside = true;
    }
    var steps = 0u;
    var k = 0u;
    var end = 0u;
    loop {
        if (k < end) {
            let stop = visit(l, k);
            k = k + 1u;
            steps = steps + 1u;
            if (stop) {
                node = BVH_DONE;
                inside = false;
                break;
            }
            continue;
        }
        if (steps >= budget) {
            break;
        }
        if (node == BVH_DONE) {
            if (!inside) {
                break;
            }
            // The instance's BVH is done: on at the top-level leaf's escape.
            *l = left(*l, world);
            inside = false;
            node = escapes[leaf];
            steps = steps + 1u;
            continue;
        }
        let n = load_node(node);
        if (!lane_entry(*l, n, true).hit) {
            node = escapes[node];
        } else if (n.count == BVH_INNER) {
            node = node + 1u;
        } else if (is_top(node)) {
            if (n.count == 1u) {
                leaf = node;
                *l = entered(*l, world, n.index);
                inside = true;
                node = instances[n.index].root;
            } else {
                node = escapes[node];
            }
        } else if (steps + 1u + n.count > budget) {
            break;
        } else {
            k = n.index;
            end = k + n.count;
            node = escapes[node];
        }
        steps = steps + 1u;
    }
    // Out of budget just as an instance's BVH ended: leave it now, so that BVH_DONE is
    // returned only for a finished walk.
    if (inside && node == BVH_DONE) {
        node = escapes[leaf];
        inside = false;
    }
    if (inside) {
        resume.next[leaf_at] = leaf;
    }
    *l = left(*l, world);
    return node;
}
