// Entry points: arbitrary ray batches over the BVH (src/shaders/mod.rs `rays_bvh_module`),
// composed after rays_common.wgsl, trace_bvh.wgsl and bvh_resume.wgsl.
//
// `cast_rays_bvh`: one block of rays per dispatch, each ray's walk within the first pass's
// budget (src/gpu/plan.rs, the budget). A finished ray gets its final values; an unfinished one
// keeps its nearest hit in the carry form and is marked for the continuation.
//
// `resume_rays`: the continuation, one ray per invocation over the whole batch, dispatched
// indirectly (zero workgroups unless a ray is unfinished, resume_arm.wgsl), on a grid of
// resume.head.groups_x × groups_y workgroups (a batch may need more than one dimension holds).

@compute @workgroup_size(64, 1, 1)
fn cast_rays_bvh(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= rparams.ray_count) {
        return;
    }
    let r = rparams.ray_first + gid.x;
    let s = ray_setup(rays[r]);
    if (s.bad) {
        out_hits[r] = ray_miss(RAY_INVALID);
        first_pass_done(r, true);
        return;
    }
    let start = Hit(s.t_max, 0.0, 0.0, MISS_ID);
    let w = trace_budgeted(s.o, s.dir, s.t_min, s.t_max, start, resume.head.walk_budget);
    first_pass_done(r, w.finished);
    if (w.finished) {
        ray_finish(r, w.traced, s);
    } else {
        ray_carry(r, w.traced);
    }
}

@compute @workgroup_size(64, 1, 1)
fn resume_rays(@builtin(global_invocation_id) gid: vec3<u32>) {
    let r = gid.y * resume.head.groups_x * 64u + gid.x;
    if (r >= rparams.ray_count) {
        return;
    }
    let node = resume.next[r];
    if (node == BVH_DONE) {
        return;
    }
    let s = ray_setup(rays[r]);
    var l = lane(s.o, s.dir, s.t_min, s.t_max, Hit(0.0, 0.0, 0.0, 0u));
    l.best = ray_carried(r);
    let next = resume_walk(&l, r, node, resume.head.resume_budget);
    resume_set(r, next);
    if (next == BVH_DONE) {
        ray_finish(r, l.best, s);
    } else {
        ray_carry(r, l.best);
    }
}
