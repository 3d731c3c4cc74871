// The scene's bindings, the same in every cast module (the binding map: src/shaders/mod.rs).
// Composed by `compose` ahead of the method, which may read them: `positions` and `triangles`
// as uploaded by `GpuScene` (reordered where the scene has a BVH, its vertices then inline in
// leaf order: bvh_bindings.wgsl), and `tri_data`, the method's
// per-triangle precomputation (`Method::precompute`; 16 dummy bytes where the method has none),
// indexed like `triangles`. Each entry point declares only its own params (0), output (3) and,
// for explicit rays, input (5).

@group(0) @binding(1) var<storage, read> positions: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> triangles: array<vec4<u32>>;
@group(0) @binding(4) var<storage, read> tri_data: array<vec4<f32>>;
