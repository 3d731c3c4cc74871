// Entry point: arbitrary ray batches (`cast_rays`), one block of rays per dispatch, each ray
// searched by the composed traversal's `trace()` (src/shaders/mod.rs: `rays_module` with
// trace_list.wgsl, one chunk of triangles per dispatch; `rays_bvh_module` with trace_bvh.wgsl,
// the whole scene in one dispatch).
//
// KEEP IN SYNC with src/layout/rays.rs (checked by tests/cpu/shaders.rs): `RayParams`, `RayDesc` and `RayHit` mirror the host
// structs field by field (32-byte rays and hits, 64-byte parameters).
//
// The nearest hit is carried between triangle chunks in the output buffer itself (t, u, v, id);
// the dispatch of the last chunk also writes the geometric normal. Chunks keep each invocation
// under 65,535 loop iterations (Mesa 22.3 lavapipe ends an invocation beyond that).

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

@compute @workgroup_size(64, 1, 1)
fn cast_rays(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= rparams.ray_count) {
        return;
    }
    let r = rparams.ray_first + gid.x;
    let ray = rays[r];
    let o = ray.origin.xyz;
    let d = ray.dir.xyz;
    let bad = not_finite(o.x) || not_finite(o.y) || not_finite(o.z)
        || not_finite(d.x) || not_finite(d.y) || not_finite(d.z)
        || (d.x == 0.0 && d.y == 0.0 && d.z == 0.0)
        || is_nan(ray.origin.w) || is_nan(ray.dir.w);
    let miss = RayHit(bitcast<f32>(0x7f800000u), 0.0, 0.0, MISS_ID, vec3<f32>(0.0), 0u);
    if (bad) {
        if (rparams.last_chunk == 1u) {
            var invalid = miss;
            invalid.flags = RAY_INVALID;
            out_hits[r] = invalid;
        }
        return;
    }

    // Unit direction without overflow: scale by the largest component first. len = m * l.
    let m = max(max(abs(d.x), abs(d.y)), abs(d.z));
    let ds = d / m;
    let l = length(ds);
    let dir = ds / l;
    // t along the unit direction = t along the given direction * len.
    let t_min = ray.origin.w * l * m;
    let t_max = ray.dir.w * l * m;

    var best = Hit(t_max, 0.0, 0.0, MISS_ID);
    if (rparams.first_chunk == 0u) {
        let c = out_hits[r];
        if (c.id != MISS_ID) {
            // Carried in units of the unit direction until the last chunk.
            best = Hit(c.t, c.u, c.v, c.id);
        }
    }
    let traced = trace(o, dir, t_min, t_max, best, vec2<u32>(rparams.tri_first, rparams.tri_count));
    best = traced.hit;

    if (rparams.last_chunk == 0u) {
        out_hits[r] = RayHit(best.t, best.u, best.v, best.id, vec3<f32>(0.0), 0u);
        return;
    }
    if (best.id == MISS_ID) {
        out_hits[r] = miss;
        return;
    }
    let tri = load_tri(traced.slot);
    let a = load_pos(tri.x);
    let b = load_pos(tri.y);
    let c = load_pos(tri.z);
    let n = normalize(cross(b - a, c - a));
    out_hits[r] = RayHit((best.t / l) / m, best.u, best.v, best.id, n, 0u);
}
