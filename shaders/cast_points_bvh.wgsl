// Entry points: the point query over one or two BVH levels (src/gpu/points/, docs/query.md),
// composed after bvh_bindings.wgsl, tlas_bindings.wgsl (the instances, binding 15; over one
// BVH `bvh.tlas_nodes` is 0, so no node is a top-level one and the instances are never read),
// point_closest.wgsl and point_common.wgsl.
//
// `cast_points_bvh`: the first pass, one point per invocation, a near-first stack walk within
// the first pass's budget. `resume_points`: the STACKLESS continuation of every point the
// first pass left unfinished, from the root in the escape order of the node layout
// (src/accel/escape.rs, binding 13) with the carried best, dispatched indirectly (zero
// workgroups unless a point is unfinished, resume_arm.wgsl). The answer does not depend on the
// order: candidates are ordered by (squared distance, original id), each computed from the
// point and the triangle alone, and a box is skipped only when every triangle in it is
// provably farther than the best so far (`box_bound`, point_closest.wgsl). So the first pass
// alone, the continuation alone, or any mix give the same answer, bit for bit.
//
// Frames: distances are compared in scaled WORLD units. At the top level (and over one BVH)
// a box's gap is taken from the world point. Inside an instance the point is moved into object
// space by the instance's object-from-world rows and the object-space gap is scaled by a lower
// bound on the smallest singular value of the world-from-object map (`PointInstance.sigma`):
// |W x - W y| >= sigma |x - y|, so it bounds the world distance from below; the widening adds
// the object point's own rounding (relative to its coordinates, as the slab test's, see
// src/accel/ray_box.rs) and the world triangle's (each corner is W times the object corner in
// f32). The triangles themselves are always tested in world space.
//
// The budget (Mesa 22.3's loop limit, src/gpu/budget.rs): the first pass counts one step per
// node entered, per triangle tested and per stack entry popped (one per iteration of each of
// its three loops) and stops at the first node it would enter with `walk_budget` steps taken,
// so a lane takes at most walk_budget + 1 + MAX_LEAF + POINT_STACK steps; the host sizes
// `walk_budget` for that overshoot (src/gpu/points/plan.rs). The continuation is one loop of
// one step per iteration (a node entered or skipped, a triangle tested, an instance left) and
// enters a leaf only when all its triangles fit in the budget left, as bvh_resume.wgsl.

// Stack entries of the first pass: a top-level path, the marker of the instance entered and a
// mesh path, each at most BVH_MAX_STACK deep (the host checks both depths).
const POINT_STACK: u32 = 66u;
// The stack marker of an instance entered: popping it returns to the top level.
const POINT_LEAVE: u32 = 0xfffffffeu;
const NO_INST: u32 = 0xffffffffu;

// One point's walk: the world point, the point in the current frame, the factor from the
// frame's gaps to scaled world units and the frame's widening, the instance slot (NO_INST at
// the top) and the best candidate.
struct PointWalk {
    p: vec3<f32>,
    po: vec3<f32>,
    k: f32,
    pad: f32,
    inst: u32,
    best: Best,
}

fn world_pad() -> f32 {
    return POINT_PAD_REL * pparams.coord_scale * pparams.inv_scale;
}

fn walk_start(p: vec3<f32>) -> PointWalk {
    return PointWalk(p, p, pparams.inv_scale, world_pad(), NO_INST, no_best());
}

fn walk_enter(w: ptr<function, PointWalk>, slot: u32) {
    let g = instances[slot];
    let p = vec4<f32>((*w).p, 1.0);
    let po = vec3<f32>(dot(g.row0, p), dot(g.row1, p), dot(g.row2, p));
    let m = max(max(abs(po.x), abs(po.y)), abs(po.z));
    let k = inst_world[slot].sigma.x * pparams.inv_scale;
    (*w).po = po;
    (*w).k = k;
    (*w).pad = POINT_PAD_REL * (m + g.scale) * k + world_pad();
    (*w).inst = slot;
}

fn walk_leave(w: ptr<function, PointWalk>) {
    (*w).po = (*w).p;
    (*w).k = pparams.inv_scale;
    (*w).pad = world_pad();
    (*w).inst = NO_INST;
}

fn node_bound(w: PointWalk, n: BvhNode) -> f32 {
    return box_bound(box_gap(w.po, n.aabb_min, n.aabb_max), w.k, w.pad);
}

fn node_keeps(w: PointWalk, n: BvhNode) -> bool {
    return bound_keeps(node_bound(w, n), w.best.n.d2);
}

fn to_world(g: PointInstance, x: vec3<f32>) -> vec3<f32> {
    let v = vec4<f32>(x, 1.0);
    return vec3<f32>(dot(g.row0, v), dot(g.row1, v), dot(g.row2, v));
}

// Reordered triangle k's world corners; `inst` its instance slot in two levels.
fn world_tri(k: u32, inst: u32) -> PointTri {
    let v = load_tri_verts(k);
    if (pparams.two_level == 0u) {
        return PointTri(v.a, v.b, v.c);
    }
    let g = inst_world[inst];
    return PointTri(to_world(g, v.a), to_world(g, v.b), to_world(g, v.c));
}

// Reordered triangle k against the walk's best.
fn walk_test(w: ptr<function, PointWalk>, k: u32) {
    var id = tri_ids[k];
    if ((*w).inst != NO_INST) {
        id = id + instances[(*w).inst].first_id;
    }
    (*w).best = best_after((*w).best, (*w).p, world_tri(k, (*w).inst), id, k, (*w).inst);
}

