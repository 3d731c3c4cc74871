// Entry point: primary rays through the BVH with SUBGROUP-SHARED traversal. Composed like
// cast_bvh.wgsl, plus this file (src/shaders.rs `bvh_subgroup_module`); needs
// wgpu::Features::SUBGROUP.
//
// The lanes of a subgroup (8 on lavapipe: a 4x2 pixel block here) walk ONE node stream: a child
// is entered when any lane's ray overlaps it (`subgroupAny`), the nearer child first by the
// lanes' smallest entry distance (`subgroupMin`), and a popped node is re-tested against every
// lane's current best. The node index, the stack and the leaf's triangle indices are then
// subgroup-uniform, so the compiler loads them once per subgroup instead of gathering per lane.
// Each lane still tests its own ray with the same `intersect` and the same acceptance rule, and
// visits a superset of the nodes its own traversal would (never skipping one its ray overlaps),
// so every pixel's answer is bit-identical to cast_bvh and to the plain list.

@group(0) @binding(0) var<uniform> params: CastParams;
@group(0) @binding(1) var<storage, read> positions: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> triangles: array<vec4<u32>>;
@group(0) @binding(3) var<storage, read_write> hits: array<Hit>;
@group(0) @binding(4) var<storage, read> tri_data: array<vec4<f32>>;

const SG_INF: f32 = 0x1p+127f;

fn bvh_trace_subgroup(o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32, start: Hit, live: bool) -> Hit {
    var best = start;
    let r = bvh_ray(o, d, bvh.scene_scale);
    if (!subgroupAny(live && bvh_overlaps(bvh_interval(r, load_node(0u)), t_min, best.t))) {
        return best;
    }
    var stack_node: array<u32, BVH_MAX_STACK>;
    var sp = 0u;
    var node = 0u;
    for (var it = 0u; it < bvh.node_count; it = it + 1u) {
        let n = load_node(node);
        if (n.count != BVH_INNER) {
            let end = n.index + n.count;
            for (var k = n.index; k < end; k = k + 1u) {
                let tri = load_tri(k);
                let h = intersect(o, d, k, load_pos(tri.x), load_pos(tri.y), load_pos(tri.z));
                if (live && h.hit && h.t > t_min && h.t < t_max) {
                    let id = tri_ids[k];
                    if (closer(h.t, id, best)) {
                        best = Hit(h.t, h.u, h.v, id);
                    }
                }
            }
        } else {
            let ia = node + 1u;
            let ib = n.index;
            let ra = bvh_interval(r, load_node(ia));
            let rb = bvh_interval(r, load_node(ib));
            let ha = live && bvh_overlaps(ra, t_min, best.t);
            let hb = live && bvh_overlaps(rb, t_min, best.t);
            let any_a = subgroupAny(ha);
            let any_b = subgroupAny(hb);
            if (any_a && any_b) {
                let na = subgroupMin(select(SG_INF, ra.x, ha));
                let nb = subgroupMin(select(SG_INF, rb.x, hb));
                if (nb < na) {
                    stack_node[sp] = ia;
                    node = ib;
                } else {
                    stack_node[sp] = ib;
                    node = ia;
                }
                sp = sp + 1u;
                continue;
            }
            if (any_a) {
                node = ia;
                continue;
            }
            if (any_b) {
                node = ib;
                continue;
            }
        }
        // Pop the next pending node that some lane's ray can still accept a hit in.
        var found = false;
        while (sp > 0u) {
            sp = sp - 1u;
            let cand = stack_node[sp];
            if (subgroupAny(live && bvh_overlaps(bvh_interval(r, load_node(cand)), t_min, best.t))) {
                node = cand;
                found = true;
                break;
            }
        }
        if (!found) {
            break;
        }
    }
    return best;
}

// 64 invocations cover an 8x8 pixel tile; each subgroup of 8 a 4x2 block of it.
@compute @workgroup_size(64, 1, 1)
fn cast_bvh_subgroup(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let s = lid >> 3u;
    let local = vec2<u32>((s & 1u) * 4u + (lid & 3u), (s >> 1u) * 2u + ((lid >> 2u) & 1u));
    let g = wg.xy * 8u + local;
    let live = g.x < params.tile_size.x && g.y < params.tile_size.y;
    let px = params.tile_origin + select(vec2<u32>(0u), g, live);
    let start = Hit(params.t_max, 0.0, 0.0, MISS_ID);
    let best = bvh_trace_subgroup(ray_origin(params, px), ray_dir(params, px), params.t_min, params.t_max, start, live);
    if (live) {
        hits[px.y * params.image_size.x + px.x] = best;
    }
}
