// Entry point: primary rays through the BVH, a 2x2 pixel QUAD per invocation sharing one
// traversal (composed like cast_bvh.wgsl; src/shaders.rs `bvh_quad_module`).
//
// The four rays walk one node stream: a child is entered when any of the four rays overlaps
// it, the nearer child first by the four rays' smallest entry distance, and a popped node is
// re-tested against all four rays' current best. Node loads, the stack and the leaf's triangle
// loads are shared by four rays; each ray still runs the same `intersect` with the same
// acceptance rule and visits a superset of the nodes its own traversal would, so every pixel's
// answer is bit-identical to cast_bvh and to the plain list. Bounds as in bvh_traverse.wgsl:
// every node is entered at most once per invocation.

@group(0) @binding(0) var<uniform> params: CastParams;
@group(0) @binding(1) var<storage, read> positions: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> triangles: array<vec4<u32>>;
@group(0) @binding(3) var<storage, read_write> hits: array<Hit>;
@group(0) @binding(4) var<storage, read> tri_data: array<vec4<f32>>;

const QUAD_INF: f32 = 0x1p+127f;

// Entry distance of `n` for one ray, or QUAD_INF where the ray cannot accept a hit in it.
fn quad_entry(r: BvhRay, n: BvhNode, best: Hit, live: bool) -> f32 {
    let iv = bvh_interval(r, n);
    return select(QUAD_INF, iv.x, live && bvh_overlaps(iv, params.t_min, best.t));
}

fn quad_keep(h: Isect, k: u32, best: Hit, live: bool) -> Hit {
    if (live && h.hit && h.t > params.t_min && h.t < params.t_max) {
        let id = tri_ids[k];
        if (closer(h.t, id, best)) {
            return Hit(h.t, h.u, h.v, id);
        }
    }
    return best;
}

@compute @workgroup_size(8, 8, 1)
fn cast_bvh_quad(@builtin(global_invocation_id) gid: vec3<u32>) {
    let q = 2u * gid.xy;
    if (q.x >= params.tile_size.x || q.y >= params.tile_size.y) {
        return;
    }
    let l1 = q.x + 1u < params.tile_size.x;
    let l2 = q.y + 1u < params.tile_size.y;
    let l3 = l1 && l2;
    let p0 = params.tile_origin + q;
    let p1 = p0 + vec2<u32>(1u, 0u);
    let p2 = p0 + vec2<u32>(0u, 1u);
    let p3 = p0 + vec2<u32>(1u, 1u);
    let o0 = ray_origin(params, p0);
    let o1 = ray_origin(params, p1);
    let o2 = ray_origin(params, p2);
    let o3 = ray_origin(params, p3);
    let d0 = ray_dir(params, p0);
    let d1 = ray_dir(params, p1);
    let d2 = ray_dir(params, p2);
    let d3 = ray_dir(params, p3);
    let r0 = bvh_ray(o0, d0, bvh.scene_scale);
    let r1 = bvh_ray(o1, d1, bvh.scene_scale);
    let r2 = bvh_ray(o2, d2, bvh.scene_scale);
    let r3 = bvh_ray(o3, d3, bvh.scene_scale);
    let start = Hit(params.t_max, 0.0, 0.0, MISS_ID);
    var b0 = start;
    var b1 = start;
    var b2 = start;
    var b3 = start;

    var stack_node: array<u32, BVH_MAX_STACK>;
    var sp = 0u;
    var node = 0u;
    let root = load_node(0u);
    var go = min(min(quad_entry(r0, root, b0, true), quad_entry(r1, root, b1, l1)),
                 min(quad_entry(r2, root, b2, l2), quad_entry(r3, root, b3, l3))) < QUAD_INF;
    for (var it = 0u; go && it < bvh.node_count; it = it + 1u) {
        let n = load_node(node);
        if (n.count != BVH_INNER) {
            let end = n.index + n.count;
            for (var k = n.index; k < end; k = k + 1u) {
                let tri = load_tri(k);
                let a = load_pos(tri.x);
                let b = load_pos(tri.y);
                let c = load_pos(tri.z);
                b0 = quad_keep(intersect(o0, d0, k, a, b, c), k, b0, true);
                b1 = quad_keep(intersect(o1, d1, k, a, b, c), k, b1, l1);
                b2 = quad_keep(intersect(o2, d2, k, a, b, c), k, b2, l2);
                b3 = quad_keep(intersect(o3, d3, k, a, b, c), k, b3, l3);
            }
        } else {
            let ia = node + 1u;
            let ib = n.index;
            let na = load_node(ia);
            let nb = load_node(ib);
            let ea = min(min(quad_entry(r0, na, b0, true), quad_entry(r1, na, b1, l1)),
                         min(quad_entry(r2, na, b2, l2), quad_entry(r3, na, b3, l3)));
            let eb = min(min(quad_entry(r0, nb, b0, true), quad_entry(r1, nb, b1, l1)),
                         min(quad_entry(r2, nb, b2, l2), quad_entry(r3, nb, b3, l3)));
            let ha = ea < QUAD_INF;
            let hb = eb < QUAD_INF;
            if (ha && hb) {
                if (eb < ea) {
                    stack_node[sp] = ia;
                    node = ib;
                } else {
                    stack_node[sp] = ib;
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
        // Pop the next pending node that one of the four rays can still accept a hit in.
        go = false;
        while (sp > 0u) {
            sp = sp - 1u;
            let cand = stack_node[sp];
            let cn = load_node(cand);
            let e = min(min(quad_entry(r0, cn, b0, true), quad_entry(r1, cn, b1, l1)),
                        min(quad_entry(r2, cn, b2, l2), quad_entry(r3, cn, b3, l3)));
            if (e < QUAD_INF) {
                node = cand;
                go = true;
                break;
            }
        }
    }
    let w = params.image_size.x;
    hits[p0.y * w + p0.x] = b0;
    if (l1) {
        hits[p1.y * w + p1.x] = b1;
    }
    if (l2) {
        hits[p2.y * w + p2.x] = b2;
    }
    if (l3) {
        hits[p3.y * w + p3.x] = b3;
    }
}
