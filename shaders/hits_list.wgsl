// Entry point of an all-hits query over the plain triangle list (`hits_list`), one block of
// rays × one chunk of triangles per dispatch, as cast_rays.wgsl: chunks keep each invocation
// under Mesa 22.3's 65,535 loop iterations. The query's visitor (`found`, hits_common.wgsl)
// sees every accepted hit; its state is carried between chunks in `carry`, and the last
// chunk's dispatch writes the output. Composed after trace_list.wgsl (the list's loads) and
// the query's file.

@compute @workgroup_size(64, 1, 1)
fn hits_list(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= rparams.ray_count) {
        return;
    }
    let r = rparams.ray_first + gid.x;
    let s = ray_setup(rays[r]);
    var c = query_begin(r, s);
    if (c.flags == 0u) {
        let end = rparams.tri_first + rparams.tri_count;
        for (var i = rparams.tri_first; i < end; i = i + 1u) {
            let tri = load_tri(i);
            let h = intersect(s.o, s.dir, i, load_pos(tri.x), load_pos(tri.y), load_pos(tri.z));
            if (in_range(h, s.t_min, s.t_max) && found(h, i, 0u)) {
                c.flags = CARRY_STOPPED;
                break;
            }
        }
    }
    c.n = q_n;
    carry[r] = c;
    if (rparams.last_chunk == 1u) {
        query_finish(r);
    }
}
