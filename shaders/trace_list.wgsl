// Traversal: the plain triangle list (src/shaders/mod.rs, the traversal interface). Brute
// force: every triangle of the span against the ray, so the host plans chunks of at most
// `max_chunk` triangles (Debian 12's Mesa 22.3 lavapipe ends an invocation after 65,535 loop
// iterations) and carries the nearest hit between them in `start`.

fn load_tri(i: u32) -> vec4<u32> {
    return triangles[i];
}

fn load_pos(i: u32) -> vec3<f32> {
    return positions[i].xyz;
}

// The nearest hit over triangles [span.x, span.x + span.y) with t_min < t < t_max, ties to the
// smaller id, starting from `start`. The list is the scene's own order: `slot` is the id.
fn trace(o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32, start: Hit, span: vec2<u32>) -> Traced {
    var best = start;
    let end = span.x + span.y;
    for (var i = span.x; i < end; i = i + 1u) {
        let tri = load_tri(i);
        let h = intersect(o, d, i, load_pos(tri.x), load_pos(tri.y), load_pos(tri.z));
        if (in_range(h, t_min, t_max) && closer(h.t, i, best)) {
            best = Hit(h.t, h.u, h.v, i);
        }
    }
    return Traced(best, best.id, 0u);
}

// The world-space form of normal `n` of the triangle in `t.slot`: the list is in world space.
fn world_normal(t: Traced, n: vec3<f32>) -> vec3<f32> {
    return n;
}
