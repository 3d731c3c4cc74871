// The BVH's bindings 6..14 (the binding map: src/shaders/mod.rs) and its split-array loads,
// composed into every BVH module after scene_bindings.wgsl, src/accel/bvh.wgsl (the node
// struct) and resume_state.wgsl. With a BVH, `triangles` (binding 2) holds the REORDERED
// triangles and `tri_data` the method's data computed from them: `intersect`'s `tri` is the
// reordered index, and `tri_ids` maps it back to the original id.
//
// Leaves in order, vertices inline: with a BVH, the vertex bindings hold each reordered
// triangle's three corners at its own index k, one array per corner (`load_tri_verts`), so a
// leaf's test loads them without the index indirection; `triangles[k]` is (3k, 3k + 1,
// 3k + 2, flags), vertex 3k + j being corner j of triangle k, so `load_tri` and `load_pos`
// still give any triangle's vertices (the normals). One array per corner, split like the
// triangles, rather than the three in turn over one array split six ways: a triangle's test
// then has six load sites, not three walks down a chain of six (on Mesa 25 lavapipe a load
// site in a divergent branch is expected to cost its per-lane loop even where few lanes take
// it; the chain form ran no faster than the shared vertices it replaced in a side-by-side
// `bench accel` on a loaded machine).
//
// Large scenes: one storage binding may be too small (lavapipe: 128 MiB), so nodes, reordered
// triangles and positions are each split over several bindings by index range: element i of a
// split array lives in binding i / split, at i % split (`BvhParams`). Unused bindings alias
// the first buffer and are never read. The inline vertices take six bindings: each corner's
// array two, split at `vert_split` (the triangles' split: both are 16 bytes an element).

struct BvhParams {
    scene_scale: f32,
    node_count: u32,
    // Elements per binding of the split arrays.
    node_split: u32,
    tri_split: u32,
    vert_split: u32,
    // Two levels (tlas_walk.wgsl): nodes 0..tlas_nodes are the top level's, over
    // `instance_count` instances; 0 over one BVH.
    tlas_nodes: u32,
    instance_count: u32,
    // The wide nodes (wide_bindings.wgsl, bindings 20 and 21): how many, and per binding;
    // wide_count 0 where there are none.
    wide_count: u32,
    wide_split: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(6) var<uniform> bvh: BvhParams;
@group(0) @binding(7) var<storage, read> tri_ids: array<u32>;
@group(0) @binding(8) var<storage, read> nodes: array<BvhNode>;
@group(0) @binding(9) var<storage, read> nodes1: array<BvhNode>;
@group(0) @binding(10) var<storage, read> nodes2: array<BvhNode>;
@group(0) @binding(11) var<storage, read> triangles1: array<vec4<u32>>;
@group(0) @binding(12) var<storage, read> positions1: array<vec4<f32>>;
@group(0) @binding(16) var<storage, read> positions2: array<vec4<f32>>;
@group(0) @binding(17) var<storage, read> positions3: array<vec4<f32>>;
@group(0) @binding(18) var<storage, read> positions4: array<vec4<f32>>;
@group(0) @binding(19) var<storage, read> positions5: array<vec4<f32>>;
// Per node, where the stackless continuation goes when the node's subtree is skipped or done
// (src/accel/escape.rs). 4 bytes per node: always one binding (the nodes need three of 32).
@group(0) @binding(13) var<storage, read> escapes: array<u32>;
// The view's or batch's resume state (resume_state.wgsl), the pass's own buffer.
@group(0) @binding(14) var<storage, read_write> resume: Resume;

// Records where ray i's walk goes on (`next`: a node, or BVH_DONE) and, if anywhere, flags the
// continuation as needed. A first pass that ran out of budget gives the root: the continuation
// restarts the ray stackless, pruning with the nearest hit carried in the output, so it never
// accepts a worse hit, and tests each triangle at most once within its own walk.
fn resume_set(i: u32, next: u32) {
    resume.next[i] = next;
    if (next != BVH_DONE) {
        atomicStore(&resume.head.pending, 1u);
    }
}

// `resume_set` after a first pass: BVH_DONE if its walk finished, else the root.
fn first_pass_done(i: u32, finished: bool) {
    resume_set(i, select(0u, BVH_DONE, finished));
}

fn load_node(i: u32) -> BvhNode {
    if (i < bvh.node_split) {
        return nodes[i];
    }
    let j = i - bvh.node_split;
    if (j < bvh.node_split) {
        return nodes1[j];
    }
    return nodes2[j - bvh.node_split];
}

fn load_tri(i: u32) -> vec4<u32> {
    if (i < bvh.tri_split) {
        return triangles[i];
    }
    return triangles1[i - bvh.tri_split];
}

// Reordered triangle k's vertices, inline in leaf order: no index to follow.
struct TriVerts {
    a: vec3<f32>,
    b: vec3<f32>,
    c: vec3<f32>,
}

fn load_tri_verts(k: u32) -> TriVerts {
    if (k < bvh.vert_split) {
        return TriVerts(positions[k].xyz, positions2[k].xyz, positions4[k].xyz);
    }
    let j = k - bvh.vert_split;
    return TriVerts(positions1[j].xyz, positions3[j].xyz, positions5[j].xyz);
}

// Vertex i of `load_tri`'s records: corner i % 3 of triangle i / 3 (the normals' path, once a
// ray; the leaves call `load_tri_verts`).
fn load_pos(i: u32) -> vec3<f32> {
    let v = load_tri_verts(i / 3u);
    let j = i % 3u;
    return select(select(v.c, v.b, j == 1u), v.a, j == 0u);
}
