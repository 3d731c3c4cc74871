// Watertight (Woop, Benthin & Wald 2013) without f64, and without relying on FMA. Each edge
// function a*b - c*d needs the right sign, and 0 only where it is exactly 0:
// - rounding is monotone, so p = fl(a*b) > q = fl(c*d) implies a*b > c*d (and < likewise),
//   and fl(p - q) is 0 only where p = q (gradual underflow): the plain f32 value already has
//   the exact sign whenever it is nonzero;
// - where p = q (the case the paper sends to f64), a*b - c*d = err(a*b) - err(c*d), with each
//   product's rounding error computed exactly by Dekker's TwoProduct on a 12 + 12-bit split
//   made by masking the mantissa (so no compiler contraction or rounding mode can alter the
//   split, and every partial product is exact, so contraction cannot alter the sums either).
// pbrt-v4's FMA difference of products would do the same with two fma()s, but only where
// fma is fused, and lavapipe's is not (src/lab/accuracy/fma_probe.rs `probe_fma`, docs/methods.md).
// Barring overflow and underflow. Shared code: watertight_common.wgsl.
//
// KEEP IN SYNC with src/lab/mirror/watertight.rs `watertight` and `edge_exact_sign` (the CPU mirror).

// The exact rounding error a*b - p of p = fl(a*b) (Dekker; exact barring under/overflow).
fn wt_prod_err(a: f32, b: f32, p: f32) -> f32 {
    let ah = bitcast<f32>(bitcast<u32>(a) & 0xfffff000u);
    let al = a - ah;
    let bh = bitcast<f32>(bitcast<u32>(b) & 0xfffff000u);
    let bl = b - bh;
    return (((ah * bh - p) + ah * bl) + al * bh) + al * bl;
}

fn wt_edge(a: f32, b: f32, c: f32, d: f32) -> f32 {
    let p = a * b;
    let q = c * d;
    if (p != q) {
        return p - q;
    }
    return wt_prod_err(a, b, p) - wt_prod_err(c, d, q);
}

fn intersect_watertight_nof64(orig: vec3<f32>, dir: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> Isect {
    let r = wt_ray(dir);
    let pa = wt_vertex(r, a - orig);
    let pb = wt_vertex(r, b - orig);
    let pc = wt_vertex(r, c - orig);
    let uvw = vec3<f32>(wt_edge(pc.x, pb.y, pc.y, pb.x), wt_edge(pa.x, pc.y, pa.y, pc.x), wt_edge(pb.x, pa.y, pb.y, pa.x));
    return wt_finish(pa, pb, pc, uvw);
}
