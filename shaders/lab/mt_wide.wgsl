// Lab candidate C of issue 10 (not a product method): `mt` with the barycentric bounds widened
// by 2^-20. It closes most shared-edge holes, but neighbours now overlap by 2^-20 of their
// size, so the nearest hit can move to the other triangle of an edge (other-triangle ids,
// tests/gpu/candidates.rs), and it is no longer MT97 where MT97 hits.
// Composed after shaders/mt.wgsl (mt_frame, mt_values, mt_inside).
//
// KEEP IN SYNC with src/lab/mirror/candidates.rs `mt_wide`.

fn intersect_mt_wide(orig: vec3<f32>, dir: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> Isect {
    let f = mt_frame(orig, a, b, c);
    let r = mt_values(dir, f.e1, f.e2, f.tv);
    let ok = r.x != 0.0 && mt_inside(r.y, r.z, 0x1p-20f);
    return Isect(ok, r.w * f.s.y, r.y, r.z);
}
