// Baldwin & Weber 2016, "Fast Ray-Triangle Intersections by Coordinate Transformation", JCGT
// 5(3). Per triangle, the host precomputes (in f64, rounded once) the affine map T that sends
// A, B, C to (0,0,0), (1,0,0), (0,1,0) and the "free" unit axis (the one where the normal is
// largest) to (0,0,1). tri_data holds T's three rows, 3 vec4 = 48 B per triangle: row i is
// (T[i][0..3], offset). The paper's compact form stores 9 floats plus the free-column selector;
// the full rows cost 12 floats but need no branch on the selector (its zeros and ones
// multiply exactly). The test: transformed origin and direction z give t, the world hit point
// transformed by rows 0 and 1 gives (u, v). A degenerate triangle (zero normal, or a map that
// overflows f32) gets the marker rows 0, 0, (0, 0, 0, 1): its direction z is 0, never a hit.
//
// KEEP IN SYNC with src/lab/mirror/planes.rs `baldwin_weber` and src/methods/precompute.rs `baldwin_weber`.

fn intersect_baldwin_weber(orig: vec3<f32>, dir: vec3<f32>, tri: u32) -> Isect {
    var r = Isect(false, 0.0, 0.0, 0.0);
    let r0 = tri_data[3u * tri];
    let r1 = tri_data[3u * tri + 1u];
    let r2 = tri_data[3u * tri + 2u];
    let trans_s = dot(r2.xyz, orig) + r2.w;
    let trans_d = dot(r2.xyz, dir);
    if (trans_d == 0.0) {
        return r;
    }
    let t = -trans_s / trans_d;
    let p = orig + t * dir;
    let u = dot(r0.xyz, p) + r0.w;
    let v = dot(r1.xyz, p) + r1.w;
    if (u >= 0.0 && v >= 0.0 && u + v <= 1.0) {
        r.hit = true;
        r.t = t;
        r.u = u;
        r.v = v;
    }
    return r;
}
