// Shared declarations for tuvcast's compute entry points. Composed (prepended) by the host, see
// src/shaders/mod.rs.
//
// KEEP IN SYNC with src/layout/cast.rs (checked by tests/cpu/shaders.rs): `CastParams` and `Hit` mirror the host structs field by
// field; tests/shaders.rs checks sizes and offsets against naga's layout of these structs.

// One dispatch's parameters: a pixel tile and a triangle chunk.
struct CastParams {
    // Affine ray generator, world space (see camera.rs `RayGen`): for pixel (col, row),
    // origin = o0 + col*o_dx + row*o_dy, dir = normalize(d0 + col*d_dx + row*d_dy).
    o0: vec4<f32>,
    o_dx: vec4<f32>,
    o_dy: vec4<f32>,
    d0: vec4<f32>,
    d_dx: vec4<f32>,
    d_dy: vec4<f32>,
    // xyz: unit optical axis, for camera-space z.
    forward: vec4<f32>,
    image_size: vec2<u32>,
    tile_origin: vec2<u32>,
    tile_size: vec2<u32>,
    tri_first: u32,
    tri_count: u32,
    t_min: f32,
    t_max: f32,
    // 1 on the first chunk of a tile: start from "no hit" instead of reading `hits`.
    first_chunk: u32,
    // 0: the depth target gets ray distance t; 1: camera-space z.
    depth_kind: u32,
    // 1 when every ray starts at o0 (a pinhole camera): lets the cast share origin terms.
    shared_origin: u32,
    // 1 when the resolve writes the caller's instance target.
    instance_target: u32,
    _pad1: u32,
    _pad2: u32,
}

// The nearest hit so far of one pixel, carried between chunks.
struct Hit {
    t: f32,
    u: f32,
    v: f32,
    // Triangle id, 0xffffffff on a miss.
    id: u32,
}

const MISS_ID: u32 = 0xffffffffu;

// Result of one ray/triangle test: hit flag and (t, u, v).
struct Isect {
    hit: bool,
    t: f32,
    u: f32,
    v: f32,
}

fn ray_origin(p: CastParams, px: vec2<u32>) -> vec3<f32> {
    let fx = f32(px.x);
    let fy = f32(px.y);
    return p.o0.xyz + fx * p.o_dx.xyz + fy * p.o_dy.xyz;
}

fn ray_dir(p: CastParams, px: vec2<u32>) -> vec3<f32> {
    let fx = f32(px.x);
    let fy = f32(px.y);
    return normalize(p.d0.xyz + fx * p.d_dx.xyz + fy * p.d_dy.xyz);
}

// Nearest-hit order shared by every path (chunks, tiles, BVH): smaller t wins, and an exact tie
// goes to the smaller triangle id, so the answer does not depend on the visiting order.
fn closer(t: f32, id: u32, best: Hit) -> bool {
    return t < best.t || (t == best.t && id < best.id);
}

// Whether a test's hit lies in the accepted range t_min < t < t_max, both ends excluded (the
// explicit `< t_max`: `closer` alone would take t == t_max against the starting miss, which
// has t_max and the miss id).
fn in_range(h: Isect, t_min: f32, t_max: f32) -> bool {
    return h.hit && h.t > t_min && h.t < t_max;
}

// What `trace()` returns (src/shaders/mod.rs, the traversal interface): the nearest hit, with
// the ORIGINAL triangle id, the index of its triangle in the traversal's own triangle buffer
// (`load_tri`), and in two levels the slot of its instance, for the caller's normal
// (`world_normal`).
struct Traced {
    hit: Hit,
    slot: u32,
    inst: u32,
}
