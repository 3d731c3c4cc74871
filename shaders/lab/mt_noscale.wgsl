// Lab candidate A of issue 10 (not a product method): MT97's arithmetic as is, with no
// power-of-two normalisation, refusing only `det == 0`, inclusive bounds. It is `mt` without
// the scaling, kept to show why mt scales: t's numerator e2·(tv×e1) grows like length³ and is
// subnormal for a scene scaled by 2^-40, so t loses bits there (tests/gpu/candidates.rs).
// Composed after shaders/mt.wgsl (mt_values, mt_inside).
//
// KEEP IN SYNC with src/lab/mirror/candidates.rs `mt_noscale`.

fn intersect_mt_noscale(orig: vec3<f32>, dir: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> Isect {
    let r = mt_values(dir, b - a, c - a, orig - a);
    let ok = r.x != 0.0 && mt_inside(r.y, r.z, 0.0);
    return Isect(ok, r.w, r.y, r.z);
}
