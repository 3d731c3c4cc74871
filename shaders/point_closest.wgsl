// The point queries' geometry (src/gpu/points/, docs/query.md): the exact closest point of a
// triangle to a point by Ericson's Voronoi regions (Real-Time Collision Detection, 5.1.5),
// the point-box lower bound that prunes the BVH, and the order of candidates. Composed by
// every point module, after common.wgsl.
//
// Scale: every vector whose dot products are taken is first multiplied by `s`, a power of two
// near 1 / (the scene's largest coordinate magnitude), exactly (no rounding unless a result is
// subnormal). So squared distances are in units of the scene's size: a point 1e6 sizes away
// has 1e12, a distance of 1e-6 sizes 1e-12, both far from f32's overflow (3e38) and underflow
// (1e-38); squared distances stay normal for points from about 1e-18 to 1e18 sizes from the
// surface. The closest point itself is formed in world units.

// Which feature of the triangle the closest point lies on: the face, a vertex or an edge. The
// index of its pseudo-normal (src/gpu/points/normals.rs) in a triangle's record.
const REGION_FACE: u32 = 0u;
const REGION_A: u32 = 1u;
const REGION_B: u32 = 2u;
const REGION_C: u32 = 3u;
const REGION_AB: u32 = 4u;
const REGION_BC: u32 = 5u;
const REGION_CA: u32 = 6u;

// A triangle's corners, in world space.
struct PointTri {
    a: vec3<f32>,
    b: vec3<f32>,
    c: vec3<f32>,
}

// The closest point of one triangle: its squared distance in scaled units (`s` above), the
// point (world), its barycentrics (u on B, v on C, as the ray hits) and its region.
struct Nearest {
    d2: f32,
    q: vec3<f32>,
    u: f32,
    v: f32,
    region: u32,
}

fn nearest_at(p: vec3<f32>, s: f32, q: vec3<f32>, u: f32, v: f32, region: u32) -> Nearest {
    let d = (p - q) * s;
    return Nearest(dot(d, d), q, u, v, region);
}

// The closest point of segment x..y to p (a degenerate triangle's fallback): its parameter.
fn segment_t(p: vec3<f32>, x: vec3<f32>, y: vec3<f32>, s: f32) -> f32 {
    let e = (y - x) * s;
    let ee = dot(e, e);
    if (!(ee > 0.0)) {
        return 0.0;
    }
    return clamp(dot((p - x) * s, e) / ee, 0.0, 1.0);
}

// Ericson's ClosestPtPointTriangle, region by region, with the dot products in scaled units.
// Every answer is a convex combination of the corners (coefficients in [0, 1]), so the
// computed point lies within the triangle's box widened by a few ulps of its coordinates: what
// the pruning bound below relies on.
fn closest_on_triangle(p: vec3<f32>, t: PointTri, s: f32) -> Nearest {
    let ab = (t.b - t.a) * s;
    let ac = (t.c - t.a) * s;
    let ap = (p - t.a) * s;
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if (d1 <= 0.0 && d2 <= 0.0) {
        return nearest_at(p, s, t.a, 0.0, 0.0, REGION_A);
    }
    let bp = (p - t.b) * s;
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if (d3 >= 0.0 && d4 <= d3) {
        return nearest_at(p, s, t.b, 1.0, 0.0, REGION_B);
    }
    let vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
        let w = d1 / (d1 - d3);
        return nearest_at(p, s, t.a + w * (t.b - t.a), w, 0.0, REGION_AB);
    }
    let cp = (p - t.c) * s;
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if (d6 >= 0.0 && d5 <= d6) {
        return nearest_at(p, s, t.c, 0.0, 1.0, REGION_C);
    }
    let vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
        let w = d2 / (d2 - d6);
        return nearest_at(p, s, t.a + w * (t.c - t.a), 0.0, w, REGION_CA);
    }
    let va = d3 * d6 - d5 * d4;
    let e4 = d4 - d3;
    let e5 = d5 - d6;
    if (va <= 0.0 && e4 >= 0.0 && e5 >= 0.0) {
        let w = e4 / (e4 + e5);
        return nearest_at(p, s, t.b + w * (t.c - t.b), 1.0 - w, w, REGION_BC);
    }
    let sum = va + vb + vc;
    if (!(sum > 0.0)) {
        // Degenerate (no area, or a NaN): the nearer of its edges AB and BC covers it.
        let w0 = segment_t(p, t.a, t.b, s);
        let w1 = segment_t(p, t.b, t.c, s);
        let n0 = nearest_at(p, s, t.a + w0 * (t.b - t.a), w0, 0.0, REGION_AB);
        let n1 = nearest_at(p, s, t.b + w1 * (t.c - t.b), 1.0 - w1, w1, REGION_BC);
        if (n1.d2 < n0.d2) {
            return n1;
        }
        return n0;
    }
    let v = vb / sum;
    let w = vc / sum;
    return nearest_at(p, s, t.a + v * (t.b - t.a) + w * (t.c - t.a), v, w, REGION_FACE);
}

// The gap from p to box lo..hi, per axis (0 inside the slab).
fn box_gap(p: vec3<f32>, lo: vec3<f32>, hi: vec3<f32>) -> vec3<f32> {
    return max(max(lo - p, p - hi), vec3<f32>(0.0));
}

// Widening of the pruning bound: relative, for the rounding of the gap, its squares and sums
// and of the triangle's own distance (a few ulps, 2^-16 is far above them); absolute
// (POINT_PAD_REL times the frame's coordinate magnitude), for the computed closest point
// lying up to a few ulps of its coordinates outside the box (see `closest_on_triangle`).
const POINT_SHRINK: f32 = 0.9999847; // 1 - 2^-16
const POINT_PAD_REL: f32 = 0x1p-14f;

// A lower bound, in scaled distance units, on the distance any triangle in a box with gap `g`
// (in the units that `k` scales to scaled world units) can be COMPUTED at; `pad` is the
// absolute widening in scaled units. 0 when the box may hold the point.
fn box_bound(g: vec3<f32>, k: f32, pad: f32) -> f32 {
    let gs = g * k;
    return max(sqrt(dot(gs, gs)) * POINT_SHRINK - pad, 0.0);
}

// Whether a box whose bound is `lb` may still hold a candidate for `best_d2`: skipped only
// when every triangle in it is provably farther (ties kept: a smaller id may win).
fn bound_keeps(lb: f32, best_d2: f32) -> bool {
    return lb * lb <= best_d2;
}

// The candidate order: smaller squared distance, an exact tie to the smaller ORIGINAL id, so
// the answer does not depend on the order triangles are met in.
fn point_closer(d2: f32, id: u32, best_d2: f32, best_id: u32) -> bool {
    return d2 < best_d2 || (d2 == best_d2 && id < best_id);
}
