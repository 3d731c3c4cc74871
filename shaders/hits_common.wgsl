// The all-hits queries over ray batches (src/gpu/rays/hits/): any hit, count, and the fill of
// a count-then-fill list. One walk, many visitors: the walk (the stackless bvh_resume.wgsl or
// tlas_resume.wgsl, or hits_list.wgsl's chunked loop over the triangle list) hands every
// accepted hit (t_min < t < t_max, t in the walk's unit-direction units) to `found`, which
// the query's file defines (hits_any.wgsl, hits_count.wgsl, hits_fill.wgsl) with its output
// (binding 3) and `query_finish`. Composed after ray_setup.wgsl.
//
// A ray's query state between dispatches (triangle chunks, or the walk's continuation) is its
// `HitsCarry` (binding 20, a buffer of its own) and, over a BVH, its next node in the resume
// state (binding 14).
//
// Dispatch parameters: ray_setup.wgsl's `RayParams` (over a BVH every dispatch covers the
// whole batch, on the continuation's grid, `resume.head.groups_x` wide).
//
// KEEP IN SYNC with src/layout/hits.rs (checked by tests/cpu/shaders.rs): `HitsCarry`.

// Hits so far (any: 0 or 1; count: the count; fill: the cursor into the ray's segment), and
// the flags below.
struct HitsCarry {
    n: u32,
    flags: u32,
}

// The ray was invalid (ray_setup's `bad`): no hits.
const CARRY_INVALID: u32 = 1u;
// The visitor ended the walk (any hit): later chunks skip the ray.
const CARRY_STOPPED: u32 = 2u;

@group(0) @binding(20) var<storage, read_write> carry: array<HitsCarry>;

// The ray being walked, its set-up and its hits so far, for `found` (private, so the walk's
// hook keeps one signature whatever the query carries).
var<private> q_ray: u32;
var<private> q_setup: RaySetup;
var<private> q_n: u32;

// Starts ray r's dispatch: its set-up, and its hits so far (none on its first dispatch). An
// invalid ray gets the invalid flag and no hits.
fn query_begin(r: u32, s: RaySetup) -> HitsCarry {
    q_ray = r;
    q_setup = s;
    var c = HitsCarry(0u, 0u);
    if (rparams.first_chunk == 0u) {
        c = carry[r];
    }
    if (s.bad) {
        c = HitsCarry(0u, CARRY_INVALID);
    }
    q_n = c.n;
    return c;
}
