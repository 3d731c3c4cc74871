// tuvcast BVH traversal, shared by the cast_bvh and cast_rays (BVH) entry points. Composed
// after common.wgsl, src/accel/bvh.wgsl (node struct, slab test) and the intersection method
// with its `intersect` glue; the entry point declares `positions` (binding 1) and `triangles`
// (binding 2, the REORDERED triangles) and `tri_data` (the method's, computed from the
// reordered triangles: `intersect`'s `tri` is the reordered index), this file the BVH's own
// bindings 6..12.
//
// Same answers as the plain triangle loop, bit for bit: the leaves run the same `intersect`, a
// hit is accepted under the same rule (t_min < t < t_max, then `closer` on the ORIGINAL id
// from `tri_ids`), and a box is skipped only when the widened slab test proves that none of its
// triangles can be accepted (see src/accel/ray_box.rs).
//
// Large scenes: one storage binding may be too small (lavapipe: 128 MiB), so nodes, reordered
// triangles and positions are each split over several bindings by index range: element i of a
// split array lives in binding i / split, at i % split (`BvhParams`). Unused bindings alias
// the first buffer and are never read.
//
// Bounds (the module is created without naga's checks): every node is entered at most once
// per ray, so the traversal loop runs at most `node_count` times; the stack never holds more
// than the tree's depth, which the host checks is <= BVH_MAX_STACK; leaves hold few triangles.

struct BvhParams {
    scene_scale: f32,
    node_count: u32,
    // Elements per binding of the split arrays.
    node_split: u32,
    tri_split: u32,
    vert_split: u32,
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

fn load_pos(i: u32) -> vec3<f32> {
    if (i < bvh.vert_split) {
        return positions[i].xyz;
    }
    return positions1[i - bvh.vert_split].xyz;
}

// A traversal's answer: the nearest hit (original id) and the reordered index of its triangle.
struct BvhTrace {
    hit: Hit,
    slot: u32,
}

// The nearest hit of one ray with t_min < t < t_max, ties to the smaller original id, starting
// from `start` (normally t = t_max and MISS_ID).
fn bvh_trace(o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32, start: Hit) -> BvhTrace {
    var best = start;
    var slot = 0u;
    let r = bvh_ray(o, d, bvh.scene_scale);
    if (!bvh_overlaps(bvh_interval(r, load_node(0u)), t_min, best.t)) {
        return BvhTrace(best, slot);
    }
    // Pending far children and their entry distances.
    var stack_node: array<u32, BVH_MAX_STACK>;
    var stack_t: array<f32, BVH_MAX_STACK>;
    var sp = 0u;
    var node = 0u;
    for (var it = 0u; it < bvh.node_count; it = it + 1u) {
        let n = load_node(node);
        if (n.count != BVH_INNER) {
            let end = n.index + n.count;
            for (var k = n.index; k < end; k = k + 1u) {
                let tri = load_tri(k);
                let h = intersect(o, d, k, load_pos(tri.x), load_pos(tri.y), load_pos(tri.z));
                if (h.hit && h.t > t_min && h.t < t_max) {
                    let id = tri_ids[k];
                    if (closer(h.t, id, best)) {
                        best = Hit(h.t, h.u, h.v, id);
                        slot = k;
                    }
                }
            }
        } else {
            let ia = node + 1u;
            let ib = n.index;
            let ra = bvh_interval(r, load_node(ia));
            let rb = bvh_interval(r, load_node(ib));
            // Inclusive of best.t: a tie at the best distance with a smaller id must be seen.
            let ha = bvh_overlaps(ra, t_min, best.t);
            let hb = bvh_overlaps(rb, t_min, best.t);
            if (ha && hb) {
                if (rb.x < ra.x) {
                    stack_node[sp] = ia;
                    stack_t[sp] = ra.x;
                    node = ib;
                } else {
                    stack_node[sp] = ib;
                    stack_t[sp] = rb.x;
                    node = ia;
                }
                sp = sp + 1u;
                continue;
            }
            if (ha) {
                node = ia;
                continue;
            }
            if (hb) {
                node = ib;
                continue;
            }
        }
        // Pop the next pending node that can still hold an accepted hit.
        var found = false;
        while (sp > 0u) {
            sp = sp - 1u;
            if (stack_t[sp] <= best.t) {
                node = stack_node[sp];
                found = true;
                break;
            }
        }
        if (!found) {
            break;
        }
    }
    return BvhTrace(best, slot);
}

