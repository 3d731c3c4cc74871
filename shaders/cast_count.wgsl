// Entry point: explicit rays against a plain triangle list, for the accuracy and stability
// suites (src/lab/accuracy/). Per ray it keeps the nearest hit (as cast_brute.wgsl: t > t_min,
// t < t_max, ties to the smaller id), counts every triangle the method reports hit in range
// (so a ray through a shared edge shows a double hit), and counts tests that reported a hit
// with a non-finite t, u or v (in range or not). Composed after common.wgsl, scene_bindings.wgsl
// and the method (src/shaders/mod.rs `count_module`). Not a `trace()` user: it needs every hit,
// not the nearest, so it walks the list itself.
// One ray per invocation; triangles in chunks of at most `tri_count` (< 65,535, lavapipe's
// loop limit), carried in `out`.
//
// KEEP IN SYNC with src/layout/count.rs (`CountParams`, `CountOut`; checked by tests/cpu/shaders.rs), src/lab/count.rs and its CPU mirror
// `accuracy::count_cpu`.

struct CountParams {
    ray_count: u32,
    tri_first: u32,
    tri_count: u32,
    first_chunk: u32,
    t_min: f32,
    t_max: f32,
    _pad0: u32,
    _pad1: u32,
}

struct CountOut {
    t: f32,
    u: f32,
    v: f32,
    id: u32,
    count: u32,
    nonfinite: u32,
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(0) var<uniform> cparams: CountParams;
@group(0) @binding(3) var<storage, read_write> counts: array<CountOut>;
// Two vec4 per ray: (origin, 0), (direction, 0).
@group(0) @binding(5) var<storage, read> rays: array<vec4<f32>>;

fn finite(x: f32) -> bool {
    return abs(x) <= 3.4028235e38;
}

@compute @workgroup_size(64, 1, 1)
fn cast_count(@builtin(global_invocation_id) gid: vec3<u32>) {
    let r = gid.x;
    if (r >= cparams.ray_count) {
        return;
    }
    let orig = rays[2u * r].xyz;
    let dir = rays[2u * r + 1u].xyz;
    var best = CountOut(cparams.t_max, 0.0, 0.0, MISS_ID, 0u, 0u, 0u, 0u);
    if (cparams.first_chunk == 0u) {
        best = counts[r];
    }
    let end = cparams.tri_first + cparams.tri_count;
    for (var i = cparams.tri_first; i < end; i = i + 1u) {
        let tri = triangles[i];
        let h = intersect(orig, dir, i, positions[tri.x].xyz, positions[tri.y].xyz, positions[tri.z].xyz);
        if (!h.hit) {
            continue;
        }
        if (!(finite(h.t) && finite(h.u) && finite(h.v))) {
            best.nonfinite = best.nonfinite + 1u;
            continue;
        }
        if (h.t > cparams.t_min && h.t < cparams.t_max) {
            best.count = best.count + 1u;
            if (h.t < best.t || (h.t == best.t && i < best.id)) {
                best.t = h.t;
                best.u = h.u;
                best.v = h.v;
                best.id = i;
            }
        }
    }
    counts[r] = best;
}
