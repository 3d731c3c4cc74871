// Two levels (src/accel/two_level): the instances (binding 15) and how a lane moves into and
// out of one. Composed after bvh_lane.wgsl. The BVH bindings hold the combined node array:
// nodes 0..bvh.tlas_nodes are the top level's, whose leaves hold one instance each (`index`:
// its slot here, `count`: 1); every mesh's BVH follows, its triangles in the shared reordered
// buffer, positions in object space, and `tri_ids` the id within the mesh.
//
// KEEP IN SYNC with src/layout/instance.rs (checked by tests/cpu/shaders.rs): `TlInstance`.

struct TlInstance {
    // Object-from-world rows: object.x = dot(row0, (world, 1)), and so on.
    row0: vec4<f32>,
    row1: vec4<f32>,
    row2: vec4<f32>,
    root: u32,
    first_id: u32,
    flags: u32,
    scale: f32,
}

@group(0) @binding(15) var<storage, read> instances: array<TlInstance>;

// Lane `l0` (in world space, `w`) as it enters the instance in `slot`: its ray in object space (the
// same parameter t: o' + t d' maps to o + t d, so hits compare in world t), the mesh's slab
// widening and the instance's first id. A mirrored instance needs nothing more: in object
// space the triangles keep their own winding and the ray is mirrored with the world, so a
// culling method sees the front face it would see over the flattened scene (where the
// triangle's flag flips the world-space test instead).
fn entered(l0: Lane, w: WorldRay, slot: u32) -> Lane {
    var l = l0;
    let g = instances[slot];
    let o = vec4<f32>(w.o, 1.0);
    let d = vec4<f32>(w.d, 0.0);
    let oo = vec3<f32>(dot(g.row0, o), dot(g.row1, o), dot(g.row2, o));
    let od = vec3<f32>(dot(g.row0, d), dot(g.row1, d), dot(g.row2, d));
    // The object-space direction is as long as the world one (unit) divided by the
    // instance's scale; the methods' error bounds (the watertight ones' pbrt-v4 t bound adds
    // sheared x and z magnitudes) assume a unit-sized direction, as over the flattened
    // scene. So it is scaled by the power of two s that brings its largest component into
    // [1, 2), exactly; a hit at t'' along it is at t = s t'' along the world ray, also exact
    // (`t_scale`). The biased exponent is clamped so that s stays a normal f32.
    let e = clamp((bitcast<u32>(max(max(abs(od.x), abs(od.y)), abs(od.z))) >> 23u) & 0xffu, 1u, 253u);
    let s = bitcast<f32>((254u - e) << 23u);
    let dn = od * s;
    l.o = oo;
    l.d = dn;
    l.r = bvh_ray(oo, dn, g.scale);
    l.id_base = g.first_id;
    l.inst = slot;
    l.t_scale = s;
    return l;
}

// Lane `l0` back in world space `w`. (Lanes go by value: naga's SPIR-V output does not take a
// pointer to a packet's member as an argument.)
fn left(l0: Lane, w: WorldRay) -> Lane {
    var l = l0;
    l.o = w.o;
    l.d = w.d;
    l.r = w.r;
    l.id_base = 0u;
    l.t_scale = 1.0;
    return l;
}

// Whether node i is a top-level one.
fn is_top(i: u32) -> bool {
    return i < bvh.tlas_nodes;
}

// The world-space normal of object-space normal `n` of instance `t.inst`'s triangle: the
// inverse transpose, and the sign of the determinant, so that it is the cross product of the
// world-space edges as over the flattened scene.
fn world_normal(t: Traced, n: vec3<f32>) -> vec3<f32> {
    let g = instances[t.inst];
    let m = n.x * g.row0.xyz + n.y * g.row1.xyz + n.z * g.row2.xyz;
    return select(m, -m, (g.flags & 1u) != 0u);
}
