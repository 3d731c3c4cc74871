// The BVH's stack-and-pop traversal, written once for every BVH kernel (src/shaders/mod.rs,
// the traversal interface). Composed after common.wgsl, src/accel/bvh.wgsl (node struct, slab
// test), scene_bindings.wgsl, bvh_bindings.wgsl and the method with its `intersect` glue; the
// kernel's file, composed after this one, supplies the ray packet that the walk serves:
//
//   struct Packet                  (or `alias Packet = ...`) the rays and their nearest hits
//   fn packet_enters(p: ptr<function, Packet>, n: BvhNode) -> NodeEntry
//       this invocation's view of node n: whether its rays can accept a hit in it, and from
//       which entry distance;
//   fn packet_takes(e: NodeEntry) -> bool
//       whether the walk enters a node so seen (for a subgroup-wide walk: any lane's view);
//   fn packet_prefers(b: NodeEntry, a: NodeEntry) -> bool
//       whether, both taken, child b is entered before child a (the nearer first);
//       (these two come from bvh_walk_local.wgsl for a packet held by one invocation)
//   fn packet_push(p: ptr<function, Packet>, i: u32, e: NodeEntry)
//       a far child seen as `e` is pushed at stack entry i (a one-ray packet keeps e.t);
//   fn packet_resumes(p: ptr<function, Packet>, node: u32, i: u32) -> bool
//       whether the node popped from entry i is still worth entering: a one-ray packet
//       compares the kept distance with its nearest hit, a many-ray one re-tests the node
//       (so it keeps nothing: a per-lane stack store costs as much as a node test);
//   fn packet_leaf(p: ptr<function, Packet>, first: u32, end: u32)
//       tests reordered triangles first..end against the packet's rays.
//
// Same answers as the plain triangle list, bit for bit: the leaves run the same `intersect`, a
// hit is accepted under the same rule (`bvh_keep`: t_min < t < t_max, then `closer` on the
// ORIGINAL id from `tri_ids`), and a box is skipped only when the widened slab test proves that
// none of its triangles can be accepted (see src/accel/ray_box.rs). A packet's rays visit a
// superset of the nodes each one's own traversal would, so every ray's answer is the same.
//
// Bounds (the modules are created without naga's checks): every node is entered at most once
// per walk, so the loop runs at most `node_count` times; the stack never holds more than the
// tree's depth, which the host checks is <= BVH_MAX_STACK; leaves hold few triangles.

// A node as seen by a packet: can it hold an accepted hit, and from which distance on.
struct NodeEntry {
    hit: bool,
    t: f32,
}

// One ray's traversal state: the ray, its slab-test form, its range and its nearest hit.
struct Lane {
    o: vec3<f32>,
    d: vec3<f32>,
    r: BvhRay,
    t_min: f32,
    t_max: f32,
    best: Traced,
}

fn lane(o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32, start: Hit) -> Lane {
    return Lane(o, d, bvh_ray(o, d, bvh.scene_scale), t_min, t_max, Traced(start, 0u));
}

// Node n for one lane. Inclusive of best.t: a tie at the best distance with a smaller id must
// be seen. `live`: false for a lane outside the image, which must not steer a shared walk.
fn lane_entry(l: Lane, n: BvhNode, live: bool) -> NodeEntry {
    let iv = bvh_interval(l.r, n);
    return NodeEntry(live && bvh_overlaps(iv, l.t_min, l.best.hit.t), iv.x);
}

// The BVH's acceptance rule for the test `h` of reordered triangle k: the hit with the
// original id where it beats `cur`, else `cur`.
fn bvh_keep(h: Isect, k: u32, t_min: f32, t_max: f32, cur: Traced, live: bool) -> Traced {
    if (live && in_range(h, t_min, t_max)) {
        let id = tri_ids[k];
        if (closer(h.t, id, cur.hit)) {
            return Traced(Hit(h.t, h.u, h.v, id), k);
        }
    }
    return cur;
}

// A leaf's triangles first..end against one lane.
fn lane_leaf(l: Lane, first: u32, end: u32, live: bool) -> Traced {
    var best = l.best;
    for (var k = first; k < end; k = k + 1u) {
        let tri = load_tri(k);
        let h = intersect(l.o, l.d, k, load_pos(tri.x), load_pos(tri.y), load_pos(tri.z));
        best = bvh_keep(h, k, l.t_min, l.t_max, best, live);
    }
    return best;
}

fn bvh_walk(p: ptr<function, Packet>) {
    if (!packet_takes(packet_enters(p, load_node(0u)))) {
        return;
    }
    // Pending far children (the packet keeps what else it needs per entry).
    var stack_node: array<u32, BVH_MAX_STACK>;
    var sp = 0u;
    var node = 0u;
    for (var it = 0u; it < bvh.node_count; it = it + 1u) {
        let n = load_node(node);
        if (n.count != BVH_INNER) {
            packet_leaf(p, n.index, n.index + n.count);
        } else {
            let ia = node + 1u;
            let ib = n.index;
            let ea = packet_enters(p, load_node(ia));
            let eb = packet_enters(p, load_node(ib));
            let ha = packet_takes(ea);
            let hb = packet_takes(eb);
            if (ha && hb) {
                if (packet_prefers(eb, ea)) {
                    stack_node[sp] = ia;
                    packet_push(p, sp, ea);
                    node = ib;
                } else {
                    stack_node[sp] = ib;
                    packet_push(p, sp, eb);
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
        // Pop the next pending node that the packet can still accept a hit in.
        var found = false;
        while (sp > 0u) {
            sp = sp - 1u;
            if (packet_resumes(p, stack_node[sp], sp)) {
                node = stack_node[sp];
                found = true;
                break;
            }
        }
        if (!found) {
            break;
        }
    }
}
