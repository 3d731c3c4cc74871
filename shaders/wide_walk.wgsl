// The wide walk over the 4-wide quantized BVH (src/accel/wide.rs), mirrored step for step on
// the CPU by src/accel/wide_walk.rs (for one ray): a `walk_packet` in place of bvh_walk.wgsl's,
// over the same ray packets, so the binary kernels' packets and entry points run it unchanged
// (trace_bvh.wgsl + cast_bvh.wgsl: one ray; cast_bvh_quad.wgsl: a 2x2 quad; src/shaders/mod.rs
// `bvh_wide_module`, `bvh_wide_quad_module`). Composed after bvh_lane.wgsl and
// wide_bindings.wgsl (the nodes and their dequantized boxes), with walk_inner.wgsl (the
// packets' `WalkStep`). Of the packet interface (bvh_walk.wgsl) it calls `packet_enters` (on a
// dequantized box, handed over as a BvhNode), `packet_takes` and `packet_leaf`; the packet's
// wide file (wide_lane.wgsl, wide_quad.wgsl) adds
//
//   fn wide_keeps(p: ptr<function, Packet>, t: f32) -> bool
//       whether a child pushed with entry distance t may still hold a hit for one of the rays
//       (t at most the largest of their nearest distances: a ray that did not overlap the
//       box at push time cannot later, its nearest hit only comes closer);
//   const WIDE_POP_STEPS, WIDE_NODE_STEPS, WIDE_LEAF_STEPS: u32
//       the loop iterations (back-edges) the packet's own loops take in a `wide_keeps`, in
//       the four `packet_enters` of a node, and per triangle of `packet_leaf` (the budget).
//
// A stack of (child, entry distance): at a wide node the four boxes are tested (one 16-word
// fetch for four boxes, where the binary walk loads 8 words a box), the children the ray can
// accept a hit in are ordered near first, the nearest is entered and the others pushed far
// first; a popped child is skipped when its entry distance is beyond the nearest hit.
//
// Same answers as the plain triangle list, bit for bit: the leaves are the binary BVH's (same
// triangles, same `intersect`, same acceptance rule), and each dequantized box contains its
// binary box, so the monotone widened slab test (src/accel/ray_box.rs) enters it wherever the
// binary walk would enter any node below it: every triangle that could be accepted is tested.
// A packet's rays visit a superset of the children each one's own walk would.
//
// Bounds (the module is created without naga's checks): every wide node is entered at most
// once (a tree, indices increasing, checked: src/accel/wide_check.rs), so the walk enters at
// most 4 * wide_count + 1 children and pops at most 3 * wide_count entries: the loop runs at
// most 8 * wide_count + 2 times. The stack holds at most three pending siblings per wide
// level above the child being walked, and the deepest leaf is at most BVH_MAX_STACK wide
// levels down (at most the binary depth, which the host checks): WIDE_STACK entries. A leaf
// holds at most 64 triangles (checked).
//
// The budget (Mesa 22.3 ends every loop of an invocation after 65,535 back-edges in all; see
// bvh_walk.wgsl for the SIMD group argument, which carries over): the walk counts one step
// per iteration of its loop (a pop, with the child it enters, or the child entered directly),
// plus the packet's own loop iterations: WIDE_POP_STEPS for a pop, WIDE_NODE_STEPS for a
// node's four box tests (themselves straight-line code, not a loop) and WIDE_LEAF_STEPS per
// triangle of a leaf (at most WIDE_MAX_LEAF). One iteration so takes at most WIDE_ITER_STEPS.
// The walk stops, unfinished, at the first iteration that finds `budget - WIDE_SLACK` steps
// taken, so an invocation takes at most budget + WALK_OVERSHOOT_STEPS steps, the binary
// walk's overshoot (src/gpu/budget.rs `WALK_OVERSHOOT`; tests/cpu/bvh_wgsl.rs checks the
// constants), and the host's `walk_budget` keeps a group under the limit as it does for the
// binary kernels. An unfinished ray keeps its
// nearest hit so far and the binary stackless continuation (bvh_resume.wgsl) finishes it from
// the root. With no wide nodes (`wide_count` 0: a tree the host could not collapse) every ray
// is left to the continuation.

