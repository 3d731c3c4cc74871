// Möller–Trumbore 1997, the paper's back-face culling branch: only front faces hit (det > eps,
// i.e. counter-clockwise seen from the ray origin, glTF's front face), and the division is
// deferred until the hit is known. A triangle whose instance mirrors (flags bit 0 of
// `triangles[tri].w`, see `Instance::mirrored`) has its front face wound the other way in
// world space; the test flips the sign of det, u, v and t for it (exact negations, so the
// arithmetic is otherwise identical). P = (1-u-v) A + u B + v C.
//
// KEEP IN SYNC with src/lab/mirror/mt.rs `mt97_cull` (the CPU mirror).

const MT97_CULL_EPSILON: f32 = 0.000001;

fn intersect_mt97_cull(orig: vec3<f32>, dir: vec3<f32>, tri: u32, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> Isect {
    var r = Isect(false, 0.0, 0.0, 0.0);
    let s = select(1.0, -1.0, (triangles[tri].w & 1u) != 0u);
    let e1 = b - a;
    let e2 = c - a;
    let pv = cross(dir, e2);
    let det = s * dot(e1, pv);
    if (det < MT97_CULL_EPSILON) {
        return r;
    }
    let tv = orig - a;
    let u = s * dot(tv, pv);
    if (u < 0.0 || u > det) {
        return r;
    }
    let qv = cross(tv, e1);
    let v = s * dot(dir, qv);
    if (v < 0.0 || u + v > det) {
        return r;
    }
    let inv_det = 1.0 / det;
    r.hit = true;
    r.t = s * dot(e2, qv) * inv_det;
    r.u = u * inv_det;
    r.v = v * inv_det;
    return r;
}
