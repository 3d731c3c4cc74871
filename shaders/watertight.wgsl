// Watertight (Woop, Benthin & Wald 2013) with the paper's f64 fallback: where an f32 edge
// function comes out exactly 0, all three are recomputed in f64, where the products of f32
// values are exact, so the sign is exact. Needs SHADER_F64. Shared code: watertight_common.wgsl.
//
// KEEP IN SYNC with src/lab/mirror/watertight.rs `watertight` (the CPU mirror).

fn wt_edges_f64(pa: vec3<f32>, pb: vec3<f32>, pc: vec3<f32>) -> vec3<f32> {
    let ax = f64(pa.x);
    let ay = f64(pa.y);
    let bx = f64(pb.x);
    let by = f64(pb.y);
    let cx = f64(pc.x);
    let cy = f64(pc.y);
    return vec3<f32>(f32(cx * by - cy * bx), f32(ax * cy - ay * cx), f32(bx * ay - by * ax));
}

fn intersect_watertight(orig: vec3<f32>, dir: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> Isect {
    let r = wt_ray(dir);
    let pa = wt_vertex(r, a - orig);
    let pb = wt_vertex(r, b - orig);
    let pc = wt_vertex(r, c - orig);
    var uvw = vec3<f32>(pc.x * pb.y - pc.y * pb.x, pa.x * pc.y - pa.y * pc.x, pb.x * pa.y - pb.y * pa.x);
    if (uvw.x == 0.0 || uvw.y == 0.0 || uvw.z == 0.0) {
        uvw = wt_edges_f64(pa, pb, pc);
    }
    return wt_finish(pa, pb, pc, uvw);
}
