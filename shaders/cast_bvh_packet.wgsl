// Entry point: primary rays through the BVH, a BLOCK of up to 4x4 pixels per invocation
// sharing one walk (composed like cast_bvh_quad.wgsl, with this file's packet for
// bvh_walk.wgsl; src/shaders/mod.rs `bvh_packet_module`, and with tlas_packet.wgsl's hooks for
// tlas_walk.wgsl: `tlas_packet_module`). On lavapipe every load at a non-constant address is a
// per-lane loop, so the cost of a walk is the words it fetches: here each node and each
// triangle is fetched once for the block's rays.
//
// The block's side is the override PACKET_SIDE (1, 2 or 4: `RayCasterOptions::packet_side`;
// 1 where the hardware already merges the lanes' fetches); arrays are sized for the largest.
// Rays outside the tile are left out of the packet, so every ray in it is live.
//
// How the rays share the walk (Overbeck et al. 2008, "Large ray packets for real-time Whitted
// ray tracing"; tinybvh's `BVH::Intersect256Rays`):
// - First active ray. Each node is tested against the rays in order from `first`, the first
//   ray that overlapped its parent (the rays before it missed an ancestor, whose box holds
//   every triangle of this subtree); it is entered as soon as one overlaps, and that ray is
//   the children's `first`. A pushed child keeps its own (`stack_first`), and a popped one is
//   re-tested from there against the rays' current nearest hits.
// - Frustum culling. Where the first ray misses, one test of the block's bounds
//   (`frustum_misses`) against the box before the rest are tested one by one: it says "every
//   ray misses" only where each ray's own widened slab test (`lane_entry`) would say so.
// - Leaves test triangles against the rays from `first` on, under the same acceptance rule
//   (`lane_keep`). So each ray meets every triangle its own walk would (and maybe more, which
//   cannot change the nearest hit under `closer`): every pixel is bit-identical to `plain`,
//   to `quad` and to the plain triangle list.
//
// The budget (Mesa 22.3: 65,535 back-edges per invocation, EVERY loop counted, a packet's
// loops over its rays too). The walk's own count (bvh_walk.wgsl: a step per node, triangle and
// pop) does not see those loops, so the packet keeps its own count, `work`, of EVERY loop
// iteration its calls cause: one for the walk's iteration that made the call (each outer
// iteration makes at least one call, each pop one), plus each iteration over rays, triangles
// and rays per triangle. A call first checks that its worst case fits in `limit` (the host's
// walk budget, `resume.head.walk_budget`), else it marks the packet spent and does nothing; a
// spent packet takes no node, so the walk only pops its stack (at most WALK_STACK iterations),
// and in two levels leaves its instance once (PACKET_MAX). So an invocation's walk takes at
// most limit + 1 + WALK_STACK + PACKET_MAX iterations, at most walk_budget + 81 <=
// walk_budget + WALK_OVERSHOOT (src/gpu/budget.rs, `PACKET_OVERSHOOT`), and the host's bound
// for a SIMD group holds unchanged. A spent packet keeps every ray's nearest hit so far (a
// real hit: an upper bound) and leaves all its rays to the continuation, as the quad does.

@group(0) @binding(0) var<uniform> params: CastParams;
@group(0) @binding(3) var<storage, read_write> hits: array<Hit>;

// The block's side in pixels: 1, 2 or 4 (the host checks it and sets it per pipeline).
override PACKET_SIDE: u32 = 4u;
// Rays in the largest block: sizes the packet's arrays.
const PACKET_MAX: u32 = 16u;
// The frustum test's extra widening, relative to the magnitudes its slab distances subtract:
// 8 ulps of f32 (see `frustum_misses`).
const FRUSTUM_EPS: f32 = 0x1p-20f;

// Bounds of the block's rays in the slab test's form (`BvhRay`, bvh_ray in src/accel/bvh.wgsl)
// and of their t scales (two levels: each ray's object-to-world power of two; 1 over one BVH).
struct Frustum {
    o_lo: vec3<f32>,
    o_hi: vec3<f32>,
    inv_lo: vec3<f32>,
    inv_hi: vec3<f32>,
    pad_hi: vec3<f32>,
    s_lo: f32,
    s_hi: f32,
}

