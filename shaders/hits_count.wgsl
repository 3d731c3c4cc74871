// The count query (hits_common.wgsl): every accepted hit in (t_min, t_max) counted; the bound
// stays t_max (no shrinking, the walk's `best` is never set). Output: one u32 per ray.

@group(0) @binding(3) var<storage, read_write> counts: array<u32>;

fn found(w: Isect, id: u32, inst: u32) -> bool {
    q_n = q_n + 1u;
    return false;
}

fn query_finish(r: u32) {
    counts[r] = q_n;
}
