// Entry point: arbitrary ray batches over the plain triangle list (`cast_rays`), one block of
// rays × one chunk of triangles per dispatch, each ray searched by trace_list.wgsl's `trace()`
// (src/shaders/mod.rs `rays_module`). Composed after rays_common.wgsl. The nearest hit is
// carried between chunks in the output buffer; the last chunk's dispatch writes the final
// values. Chunks keep each invocation under 65,535 loop iterations (Mesa 22.3 lavapipe ends an
// invocation beyond that).

@compute @workgroup_size(64, 1, 1)
fn cast_rays(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= rparams.ray_count) {
        return;
    }
    let r = rparams.ray_first + gid.x;
    let s = ray_setup(rays[r]);
    if (s.bad) {
        if (rparams.last_chunk == 1u) {
            out_hits[r] = ray_miss(RAY_INVALID);
        }
        return;
    }
    var best = Traced(Hit(s.t_max, 0.0, 0.0, MISS_ID), 0u, 0u);
    if (rparams.first_chunk == 0u) {
        let c = ray_carried(r);
        if (c.hit.id != MISS_ID) {
            best = c;
        }
    }
    let span = vec2<u32>(rparams.tri_first, rparams.tri_count);
    let traced = trace(s.o, s.dir, s.t_min, s.t_max, best.hit, span);
    if (rparams.last_chunk == 0u) {
        ray_carry(r, traced);
    } else {
        ray_finish(r, traced, s);
    }
}