// A node test's outcome: the entry of the first ray that overlaps it (from which t on) and
// that ray's index; `count` where none does.
struct PacketEntry {
    e: NodeEntry,
    first: u32,
}

// The rays 0..count, in the block's row-major order (pixels outside the tile left out), the
// `first` of each pushed node by stack entry, and (two levels) each ray's world ray while the
// packet walks inside an instance. Apart from `Packet`, as private variables of their own:
// llvmpipe moves a variable that is indexed at a non-constant index wholly to scratch
// memory, where every access is a per-lane gather, so kept in the packet they would take its
// scalar state there with them. The rays' own reads stay gathers (they are indexed from the
// first active ray on): on llvmpipe that is what this kernel costs over the quad, whose loops
// of four run at constant indices (docs/accel.md).
var<private> packet_lanes: array<Lane, PACKET_MAX>;
var<private> packet_stack_first: array<u32, WALK_STACK>;
var<private> packet_worlds: array<WorldRay, PACKET_MAX>;

// The walk's state besides the rays (bvh_walk.wgsl's `Packet`): scalars only, so that it
// stays in registers.
struct Packet {
    // Rays in the block.
    count: u32,
    // The slab bounds of the rays in the space being walked, and (two levels, tlas_packet.wgsl)
    // of their world rays while inside an instance.
    frustum: Frustum,
    world_frustum: Frustum,
    // The largest nearest-hit t of the rays: a box entered beyond it holds nothing for any.
    t_far: f32,
    // The first ray that may accept a hit in the node being walked.
    first: u32,
    // `walk_inner` tests two children in a row and enters the preferred: the first child's
    // outcome is kept until the second comes (`pair`), then the near child's `first` becomes
    // the walk's and the far one's waits for `packet_push`. `single`: the next test is of a
    // root (the tree's, or an instance's), entered next where taken.
    pair: bool,
    pair_entry: PacketEntry,
    far_first: u32,
    single: bool,
    // The budget (see the header): iterations taken, the most allowed, whether it ran out.
    work: u32,
    limit: u32,
    spent: bool,
}

// Whether `worst` more iterations fit in the packet's budget (the caller then adds those it
// takes); else marks the packet spent.
fn packet_spend(p: ptr<function, Packet>, worst: u32) -> bool {
    if ((*p).spent || (*p).work + worst > (*p).limit) {
        (*p).spent = true;
        return false;
    }
    return true;
}

// The bounds of rays 0..count in their current space.
fn packet_frustum(p: ptr<function, Packet>) -> Frustum {
    let l0 = packet_lanes[0];
    var f = Frustum(l0.r.origin, l0.r.origin, l0.r.inv_dir, l0.r.inv_dir, l0.r.pad_t, l0.t_scale, l0.t_scale);
    for (var j = 1u; j < (*p).count; j = j + 1u) {
        let l = packet_lanes[j];
        f.o_lo = min(f.o_lo, l.r.origin);
        f.o_hi = max(f.o_hi, l.r.origin);
        f.inv_lo = min(f.inv_lo, l.r.inv_dir);
        f.inv_hi = max(f.inv_hi, l.r.inv_dir);
        f.pad_hi = max(f.pad_hi, l.r.pad_t);
        f.s_lo = min(f.s_lo, l.t_scale);
        f.s_hi = max(f.s_hi, l.t_scale);
    }
    return f;
}

// The least and the most of x * inv over x in [x_lo, x_hi], inv in [i_lo, i_hi], as rounded
// products: a rounded product is monotone in each factor (the direction set by the other's
// sign), so both are at corners.
fn product_lo(x_lo: vec3<f32>, x_hi: vec3<f32>, i_lo: vec3<f32>, i_hi: vec3<f32>) -> vec3<f32> {
    return min(min(x_lo * i_lo, x_lo * i_hi), min(x_hi * i_lo, x_hi * i_hi));
}

fn product_hi(x_lo: vec3<f32>, x_hi: vec3<f32>, i_lo: vec3<f32>, i_hi: vec3<f32>) -> vec3<f32> {
    return max(max(x_lo * i_lo, x_lo * i_hi), max(x_hi * i_lo, x_hi * i_hi));
}

