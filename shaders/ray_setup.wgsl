// Shared by every ray-batch entry point (the nearest hit, rays_common.wgsl; the all-hits
// queries, hits_common.wgsl): one dispatch's parameters (a block of rays × a chunk of
// triangles), the input ray struct and its binding, and the unit direction and range the
// traversals see.
//
// KEEP IN SYNC with src/layout/rays.rs (checked by tests/cpu/shaders.rs): `RayParams` and
// `RayDesc` mirror the host structs field by field (32 bytes each).

struct RayParams {
    ray_first: u32,
    ray_count: u32,
    tri_first: u32,
    tri_count: u32,
    // 1 on a ray's first dispatch: start from "no hit" (the queries: no hits, and over a BVH
    // at the root) instead of reading what earlier ones carried.
    first_chunk: u32,
    // 1 on the last chunk: write the final values (the normal, the miss values, the query's
    // output).
    last_chunk: u32,
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(0) var<uniform> rparams: RayParams;

// origin.xyz, origin.w = t_min; dir.xyz (any length), dir.w = t_max. In units of |dir|.
struct RayDesc {
    origin: vec4<f32>,
    dir: vec4<f32>,
}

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
