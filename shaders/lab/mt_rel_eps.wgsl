// Lab candidate B of issue 10 (not a product method): `mt` with a relative epsilon on the
// determinant, |det| > 2^-20 · max|e1| · max|e2| in mt's normalised frame. Scale-invariant too,
// but det / (|e1||e2|) is about the sine of the ray's angle to the plane, so this is an angle
// threshold: it refuses grazing hits that mt takes (tests/gpu/candidates.rs).
// Composed after shaders/mt.wgsl (mt_frame, mt_values, mt_inside).
//
// KEEP IN SYNC with src/lab/mirror/candidates.rs `mt_rel_eps`.

fn intersect_mt_rel_eps(orig: vec3<f32>, dir: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> Isect {
    let f = mt_frame(orig, a, b, c);
    let r = mt_values(dir, f.e1, f.e2, f.tv);
    let ok = abs(r.x) > 0x1p-20f * f.me1 * f.me2 && mt_inside(r.y, r.z, 0.0);
    return Isect(ok, r.w * f.s.y, r.y, r.z);
}
