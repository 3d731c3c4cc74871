// Shared by watertight.wgsl and watertight_nof64.wgsl: Woop, Benthin & Wald 2013, "Watertight
// Ray/Triangle Intersection", JCGT 2(1), with pbrt-v4's conservative bound on t.
//
// Per ray: kz = the dimension where |dir| is largest, kx and ky the next two (swapped where
// dir[kz] < 0, which preserves the winding), and the shear Sx = dx/dz, Sy = dy/dz, Sz = 1/dz.
// Per vertex: translate by -orig, shear into ray space. Each transformed vertex depends only on
// that vertex and the ray, so two triangles sharing an edge see the same two 2-D points, and
// the edge functions U, V, W (2-D cross products) are evaluated with an exactly right sign
// (see the two files), so their signs agree across the edge: no ray slips between two
// triangles. Ties (an edge function exactly 0) count as inside for both neighbours, so an
// edge or vertex ray may hit two or more triangles (a double hit), never none.
//
// The all-hits queries (src/gpu/rays/hits/) need each crossing once: their pipelines set the
// override `ties_once`, and then a tie is decided for exactly one of the triangles that meet
// there (`wt_owns`); every other pipeline keeps the default (false) and the double hits.
//
// After the hit, t must exceed pbrt-v4's conservative bound on its own rounding error
// (`IntersectTriangle`, pbrt-v4 src/pbrt/shapes.h): a hit whose t might be ≤ 0 is refused,
// which also keeps a ray that starts on a surface from hitting it.
//
// KEEP IN SYNC with src/lab/mirror/watertight.rs `watertight` (the CPU mirror).

const WT_EPS: f32 = 5.9604645e-8; // 2^-24, f32's unit roundoff

override ties_once: bool = false;

fn wt_gamma(n: f32) -> f32 {
    return (n * WT_EPS) / (1.0 - n * WT_EPS);
}

struct WtRay {
    kx: u32,
    ky: u32,
    kz: u32,
    s: vec3<f32>,
}

fn wt_ray(dir: vec3<f32>) -> WtRay {
    let ad = abs(dir);
    var kz = 0u;
    if (ad.y > ad.x) {
        kz = 1u;
    }
    if (ad.z > max(ad.x, ad.y)) {
        kz = 2u;
    }
    var kx = (kz + 1u) % 3u;
    var ky = (kx + 1u) % 3u;
    if (dir[kz] < 0.0) {
        let k = kx;
        kx = ky;
        ky = k;
    }
    let s = vec3<f32>(dir[kx] / dir[kz], dir[ky] / dir[kz], 1.0 / dir[kz]);
    return WtRay(kx, ky, kz, s);
}

// The 2-D sheared vertex (x, y) and its sheared z.
fn wt_vertex(r: WtRay, p: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(p[r.kx] - r.s.x * p[r.kz], p[r.ky] - r.s.y * p[r.kz], r.s.z * p[r.kz]);
}

// The rest of the test, given the three edge functions.
fn wt_finish(pa: vec3<f32>, pb: vec3<f32>, pc: vec3<f32>, uvw: vec3<f32>) -> Isect {
    var r = Isect(false, 0.0, 0.0, 0.0);
    let e0 = uvw.x;
    let e1 = uvw.y;
    let e2 = uvw.z;
    if ((e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0)) {
        return r;
    }
    let det = e0 + e1 + e2;
    if (det == 0.0) {
        return r;
    }
    if (ties_once && !wt_owns(pa, pb, pc, uvw, det)) {
        return r;
    }
    let tt = e0 * pa.z + e1 * pb.z + e2 * pc.z;
    if ((det < 0.0 && tt >= 0.0) || (det > 0.0 && tt <= 0.0)) {
        return r;
    }
    let inv_det = 1.0 / det;
    let t = tt * inv_det;
    // pbrt-v4's conservative bound on t's error.
    let max_zt = max(abs(pa.z), max(abs(pb.z), abs(pc.z)));
    let delta_z = wt_gamma(3.0) * max_zt;
    let max_xt = max(abs(pa.x), max(abs(pb.x), abs(pc.x)));
    let max_yt = max(abs(pa.y), max(abs(pb.y), abs(pc.y)));
    let delta_x = wt_gamma(5.0) * (max_xt + max_zt);
    let delta_y = wt_gamma(5.0) * (max_yt + max_zt);
    let delta_e = 2.0 * (wt_gamma(2.0) * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
    let max_e = max(abs(e0), max(abs(e1), abs(e2)));
    let delta_t = 3.0 * (wt_gamma(3.0) * max_e * max_zt + delta_e * max_zt + delta_z * max_e) * abs(inv_det);
    if (t <= delta_t) {
        return r;
    }
    r.hit = true;
    r.t = t;
    // e0 weighs A, e1 B, e2 C: u is B's weight, v C's.
    r.u = e1 * inv_det;
    r.v = e2 * inv_det;
    return r;
}

// Whether the ray (the origin of the sheared 2-D plane) belongs to edge p -> q of a triangle
// with determinant sign `s`, where its edge function is exactly 0. The rule is a symbolic
// perturbation of the point: it belongs where the point moved by (-1, +eps) lies inside, i.e.
// where the edge, directed with the interior on its left (d = -s (q - p)), has d.y > 0, or
// d.y == 0 and d.x > 0. The neighbour across a shared edge of a consistently oriented mesh
// sees the same two sheared points in the other order, so exactly one of them owns the edge,
// and exactly one triangle of a fan that covers a vertex owns the vertex (the perturbed point
// lies in exactly one). The subtraction's sign is exact, so is the decision.
fn wt_owned(p: vec3<f32>, q: vec3<f32>, s: f32) -> bool {
    let d = -s * (q.xy - p.xy);
    return d.y > 0.0 || (d.y == 0.0 && d.x > 0.0);
}

// Every edge whose function is exactly 0 (e.x: b -> c, e.y: c -> a, e.z: a -> b) is owned.
fn wt_owns(pa: vec3<f32>, pb: vec3<f32>, pc: vec3<f32>, e: vec3<f32>, det: f32) -> bool {
    let s = sign(det);
    return (e.x != 0.0 || wt_owned(pb, pc, s))
        && (e.y != 0.0 || wt_owned(pc, pa, s))
        && (e.z != 0.0 || wt_owned(pa, pb, s));
}
