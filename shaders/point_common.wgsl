// Shared by the point-query entry points (cast_points.wgsl over the triangle list,
// cast_points_bvh.wgsl over one or two BVH levels): the parameters, the bindings beyond the
// scene's, the best candidate so far and the per-point output. Composed after
// point_closest.wgsl. The bindings (src/shaders/binding_map.rs `POINTS`): 0 params, 3 the
// output, 5 the points, 20 the pseudo-normals, 21 the scene's instance table, 22 the
// instances' world transforms (two levels; a dummy otherwise).
//
// KEEP IN SYNC with src/layout/points.rs (checked by tests/cpu/shaders.rs): `PointParams`,
// `PointOut` and `PointInstance`.
//
// Between dispatches (triangle chunks, or a BVH walk's continuation) a point's best candidate
// is carried in its output record: `dist` holds the squared scaled distance, `id` the
// original id, `inst` the traversal's slot of the triangle, `point` the closest point,
// (u, v), and in `normal` the bits of the instance slot (x) and the region (y). The dispatch
// that finishes the point writes the final values.

struct PointParams {
    point_first: u32,
    point_count: u32,
    tri_first: u32,
    tri_count: u32,
    // 1 on the first chunk: start from "nothing yet" instead of reading the carry.
    first_chunk: u32,
    // 1 on the last chunk: write the final values.
    last_chunk: u32,
    // 1 when the pseudo-normals are bound: `signed_dist` is written, else NaN.
    has_sign: u32,
    // 1 over a two-level scene (the instances' transforms are bound).
    two_level: u32,
    // The power of two near 1 / `coord_scale` that squared distances are taken at
    // (point_closest.wgsl).
    inv_scale: f32,
    // The scene's largest world coordinate magnitude (the pruning's absolute widening).
    coord_scale: f32,
    _pad0: u32,
    _pad1: u32,
}

// 16 bytes a point: x, y, z and one unused float (w), so that a caller's vec4 buffer serves.
struct PointIn {
    p: vec4<f32>,
}

// 48 bytes a point: the closest point (world), the unsigned distance, the unit geometric
// normal normalize(cross(B - A, C - A)) of the closest triangle, the signed distance (NaN
// without pseudo-normals), (u, v) of the closest point (u on B, v on C), the ORIGINAL
// triangle id and its instance id (MISS_ID for an empty scene or a non-finite point).
struct PointOut {
    point: vec3<f32>,
    dist: f32,
    normal: vec3<f32>,
    signed_dist: f32,
    u: f32,
    v: f32,
    id: u32,
    inst: u32,
}

// A two-level instance's world-from-object rows (world.x = dot(row0, (object, 1)), ...) and in
// `sigma.x` a lower bound on the smallest singular value of its linear part: object-space
// distances times it bound world ones from below.
struct PointInstance {
    row0: vec4<f32>,
    row1: vec4<f32>,
    row2: vec4<f32>,
    sigma: vec4<f32>,
}

@group(0) @binding(0) var<uniform> pparams: PointParams;
@group(0) @binding(3) var<storage, read_write> point_out: array<PointOut>;
@group(0) @binding(5) var<storage, read> points: array<PointIn>;
// Per ORIGINAL triangle id, seven unit vectors (src/gpu/points/normals.rs): the face's
// outward normal, the angle-weighted pseudo-normals of its vertices A, B, C and those of its
// edges AB, BC, CA (in the order of the REGION_ constants). 16 dummy bytes without a sign.
@group(0) @binding(20) var<storage, read> pseudo_normals: array<vec4<f32>>;
// The scene's instance table (`GpuScene`): per instance id its first flattened triangle id,
// ascending, then the total.
@group(0) @binding(21) var<storage, read> point_instances: array<u32>;
@group(0) @binding(22) var<storage, read> inst_world: array<PointInstance>;

// The best candidate so far of one point.
struct Best {
    n: Nearest,
    id: u32,
    slot: u32,
    inst: u32,
}

