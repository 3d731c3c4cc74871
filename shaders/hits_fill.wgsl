// The fill query of count-then-fill (hits_common.wgsl): each accepted hit of ray r written at
// offsets[r] + k, k its visiting order (carried between dispatches as the cursor). The
// segments are put in (t, id) order afterwards (hits_sort.wgsl). Composed after
// list_hit.wgsl and instance_of.wgsl. A hit past the ray's segment
// (offsets that do not come from this scene's counts) is not written, only counted, so the
// pass never writes outside the caller's segment.

@group(0) @binding(3) var<storage, read_write> list: array<ListHit>;
// u32 N + 1: ray r's segment is offsets[r] .. offsets[r + 1].
@group(0) @binding(21) var<storage, read> offsets: array<u32>;
// The scene's instance table (instance_of.wgsl).
@group(0) @binding(22) var<storage, read> instance_first: array<u32>;

fn found(w: Isect, id: u32, inst: u32) -> bool {
    let first = offsets[q_ray];
    let end = max(offsets[q_ray + 1u], first);
    if (q_n < end - first && first + q_n < arrayLength(&list)) {
        let t = (w.t / q_setup.l) / q_setup.m;
        list[first + q_n] = ListHit(t, w.u, w.v, id, instance_of(id));
    }
    q_n = q_n + 1u;
    return false;
}

fn query_finish(r: u32) {
}
