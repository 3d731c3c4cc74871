// One hit of a list (count-then-fill): written by hits_fill.wgsl, sorted by hits_sort.wgsl.
//
// KEEP IN SYNC with src/layout/hits.rs (checked by tests/cpu/shaders.rs): `ListHit`.

// t in units of the given direction, (u, v), the ORIGINAL triangle id (flattened over two
// levels, as the nearest-hit path gives it) and its instance id (instance_of.wgsl).
struct ListHit {
    t: f32,
    u: f32,
    v: f32,
    id: u32,
    instance: u32,
}
