// Havel & Herout 2010, "Yet Faster Ray-Triangle Intersection (Using SSE4)", IEEE TVCG 16(3).
// Per triangle, the host precomputes (in f64, rounded once) the plane (n = e1 × e2, d = n·A)
// and two edge planes scaled so that they give the barycentrics directly:
// n1 = (e2 × n)/|n|², d1 = -n1·A and n2 = (n × e1)/|n|², d2 = -n2·A. tri_data: 3 vec4 = 48 B
// per triangle, (n, d), (n1, d1), (n2, d2). The test works with det-scaled quantities and one
// division at the end; inside where u', v' and det - u' - v' have one sign (inclusive). A
// degenerate triangle gets all-zero data: det = 0, never a hit.
//
// KEEP IN SYNC with src/lab/mirror/planes.rs `havel_herout` and src/methods/precompute.rs `havel_herout`.

fn intersect_havel_herout(orig: vec3<f32>, dir: vec3<f32>, tri: u32) -> Isect {
    var r = Isect(false, 0.0, 0.0, 0.0);
    let pl = tri_data[3u * tri];
    let p1 = tri_data[3u * tri + 1u];
    let p2 = tri_data[3u * tri + 2u];
    let det = dot(pl.xyz, dir);
    if (det == 0.0) {
        return r;
    }
    let tt = pl.w - dot(pl.xyz, orig);
    let p = det * orig + tt * dir;
    let u = dot(p, p1.xyz) + det * p1.w;
    let v = dot(p, p2.xyz) + det * p2.w;
    let w = det - u - v;
    if ((u >= 0.0 && v >= 0.0 && w >= 0.0) || (u <= 0.0 && v <= 0.0 && w <= 0.0)) {
        let inv_det = 1.0 / det;
        r.hit = true;
        r.t = tt * inv_det;
        r.u = u * inv_det;
        r.v = v * inv_det;
    }
    return r;
}
