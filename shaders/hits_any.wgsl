// The any-hit query (hits_common.wgsl): whether anything lies in (t_min, t_max). The first
// accepted hit ends the walk (early exit). Output: one u32 per ray, 1 for a hit, else 0.

@group(0) @binding(3) var<storage, read_write> any_out: array<u32>;

fn found(w: Isect, id: u32, inst: u32) -> bool {
    q_n = 1u;
    return true;
}

fn query_finish(r: u32) {
    any_out[r] = min(q_n, 1u);
}
