// Entry point (`sort_round`): one round of odd-even transposition sort of every ray's segment
// of a filled hit list (hits_fill.wgsl), by (t, id), the order a list's contract promises.
// One invocation per pair (i, i + 1) of the flat list, both in the same ray's segment and i's
// place in the segment of the round's parity: compare, and swap if out of order. A segment
// of k hits is sorted after k rounds, so the host records as many rounds as the longest
// segment (it has the counts: src/gpu/rays/hits/). No loop but the bisection of the offsets
// (at most 32 halvings), so Mesa 22.3's loop limit never binds. Self-contained (own bindings).
//
// Composed after list_hit.wgsl.
//
// KEEP IN SYNC with src/layout/hits.rs (checked by tests/cpu/shaders.rs): `SortParams`.

struct SortParams {
    // Hits in the list (offsets[rays]).
    hits: u32,
    rays: u32,
    // 0 or 1: which pairs this round compares.
    parity: u32,
    _pad0: u32,
}

@group(0) @binding(0) var<uniform> sparams: SortParams;
@group(0) @binding(1) var<storage, read_write> list: array<ListHit>;
@group(0) @binding(2) var<storage, read> offsets: array<u32>;

// The ray whose segment holds hit i < hits: the last r with offsets[r] <= i.
fn segment_of(i: u32) -> u32 {
    var lo = 0u;
    var hi = sparams.rays;
    while (hi - lo > 1u) {
        let mid = lo + (hi - lo) / 2u;
        if (offsets[mid] <= i) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return lo;
}

fn before(a: ListHit, b: ListHit) -> bool {
    return a.t < b.t || (a.t == b.t && a.id < b.id);
}

@compute @workgroup_size(64, 1, 1)
fn sort_round(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) ng: vec3<u32>) {
    let i = gid.y * ng.x * 64u + gid.x;
    if (i + 1u >= sparams.hits || i + 1u >= arrayLength(&list)) {
        return;
    }
    let r = segment_of(i);
    let first = offsets[r];
    if (i + 1u >= offsets[r + 1u] || ((i - first) & 1u) != sparams.parity) {
        return;
    }
    let a = list[i];
    let b = list[i + 1u];
    if (before(b, a)) {
        list[i] = b;
        list[i + 1u] = a;
    }
}