// Whether every ray of the block misses node n under its own widened slab test, i.e. no ray
// can accept a hit in it. Each step of `bvh_interval` is bounded over the block: a rounded
// difference, product, min, max and the final scaling are each monotone in every argument,
// so evaluating them at the bounds (`f`) bounds every ray's own rounded values: a lower bound
// of each ray's t_near, an upper bound of its t_far. Then, if the lower bound is past the
// upper one, past every ray's nearest hit (`t_far`), or the upper one is before t_min, each
// ray's own test fails too. The bounds are further widened by FRUSTUM_EPS times the
// magnitudes subtracted (8 ulps of them), so that a compiler that evaluates a ray's
// `min(t0, t1) - pad` or this test with a different rounding (a fused multiply-add, which
// shifts a result by at most an ulp of the product) still cannot make the test skip a box
// that ray would take. Relative throughout: a scene and camera scaled by 2^k give the same
// answer (tests/gpu/scale_sweep.rs).
fn frustum_misses(f: Frustum, n: BvhNode, t_min: f32, t_far: f32) -> bool {
    let t0_lo = product_lo(n.aabb_min - f.o_hi, n.aabb_min - f.o_lo, f.inv_lo, f.inv_hi);
    let t0_hi = product_hi(n.aabb_min - f.o_hi, n.aabb_min - f.o_lo, f.inv_lo, f.inv_hi);
    let t1_lo = product_lo(n.aabb_max - f.o_hi, n.aabb_max - f.o_lo, f.inv_lo, f.inv_hi);
    let t1_hi = product_hi(n.aabb_max - f.o_hi, n.aabb_max - f.o_lo, f.inv_lo, f.inv_hi);
    let lo = min(t0_lo, t1_lo);
    let hi = max(t0_hi, t1_hi);
    let near = lo - f.pad_hi - FRUSTUM_EPS * (abs(lo) + f.pad_hi);
    let far = hi + f.pad_hi + FRUSTUM_EPS * (abs(hi) + f.pad_hi);
    let tn = max(max(near.x, near.y), near.z);
    let tf = min(min(far.x, far.y), far.z);
    let tn_w = tn * select(1.0 + BVH_GAMMA3_2, 1.0 - BVH_GAMMA3_2, tn >= 0.0);
    let tf_w = tf * select(1.0 - BVH_GAMMA3_2, 1.0 + BVH_GAMMA3_2, tf >= 0.0);
    // In world t, as `lane_entry` compares (its product by the ray's scale, a power of two in
    // [s_lo, s_hi], is monotone too, and may round: overflow, underflow).
    let wn = min(tn_w * f.s_lo, tn_w * f.s_hi);
    let wf = max(tf_w * f.s_lo, tf_w * f.s_hi);
    return wn > wf || wf < t_min || wn > t_far;
}

// Node n against the rays from j0 on (see the header): the first that overlaps it.
fn packet_test(p: ptr<function, Packet>, n: BvhNode, j0: u32) -> PacketEntry {
    let count = (*p).count;
    let none = PacketEntry(NodeEntry(false, 0.0), count);
    // The walk's iteration that made this call, and at worst one per ray.
    if (j0 >= count || !packet_spend(p, 1u + count - j0)) {
        return none;
    }
    (*p).work = (*p).work + 1u;
    let e = lane_entry(packet_lanes[j0], n, true);
    if (e.hit) {
        return PacketEntry(e, j0);
    }
    if (frustum_misses((*p).frustum, n, packet_lanes[j0].t_min, (*p).t_far)) {
        return none;
    }
    for (var j = j0 + 1u; j < count; j = j + 1u) {
        (*p).work = (*p).work + 1u;
        let ej = lane_entry(packet_lanes[j], n, true);
        if (ej.hit) {
            return PacketEntry(ej, j);
        }
    }
    return none;
}

