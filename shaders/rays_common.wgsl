// Shared by the ray-batch entry points (cast_rays.wgsl over the triangle list, cast_rays_bvh.wgsl
// over the BVH): the batch's structs and bindings and the per-ray output. Composed after
// ray_setup.wgsl (the input rays and their set-up).
//
// KEEP IN SYNC with src/layout/rays.rs (checked by tests/cpu/shaders.rs): `RayHit` mirrors the
// host struct field by field (32 bytes).
//
// Between dispatches (triangle chunks, or a BVH walk's continuation) a ray's nearest hit is
// carried in the output buffer itself (t along the unit direction, u, v, id, in `flags` the
// traversal's slot of the hit and in n.x the bits of its instance slot); the dispatch that
// finishes the ray writes the final values.

// 32 bytes: t (units of the given direction; +inf on a miss), (u, v), triangle id (MISS_ID on
// a miss), unit geometric normal normalize(cross(B - A, C - A)) ((0,0,0) on a miss), flags
// (bit 0: the ray was invalid: zero or non-finite direction, non-finite origin, NaN t range).
struct RayHit {
    t: f32,
    u: f32,
    v: f32,
    id: u32,
    n: vec3<f32>,
    flags: u32,
}

const RAY_INVALID: u32 = 1u;

@group(0) @binding(3) var<storage, read_write> out_hits: array<RayHit>;

fn ray_miss(flags: u32) -> RayHit {
    return RayHit(bitcast<f32>(0x7f800000u), 0.0, 0.0, MISS_ID, vec3<f32>(0.0), flags);
}

// Ray r's nearest hit so far, kept for the next dispatch (the carry form above).
fn ray_carry(r: u32, traced: Traced) {
    let inst = vec3<f32>(bitcast<f32>(traced.inst), 0.0, 0.0);
    out_hits[r] = RayHit(traced.hit.t, traced.hit.u, traced.hit.v, traced.hit.id, inst, traced.slot);
}

// The carried hit of ray r, with its slot.
fn ray_carried(r: u32) -> Traced {
    let c = out_hits[r];
    return Traced(Hit(c.t, c.u, c.v, c.id), c.flags, bitcast<u32>(c.n.x));
}

// Ray r's final hit: t in units of the given direction, the geometric normal, or a miss.
fn ray_finish(r: u32, traced: Traced, s: RaySetup) {
    let best = traced.hit;
    if (best.id == MISS_ID) {
        out_hits[r] = ray_miss(0u);
        return;
    }
    let tri = load_tri(traced.slot);
    let a = load_pos(tri.x);
    let b = load_pos(tri.y);
    let c = load_pos(tri.z);
    let n = normalize(world_normal(traced, cross(b - a, c - a)));
    out_hits[r] = RayHit((best.t / s.l) / s.m, best.u, best.v, best.id, n, 0u);
}
