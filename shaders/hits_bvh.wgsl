// Entry point of an all-hits query over a BVH, one or two levels (`hits_bvh`): the stackless
// walk (bvh_resume.wgsl or tlas_resume.wgsl) with the all-hits visitor below as its `visit`
// hook. Every dispatch covers the whole batch (grid groups_x × groups_y, as `resume_rays`):
// the first starts each ray at the root, the continuations (indirect, armed by resume_arm.wgsl)
// resume it at its next node with its carried state, each within `resume_budget` steps.
// Composed after the walk, hits_common.wgsl and the query's file.
//
// Why the stackless walk and not the nearest-hit stack walk: a query that needs every hit in
// range gains nothing from near-first order or a shrinking t, and this walk visits each leaf
// at most once with the next node as its whole state, so a budgeted walk resumes exactly.

// The all-hits visitor: reordered triangle k against the lane, in world t, handed to the
// query's `found` with its original id and instance slot when in range. `best` stays at
// t_max, so the walk's box test keeps every box that meets (t_min, t_max).
fn visit(l: ptr<function, Lane>, k: u32) -> bool {
    let v = load_tri_verts(k);
    let w = lane_world(*l, intersect((*l).o, (*l).d, k, v.a, v.b, v.c));
    if (!in_range(w, (*l).t_min, (*l).t_max)) {
        return false;
    }
    return found(w, (*l).id_base + tri_ids[k], (*l).inst);
}

@compute @workgroup_size(64, 1, 1)
fn hits_bvh(@builtin(global_invocation_id) gid: vec3<u32>) {
    let r = gid.y * resume.head.groups_x * 64u + gid.x;
    if (r >= rparams.ray_count) {
        return;
    }
    var node = 0u;
    if (rparams.first_chunk == 0u) {
        node = resume.next[r];
        if (node == BVH_DONE) {
            return;
        }
    }
    let s = ray_setup(rays[r]);
    var c = query_begin(r, s);
    var next = BVH_DONE;
    if (c.flags == 0u) {
        var l = lane(s.o, s.dir, s.t_min, s.t_max, Hit(s.t_max, 0.0, 0.0, MISS_ID));
        next = resume_walk(&l, r, node, resume.head.resume_budget);
    }
    c.n = q_n;
    carry[r] = c;
    resume_set(r, next);
    if (next == BVH_DONE) {
        query_finish(r);
    }
}