fn packet_enters(p: ptr<function, Packet>, n: BvhNode) -> NodeEntry {
    let r = packet_test(p, n, (*p).first);
    if ((*p).single) {
        (*p).single = false;
        (*p).first = r.first;
    } else if (!(*p).pair) {
        (*p).pair = true;
        (*p).pair_entry = r;
    } else {
        // The second child: walk_inner enters the preferred of the two taken (the nearer).
        (*p).pair = false;
        let a = (*p).pair_entry;
        if (a.e.hit && r.e.hit) {
            let b_near = packet_prefers(r.e, a.e);
            (*p).first = select(a.first, r.first, b_near);
            (*p).far_first = select(r.first, a.first, b_near);
        } else if (a.e.hit) {
            (*p).first = a.first;
        } else if (r.e.hit) {
            (*p).first = r.first;
        }
    }
    return r.e;
}

fn packet_push(p: ptr<function, Packet>, i: u32, e: NodeEntry) {
    packet_stack_first[i] = (*p).far_first;
}

fn packet_resumes(p: ptr<function, Packet>, node: u32, i: u32) -> WalkStep {
    let n = load_node(node);
    let r = packet_test(p, n, packet_stack_first[i]);
    if (r.e.hit) {
        (*p).first = r.first;
    }
    return walk_step_if(r.e.hit, node, n);
}

fn packet_leaf(p: ptr<function, Packet>, first: u32, end: u32) {
    let j0 = (*p).first;
    let count = (*p).count;
    for (var k = first; k < end; k = k + 1u) {
        // This iteration (the walk's own, for the first), and one per ray.
        if (!packet_spend(p, 1u + count - j0)) {
            return;
        }
        (*p).work = (*p).work + 1u + count - j0;
        let v = load_tri_verts(k);
        for (var j = j0; j < count; j = j + 1u) {
            let l = packet_lanes[j];
            let h = intersect(l.o, l.d, k, v.a, v.b, v.c);
            packet_lanes[j].best = lane_keep(l, h, k, true);
        }
    }
    if (!packet_spend(p, count)) {
        return;
    }
    (*p).work = (*p).work + count;
    var t_far = packet_lanes[0].best.hit.t;
    for (var j = 1u; j < count; j = j + 1u) {
        t_far = max(t_far, packet_lanes[j].best.hit.t);
    }
    (*p).t_far = t_far;
}

// Pixel j of the block at q (row-major), in tile coordinates.
fn block_pixel(q: vec2<u32>, j: u32) -> vec2<u32> {
    return q + vec2<u32>(j % PACKET_SIDE, j / PACKET_SIDE);
}

fn in_tile(g: vec2<u32>) -> bool {
    return g.x < params.tile_size.x && g.y < params.tile_size.y;
}

@compute @workgroup_size(8, 8, 1)
fn cast_bvh_packet(@builtin(global_invocation_id) gid: vec3<u32>) {
    let q = PACKET_SIDE * gid.xy;
    if (!in_tile(q)) {
        return;
    }
    let start = Hit(params.t_max, 0.0, 0.0, MISS_ID);
    let rays = PACKET_SIDE * PACKET_SIDE;
    var p: Packet;
    var c = 0u;
    for (var j = 0u; j < rays; j = j + 1u) {
        let g = block_pixel(q, j);
        if (in_tile(g)) {
            let px = params.tile_origin + g;
            packet_lanes[c] = lane(ray_origin(params, px), ray_dir(params, px), params.t_min, params.t_max, start);
            packet_worlds[c] = world_ray(packet_lanes[c]);
            c = c + 1u;
        }
    }
    p.count = c;
    p.frustum = packet_frustum(&p);
    p.world_frustum = p.frustum;
    p.t_far = params.t_max;
    p.first = 0u;
    p.pair = false;
    p.single = true;
    p.work = 0u;
    p.limit = resume.head.walk_budget;
    p.spent = false;
    // One budget for the block: an unfinished walk leaves all its rays to the continuation.
    let finished = walk_packet(&p, resume.head.walk_budget) && !p.spent;
    let w = params.image_size.x;
    c = 0u;
    for (var j = 0u; j < rays; j = j + 1u) {
        let g = block_pixel(q, j);
        if (in_tile(g)) {
            let px = params.tile_origin + g;
            let i = px.y * w + px.x;
            hits[i] = packet_lanes[c].best.hit;
            first_pass_done(i, finished);
            c = c + 1u;
        }
    }
}