// Three pending siblings per wide level.
const WIDE_STACK: u32 = 3u * BVH_MAX_STACK;
// The binary walk's stack size, which the packets size their per-entry stores by (unused here).
const WALK_STACK: u32 = BVH_MAX_STACK;
const WIDE_FAR: f32 = 0x1p+127f;
// The largest leaf (src/accel/config.rs MAX_LEAF_LIMIT) and the steps a binary walk may take
// past its budget (src/gpu/budget.rs WALK_OVERSHOOT).
const WIDE_MAX_LEAF: u32 = 64u;
const WALK_OVERSHOOT_STEPS: u32 = 97u;
// The most steps one iteration of the walk takes, and how far before its budget the walk
// stops so that it overshoots no more than the binary walk.
const WIDE_ITER_STEPS: u32 = 1u + WIDE_POP_STEPS + max(WIDE_NODE_STEPS, WIDE_MAX_LEAF * WIDE_LEAF_STEPS);
const WIDE_SLACK: u32 = max(WIDE_ITER_STEPS, WALK_OVERSHOOT_STEPS) - WALK_OVERSHOOT_STEPS;

// Pending children: reference (node index or first triangle), kind byte and entry distance.
struct WideStack {
    refs: array<u32, WIDE_STACK>,
    kinds: array<u32, WIDE_STACK>,
    ts: array<f32, WIDE_STACK>,
    sp: u32,
}

// Slot j of a node as the ray sees it.
struct WideCand {
    hit: bool,
    t: f32,
    j: u32,
}

fn wide_cand(p: ptr<function, Packet>, n: WideNode, j: u32) -> WideCand {
    let e = packet_enters(p, wide_box(n, j));
    let hit = packet_takes(e) && wide_kind(n, j) != WIDE_EMPTY;
    return WideCand(hit, select(WIDE_FAR, e.t, hit), j);
}

// Orders a before b: hit children first, nearer first among them.
fn wide_order(a: ptr<function, WideCand>, b: ptr<function, WideCand>) {
    let x = *a;
    let y = *b;
    if (y.hit && (!x.hit || y.t < x.t)) {
        *a = y;
        *b = x;
    }
}

fn wide_push(s: ptr<function, WideStack>, n: WideNode, c: WideCand) {
    if (c.hit) {
        let i = (*s).sp;
        (*s).refs[i] = n.child[c.j];
        (*s).kinds[i] = wide_kind(n, c.j);
        (*s).ts[i] = c.t;
        (*s).sp = i + 1u;
    }
}

// The walk of packet `p` within `budget` steps (the bound above); whether it finished.
fn walk_packet(p: ptr<function, Packet>, budget: u32) -> bool {
    if (bvh.wide_count == 0u) {
        return false;
    }
    var s: WideStack;
    s.sp = 0u;
    var cur = 0u;
    var kind = WIDE_INNER;
    var have = true;
    var steps = 0u;
    let bound = 8u * bvh.wide_count + 2u;
    for (var it = 0u; it < bound; it = it + 1u) {
        if (steps + WIDE_SLACK >= budget) {
            return false;
        }
        steps = steps + 1u;
        if (!have) {
            if (s.sp == 0u) {
                return true;
            }
            s.sp = s.sp - 1u;
            steps = steps + WIDE_POP_STEPS;
            if (!wide_keeps(p, s.ts[s.sp])) {
                continue;
            }
            cur = s.refs[s.sp];
            kind = s.kinds[s.sp];
        }
        have = false;
        if (kind != WIDE_INNER) {
            packet_leaf(p, cur, cur + kind);
            steps = steps + kind * WIDE_LEAF_STEPS;
            continue;
        }
        let n = load_wide(cur);
        steps = steps + WIDE_NODE_STEPS;
        var c0 = wide_cand(p, n, 0u);
        var c1 = wide_cand(p, n, 1u);
        var c2 = wide_cand(p, n, 2u);
        var c3 = wide_cand(p, n, 3u);
        // A sorting network of four.
        wide_order(&c0, &c1);
        wide_order(&c2, &c3);
        wide_order(&c0, &c2);
        wide_order(&c1, &c3);
        wide_order(&c1, &c2);
        if (c0.hit) {
            cur = n.child[c0.j];
            kind = wide_kind(n, c0.j);
            have = true;
        }
        wide_push(&s, n, c3);
        wide_push(&s, n, c2);
        wide_push(&s, n, c1);
    }
    // Only a tree with more entries than the bound gets here; the collapse makes none.
    return true;
}
