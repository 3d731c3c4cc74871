// Möller–Trumbore with no fixed epsilon, double-sided: tuvcast's default method.
//
// MT97 (shaders/mt97.wgsl) refuses |det| < 1e-6, an absolute bound on a quantity that scales
// with edge length squared: it drops every triangle with edges below ~1e-3 (millimetre detail
// in a model in metres). Here a triangle is refused only when det is exactly zero (the ray lies
// in its plane, or an edge is zero), and the barycentric bounds are inclusive.
//
// Scale: the edges and `orig - a` are multiplied by a power of two `s` that brings the largest
// edge component into [1, 2), and t by 1/s at the end. Multiplying by a power of two is exact,
// and every later operation commutes with it, so wherever MT97's own intermediates stay in
// f32's normal range this is MT97's arithmetic bit for bit (the same u, v and t, the goldens
// unchanged); but the numerator of t, which grows like length³, no longer underflows for
// small scenes (at 2^-40 it would be subnormal and lose bits). So the scene and camera scaled
// by any power of two give the same u, v, ids, and t scaled exactly (tests/gpu/scale_sweep.rs).
//
// The bounds are positive comparisons (`u >= 0.0 && u <= 1.0`), not MT97's negated
// `!(u < 0.0 || u > 1.0)`: where 1/det overflows, u is ±inf or NaN (0·inf), and NaN must fail,
// which only the positive form does. For finite u the two forms agree.
// P = (1-u-v) A + u B + v C.
//
// KEEP IN SYNC with src/lab/mirror/mt.rs `mt` (the CPU mirror does the same arithmetic).

// (s, 1/s): the power of two that maps `m`'s binade to [1, 2), clamped to normal exponents so
// that both are finite and nonzero. Built from the exponent bits: no log2/exp2 rounding.
fn mt_pow2_scale(m: f32) -> vec2<f32> {
    let eb = clamp((bitcast<u32>(m) >> 23u) & 0xffu, 1u, 253u);
    return vec2<f32>(bitcast<f32>((254u - eb) << 23u), bitcast<f32>(eb << 23u));
}

// mt's normalised frame: the edges and `orig - a` times the power of two `s` (exact), the
// largest |component| of each scaled edge (for the lab's relative-epsilon candidate), and
// (s, 1/s). Shared with the lab candidates (shaders/lab/), which change only the acceptance.
struct MtFrame {
    e1: vec3<f32>,
    e2: vec3<f32>,
    tv: vec3<f32>,
    me1: f32,
    me2: f32,
    s: vec2<f32>,
}

fn mt_frame(orig: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> MtFrame {
    let e1u = b - a;
    let e2u = c - a;
    let ae1 = abs(e1u);
    let ae2 = abs(e2u);
    let m1 = max(max(ae1.x, ae1.y), ae1.z);
    let m2 = max(max(ae2.x, ae2.y), ae2.z);
    let s = mt_pow2_scale(max(m1, m2));
    return MtFrame(e1u * s.x, e2u * s.x, (orig - a) * s.x, m1 * s.x, m2 * s.x, s);
}

// MT97's values from its edges, in MT97's order: (det, u, v, t) with t in the edges' frame.
fn mt_values(dir: vec3<f32>, e1: vec3<f32>, e2: vec3<f32>, tv: vec3<f32>) -> vec4<f32> {
    let pv = cross(dir, e2);
    let det = dot(e1, pv);
    let inv_det = 1.0 / det;
    let u = dot(tv, pv) * inv_det;
    let qv = cross(tv, e1);
    let v = dot(dir, qv) * inv_det;
    let t = dot(e2, qv) * inv_det;
    return vec4<f32>(det, u, v, t);
}

// The inclusive barycentric bounds widened by `w` (0 for mt), as positive comparisons so that
// a NaN u or v fails (see above). With w = 0 these are exactly the bounds `0 <= u <= 1`, ...
fn mt_inside(u: f32, v: f32, w: f32) -> bool {
    return u >= -w && u <= 1.0 + w && v >= -w && u + v <= 1.0 + w;
}

fn intersect_mt(orig: vec3<f32>, dir: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> Isect {
    // Branch-free like MT97: every value is computed, one combined test decides.
    let f = mt_frame(orig, a, b, c);
    let r = mt_values(dir, f.e1, f.e2, f.tv);
    let ok = r.x != 0.0 && mt_inside(r.y, r.z, 0.0);
    return Isect(ok, r.w * f.s.y, r.y, r.z);
}