fn no_best() -> Best {
    return Best(Nearest(bitcast<f32>(0x7f800000u), vec3<f32>(0.0), 0.0, 0.0, REGION_FACE), MISS_ID, 0u, 0u);
}

// `b` after triangle `t` (original id `id`, traversal slot `slot`, instance slot `inst`).
fn best_after(b: Best, p: vec3<f32>, t: PointTri, id: u32, slot: u32, inst: u32) -> Best {
    let n = closest_on_triangle(p, t, pparams.inv_scale);
    if (point_closer(n.d2, id, b.n.d2, b.id)) {
        return Best(n, id, slot, inst);
    }
    return b;
}

// Exponent all ones: +-inf or NaN (a bit test, so fast-math assumptions cannot drop it).
fn point_bad(p: vec3<f32>) -> bool {
    let e = vec3<u32>(0x7f800000u);
    return any((bitcast<vec3<u32>>(p) & e) == e);
}

fn point_at(i: u32) -> vec3<f32> {
    return points[i].p.xyz;
}

// Point i's best so far, kept for the next dispatch (the carry form above).
fn point_carry(i: u32, b: Best) {
    let bits = vec3<f32>(bitcast<f32>(b.inst), bitcast<f32>(b.n.region), 0.0);
    point_out[i] = PointOut(b.n.q, b.n.d2, bits, 0.0, b.n.u, b.n.v, b.id, b.slot);
}

fn point_carried(i: u32) -> Best {
    let c = point_out[i];
    let region = bitcast<u32>(c.normal.y);
    return Best(Nearest(c.dist, c.point, c.u, c.v, region), c.id, c.inst, bitcast<u32>(c.normal.x));
}

// The instance drawing flattened triangle `id`: the last k with point_instances[k] <= id, by
// bisection over the ascending table.
fn point_instance_of(id: u32) -> u32 {
    var lo = 0u;
    var n = arrayLength(&point_instances) - 1u;
    // Invariant: point_instances[lo] <= id, and the answer is in lo .. lo + n.
    for (var it = 0u; it < 33u && n > 1u; it = it + 1u) {
        let half = n / 2u;
        let mid = lo + half;
        if (point_instances[mid] <= id) {
            lo = mid;
            n = n - half;
        } else {
            n = half;
        }
    }
    return lo;
}

// Point i's final values from its best candidate, `t` that triangle's world corners.
fn point_finish(i: u32, p: vec3<f32>, b: Best, t: PointTri) {
    if (b.id == MISS_ID) {
        let inf = bitcast<f32>(0x7f800000u);
        let nan = bitcast<f32>(0x7fc00000u);
        point_out[i] = PointOut(vec3<f32>(nan), inf, vec3<f32>(0.0), inf, 0.0, 0.0, MISS_ID, MISS_ID);
        return;
    }
    let dist = sqrt(b.n.d2) / pparams.inv_scale;
    let normal = normalize(cross(t.b - t.a, t.c - t.a));
    var signed_dist = bitcast<f32>(0x7fc00000u);
    if (pparams.has_sign != 0u) {
        // Bærentzen & Aanæs: outside where p - q points along the closest feature's
        // angle-weighted pseudo-normal (docs/query.md, "Signed distance").
        let pn = pseudo_normals[b.id * 7u + b.n.region].xyz;
        let side = dot((p - b.n.q) * pparams.inv_scale, pn);
        signed_dist = select(dist, -dist, side < 0.0);
    }
    let inst = point_instance_of(b.id);
    point_out[i] = PointOut(b.n.q, dist, normal, signed_dist, b.n.u, b.n.v, b.id, inst);
}

// A non-finite point: NaN distances, no triangle.
fn point_invalid(i: u32) {
    let nan = bitcast<f32>(0x7fc00000u);
    point_out[i] = PointOut(vec3<f32>(nan), nan, vec3<f32>(0.0), nan, 0.0, 0.0, MISS_ID, MISS_ID);
}
