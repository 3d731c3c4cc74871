// Entry point: the continuation of primary rays through the BVH (src/gpu/plan.rs, "the
// budget"), one ray per invocation over the whole image, dispatched indirectly: zero
// workgroups unless the dispatch before left a ray unfinished (resume_arm.wgsl). Composed
// after bvh_resume.wgsl (src/shaders/mod.rs `bvh_resume_module`). A ray resumes from its
// `resume.next` node with the nearest hit its earlier dispatches carried in `hits`.

@group(0) @binding(0) var<uniform> params: CastParams;
@group(0) @binding(3) var<storage, read_write> hits: array<Hit>;

@compute @workgroup_size(8, 8, 1)
fn resume_bvh(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= params.image_size.x || gid.y >= params.image_size.y) {
        return;
    }
    let i = gid.y * params.image_size.x + gid.x;
    let node = resume.next[i];
    if (node == BVH_DONE) {
        return;
    }
    let px = gid.xy;
    var l = lane(ray_origin(params, px), ray_dir(params, px), params.t_min, params.t_max, hits[i]);
    let next = resume_walk(&l, i, node, resume.head.resume_budget);
    hits[i] = l.best.hit;
    resume_set(i, next);
}