// The first pass: at most `budget` steps (the bound above); whether the walk finished.
fn walk_first(w: ptr<function, PointWalk>, budget: u32) -> bool {
    var node = 0u;
    var n = load_node(0u);
    if (!node_keeps(*w, n)) {
        return true;
    }
    var stack_node: array<u32, POINT_STACK>;
    var stack_lb: array<f32, POINT_STACK>;
    var sp = 0u;
    var steps = 0u;
    loop {
        if (steps >= budget) {
            return false;
        }
        steps = steps + 1u;
        if (n.count == BVH_INNER) {
            let i0 = node + 1u;
            let i1 = n.index;
            let c0 = load_node(i0);
            let c1 = load_node(i1);
            let l0 = node_bound(*w, c0);
            let l1 = node_bound(*w, c1);
            let k0 = bound_keeps(l0, (*w).best.n.d2);
            let k1 = bound_keeps(l1, (*w).best.n.d2);
            if (k0 && k1) {
                // The nearer bound first (the first child on a tie); the other waits.
                let second = l1 < l0;
                stack_node[sp] = select(i1, i0, second);
                stack_lb[sp] = select(l1, l0, second);
                sp = sp + 1u;
                node = select(i0, i1, second);
                n = c0;
                if (second) {
                    n = c1;
                }
                continue;
            }
            if (k0 || k1) {
                node = select(i1, i0, k0);
                n = c1;
                if (k0) {
                    n = c0;
                }
                continue;
            }
        } else if (is_top(node)) {
            if (n.count == 1u) {
                walk_enter(w, n.index);
                let root = instances[n.index].root;
                let rn = load_node(root);
                if (node_keeps(*w, rn)) {
                    stack_node[sp] = POINT_LEAVE;
                    sp = sp + 1u;
                    node = root;
                    n = rn;
                    continue;
                }
                walk_leave(w);
            }
        } else {
            let end = n.index + n.count;
            for (var k = n.index; k < end; k = k + 1u) {
                walk_test(w, k);
            }
            steps = steps + n.count;
        }
        // Pop the next pending node that may still hold a better candidate.
        var found = false;
        while (sp > 0u) {
            sp = sp - 1u;
            steps = steps + 1u;
            let e = stack_node[sp];
            if (e == POINT_LEAVE) {
                walk_leave(w);
                continue;
            }
            if (bound_keeps(stack_lb[sp], (*w).best.n.d2)) {
                node = e;
                n = load_node(e);
                found = true;
                break;
            }
        }
        if (!found) {
            return true;
        }
    }
    return true;
}

// The continuation of point i from node `start` for at most `budget` steps: the node to
// resume at, or BVH_DONE once the walk is over. While the next node is inside an instance,
// the top-level leaf it entered from is kept at resume.next[rays + i] (tlas_resume.wgsl's
// state).
fn walk_resume(w: ptr<function, PointWalk>, i: u32, start: u32, budget: u32) -> u32 {
    let leaf_at = resume.head.rays + i;
    var node = start;
    var leaf = 0u;
    var inside = false;
    if (node != BVH_DONE && bvh.tlas_nodes != 0u && !is_top(node)) {
        leaf = resume.next[leaf_at];
        walk_enter(w, load_node(leaf).index);
        inside = true;
    }
    var steps = 0u;
    var k = 0u;
    var end = 0u;
    loop {
        if (k < end) {
            walk_test(w, k);
            k = k + 1u;
            steps = steps + 1u;
            continue;
        }
        if (steps >= budget) {
            break;
        }
        if (node == BVH_DONE) {
            if (!inside) {
                break;
            }
            walk_leave(w);
            inside = false;
            node = escapes[leaf];
            steps = steps + 1u;
            continue;
        }
        let n = load_node(node);
        if (!node_keeps(*w, n)) {
            node = escapes[node];
        } else if (n.count == BVH_INNER) {
            node = node + 1u;
        } else if (is_top(node)) {
            if (n.count == 1u) {
                leaf = node;
                walk_enter(w, n.index);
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
    if (inside && node == BVH_DONE) {
        node = escapes[leaf];
        inside = false;
    }
    if (inside) {
        resume.next[leaf_at] = leaf;
    }
    walk_leave(w);
    return node;
}

fn walk_finish(i: u32, w: PointWalk) {
    var t = PointTri(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));
    if (w.best.id != MISS_ID) {
        t = world_tri(w.best.slot, w.best.inst);
    }
    point_finish(i, w.p, w.best, t);
}

@compute @workgroup_size(64, 1, 1)
fn cast_points_bvh(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= pparams.point_count) {
        return;
    }
    let i = pparams.point_first + gid.x;
    let p = point_at(i);
    if (point_bad(p)) {
        point_invalid(i);
        first_pass_done(i, true);
        return;
    }
    var w = walk_start(p);
    let done = walk_first(&w, resume.head.walk_budget);
    first_pass_done(i, done);
    if (done) {
        walk_finish(i, w);
    } else {
        point_carry(i, w.best);
    }
}

@compute @workgroup_size(64, 1, 1)
fn resume_points(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.y * resume.head.groups_x * 64u + gid.x;
    if (i >= pparams.point_count) {
        return;
    }
    let node = resume.next[i];
    if (node == BVH_DONE) {
        return;
    }
    var w = walk_start(point_at(i));
    w.best = point_carried(i);
    let next = walk_resume(&w, i, node, resume.head.resume_budget);
    resume_set(i, next);
    if (next == BVH_DONE) {
        walk_finish(i, w);
    } else {
        point_carry(i, w.best);
    }
}
