// The 4-wide quantized nodes (src/accel/wide.rs: layout, collapse and why the boxes stay
// conservative) and their loads: bindings 23 and 24 (the binding map, src/shaders/mod.rs),
// split by index range like the binary nodes (element i in binding i / wide_split). Composed
// after bvh_bindings.wgsl (BvhParams' wide_count and wide_split) and src/accel/bvh.wgsl (the
// BvhNode a dequantized box is handed to the slab test as).

// `kinds` byte of an inner child and of an unused slot; any other value is a leaf's count.
const WIDE_INNER: u32 = 0xfeu;
const WIDE_EMPTY: u32 = 0xffu;

// 64 bytes, four vec4 words: one fetch tests four boxes.
struct WideNode {
    // The grid origin (the binary node's box minimum).
    origin: vec3<f32>,
    // Bytes 0..3: each axis's step as an f32 exponent field (biased, 1..246); byte 3: the
    // number of children.
    exps: u32,
    // Per axis, child j's lower plane in grid steps, in byte j.
    lo: vec3<u32>,
    // Child j's upper plane on x, then on y and z, in byte j.
    hi_x: u32,
    hi_yz: vec2<u32>,
    // Byte j: child j's leaf triangle count (at most 64), WIDE_INNER or WIDE_EMPTY.
    kinds: u32,
    _pad: u32,
    // Inner: the child's wide node index; leaf: its first reordered triangle.
    child: vec4<u32>,
}

@group(0) @binding(23) var<storage, read> wide_nodes: array<WideNode>;
@group(0) @binding(24) var<storage, read> wide_nodes1: array<WideNode>;

fn load_wide(i: u32) -> WideNode {
    if (i < bvh.wide_split) {
        return wide_nodes[i];
    }
    return wide_nodes1[i - bvh.wide_split];
}

// Child j's kind byte.
fn wide_kind(n: WideNode, j: u32) -> u32 {
    return (n.kinds >> (8u * j)) & 0xffu;
}

// Child j's box, dequantized: origin + q * 2^e per plane. The product is exact (8 bits times
// a power of two), so the sum is the one rounding, fused or not; the host checked in f64 that
// this very f32 box contains the child's (`wide_box` in src/accel/wide.rs computes it alike).
fn wide_box(n: WideNode, j: u32) -> BvhNode {
    let sh = vec3<u32>(8u * j);
    let byte = vec3<u32>(0xffu);
    let e = (vec3<u32>(n.exps) >> vec3<u32>(0u, 8u, 16u)) & byte;
    let s = bitcast<vec3<f32>>(e << vec3<u32>(23u));
    let lo = vec3<f32>((n.lo >> sh) & byte);
    let hi = vec3<f32>((vec3<u32>(n.hi_x, n.hi_yz) >> sh) & byte);
    return BvhNode(n.origin + lo * s, 0u, n.origin + hi * s, 0u);
}
