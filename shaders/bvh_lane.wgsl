// One ray's state in a BVH walk and the tests it makes (src/shaders/mod.rs, the traversal
// interface): a node's entry for a ray, the acceptance rule, a triangle and a leaf against a
// ray. Shared by the one-level walks (bvh_walk.wgsl, bvh_resume.wgsl and the packets) and the
// two-level ones (tlas_walk.wgsl, tlas_resume.wgsl). Composed after bvh_bindings.wgsl.

// A node as seen by a packet: can it hold an accepted hit, and from which distance on.
struct NodeEntry {
    hit: bool,
    t: f32,
}

// One ray's traversal state: the ray, its slab-test form, its range and its nearest hit. In
// two levels (tlas_walk.wgsl) o, d and r are in the space of the instance being walked, `inst`
// is its slot and `id_base` its first triangle id, and `t_scale` the power of two that turns
// the walk's t into the world ray's (the object-space direction is rescaled to a unit-sized
// one, see `entered`); over one BVH they are 0, 0 and 1. t_min, t_max and `best` are
// always in world t.
struct Lane {
    o: vec3<f32>,
    d: vec3<f32>,
    r: BvhRay,
    t_min: f32,
    t_max: f32,
    best: Traced,
    id_base: u32,
    inst: u32,
    t_scale: f32,
}

fn lane(o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32, start: Hit) -> Lane {
    let r = bvh_ray(o, d, bvh.scene_scale);
    return Lane(o, d, r, t_min, t_max, Traced(start, 0u, 0u), 0u, 0u, 1.0);
}

// Node n for one lane. Inclusive of best.t: a tie at the best distance with a smaller id must
// be seen. `live`: false for a lane outside the image, which must not steer a shared walk.
fn lane_entry(l: Lane, n: BvhNode, live: bool) -> NodeEntry {
    // In world t: exact (a power of two; 1 over one BVH).
    let iv = bvh_interval(l.r, n) * l.t_scale;
    return NodeEntry(live && bvh_overlaps(iv, l.t_min, l.best.hit.t), iv.x);
}

// Test `h` of lane `l` with t in world t: exact (a power of two; 1 over one BVH).
fn lane_world(l: Lane, h: Isect) -> Isect {
    var w = h;
    w.t = h.t * l.t_scale;
    return w;
}

// The BVH's acceptance rule for the test `h` of reordered triangle k against lane `l`: the hit
// with the original id (`id_base` + the id map's: in two levels the flattened scene's id too)
// where it beats the lane's nearest, else that one. The hit remembers the lane's instance.
fn lane_keep(l: Lane, h: Isect, k: u32, live: bool) -> Traced {
    let w = lane_world(l, h);
    if (live && in_range(w, l.t_min, l.t_max)) {
        let id = l.id_base + tri_ids[k];
        if (closer(w.t, id, l.best.hit)) {
            return Traced(Hit(w.t, w.u, w.v, id), k, l.inst);
        }
    }
    return l.best;
}

// Reordered triangle k against one lane: the lane's nearest hit after it.
fn lane_test(l: Lane, k: u32, live: bool) -> Traced {
    let v = load_tri_verts(k);
    let h = intersect(l.o, l.d, k, v.a, v.b, v.c);
    return lane_keep(l, h, k, live);
}

// A leaf's triangles first..end against one lane.
fn lane_leaf(l: Lane, first: u32, end: u32, live: bool) -> Traced {
    var cur = l;
    for (var k = first; k < end; k = k + 1u) {
        cur.best = lane_test(cur, k, live);
    }
    return cur.best;
}


// What a budgeted walk of one ray gives (`trace_budgeted`, trace_bvh.wgsl and tlas_walk.wgsl):
// its nearest hit so far and whether the walk finished.
struct Walked {
    traced: Traced,
    finished: bool,
}

// A lane's world-space ray, kept while it walks inside an instance (two levels,
// tlas_bindings.wgsl); packets hold one per lane.
struct WorldRay {
    o: vec3<f32>,
    d: vec3<f32>,
    r: BvhRay,
}

fn world_ray(l: Lane) -> WorldRay {
    return WorldRay(l.o, l.d, l.r);
}
