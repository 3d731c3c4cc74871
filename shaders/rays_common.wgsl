// Shared by the ray-batch entry points (cast_rays.wgsl over the triangle list, cast_rays_bvh.wgsl
// over the BVH): the batch's structs and bindings, and the per-ray set-up and output.
//
// KEEP IN SYNC with src/layout/rays.rs (checked by tests/cpu/shaders.rs): `RayParams`, `RayDesc` and `RayHit` mirror the host
// structs field by field (32-byte rays and hits, 64-byte parameters).
//
// Between dispatches (triangle chunks, or a BVH walk's continuation) a ray's nearest hit is
// carried in the output buffer itself (t along the unit direction, u, v, id, in `flags` the
// traversal's slot of the hit and in n.x the bits of its instance slot); the dispatch that
// finishes the ray writes the final values.

struct RayParams {
    ray_first: u32,
    ray_count: u32,
    tri_first: u32,
    tri_count: u32,
    // 1 on the first chunk: start from "no hit" instead of reading `hits`.
    first_chunk: u32,
    // 1 on the last chunk: write the normal and the final miss values.
    last_chunk: u32,
    _pad0: u32,
    _pad1: u32,
}

// origin.xyz, origin.w = t_min; dir.xyz (any length), dir.w = t_max. In units of |dir|.
struct RayDesc {
    origin: vec4<f32>,
    dir: vec4<f32>,
}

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

@group(0) @binding(0) var<uniform> rparams: RayParams;
@group(0) @binding(3) var<storage, read_write> out_hits: array<RayHit>;
@group(0) @binding(5) var<storage, read> rays: array<RayDesc>;

// Exponent all ones: +-inf or NaN. Bit tests, so fast-math assumptions cannot drop them.
fn not_finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) == 0x7f800000u;
}

fn is_nan(x: f32) -> bool {
    let b = bitcast<u32>(x);
    return (b & 0x7f800000u) == 0x7f800000u && (b & 0x007fffffu) != 0u;
}

// A ray as the traversals see it: origin, unit direction and range along it, and the scale
// (l * m = |dir|, kept as two factors so that t is divided back exactly as it was multiplied).
struct RaySetup {
    o: vec3<f32>,
    dir: vec3<f32>,
    t_min: f32,
    t_max: f32,
    l: f32,
    m: f32,
    bad: bool,
}

fn ray_setup(ray: RayDesc) -> RaySetup {
    let o = ray.origin.xyz;
    let d = ray.dir.xyz;
    let bad = not_finite(o.x) || not_finite(o.y) || not_finite(o.z)
        || not_finite(d.x) || not_finite(d.y) || not_finite(d.z)
        || (d.x == 0.0 && d.y == 0.0 && d.z == 0.0)
        || is_nan(ray.origin.w) || is_nan(ray.dir.w);
    // Unit direction without overflow: scale by the largest component first. len = m * l.
    let m = max(max(abs(d.x), abs(d.y)), abs(d.z));
    let ds = d / m;
    let l = length(ds);
    let dir = ds / l;
    // t along the unit direction = t along the given direction * len.
    let t_min = ray.origin.w * l * m;
    let t_max = ray.dir.w * l * m;
    return RaySetup(o, dir, t_min, t_max, l, m, bad);
}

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
