// Möller–Trumbore 1997, double-sided ("minimum storage": vertices only, nothing precomputed).
// P = (1-u-v) A + u B + v C. The determinant epsilon is the paper's, 1e-6; being absolute, it
// drops small valid triangles (det scales with edge length squared): a property of MT97 that
// the stability suite measures.
//
// KEEP IN SYNC with src/lab/mirror/mt.rs `mt97` (the CPU mirror does the same arithmetic).

const MT97_EPSILON: f32 = 0.000001;

fn intersect_mt97(orig: vec3<f32>, dir: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> Isect {
    // The paper's early exits, evaluated without branches: every value is computed, then one
    // combined test decides. The arithmetic (and so every result) is the paper's; on SIMD
    // lanes the branches only added mask tests, since all lanes run all code anyway.
    let e1 = b - a;
    let e2 = c - a;
    let pv = cross(dir, e2);
    let det = dot(e1, pv);
    let inv_det = 1.0 / det;
    let tv = orig - a;
    let u = dot(tv, pv) * inv_det;
    let qv = cross(tv, e1);
    let v = dot(dir, qv) * inv_det;
    let t = dot(e2, qv) * inv_det;
    let ok = !(abs(det) < MT97_EPSILON) && !(u < 0.0 || u > 1.0) && !(v < 0.0 || u + v > 1.0);
    return Isect(ok, t, u, v);
}
