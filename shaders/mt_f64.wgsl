// Möller–Trumbore in f64 (needs SHADER_F64): the f32 vertices and ray are converted to f64 in
// the shader (exactly), the test runs in f64 and (t, u, v) are rounded once to f32. The f32 ray
// direction (normalised in f32 by the ray generator) is the one error left. Instead of the f32
// paper's absolute epsilon, a triangle is refused when |det| ≤ 1e-12 · |e1| · |e2| (|dir| = 1):
// zero-area triangles give det at rounding-noise level, ~1e-16 relative, while the grazing
// suite's 1e-7 rad rays give ~1e-7. P = (1-u-v) A + u B + v C.
//
// KEEP IN SYNC with src/lab/mirror/mt.rs `mt_f64` (the CPU mirror).

fn intersect_mt_f64(orig: vec3<f32>, dir: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> Isect {
    var r = Isect(false, 0.0, 0.0, 0.0);
    let o = vec3<f64>(orig);
    let d = vec3<f64>(dir);
    let a64 = vec3<f64>(a);
    let e1 = vec3<f64>(b) - a64;
    let e2 = vec3<f64>(c) - a64;
    let pv = cross(d, e2);
    let det = dot(e1, pv);
    if (det * det <= 1e-24lf * dot(e1, e1) * dot(e2, e2)) {
        return r;
    }
    let inv_det = 1.0lf / det;
    let tv = o - a64;
    let u = dot(tv, pv) * inv_det;
    if (u < 0.0lf || u > 1.0lf) {
        return r;
    }
    let qv = cross(tv, e1);
    let v = dot(d, qv) * inv_det;
    if (v < 0.0lf || u + v > 1.0lf) {
        return r;
    }
    r.hit = true;
    r.t = f32(dot(e2, qv) * inv_det);
    r.u = f32(u);
    r.v = f32(v);
    return r;
}
