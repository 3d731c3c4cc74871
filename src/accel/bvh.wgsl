// tuvcast BVH, shader side: the node layout and the ray/box test, mirrored from
// src/accel/bvh.rs and src/accel/ray_box.rs (tests/bvh_wgsl.rs checks that the layout and the
// constants match). Include it ahead of the traversal; the traversal itself follows
// `Bvh::intersect_counted` step for step.

// Entries of the traversal stack; the build guarantees depth <= BVH_MAX_STACK.
const BVH_MAX_STACK: u32 = 32u;
// `count` of an inner node. A leaf's count may be 0 (the empty BVH's root).
const BVH_INNER: u32 = 0xffffffffu;
// Direction components below this magnitude are replaced by +-BVH_DIR_MIN (2^-60): no 1/0.
const BVH_DIR_MIN: f32 = 0x1p-60f;
// Boxes are widened by BVH_PAD_REL * (max|origin| + scene_scale) on every side (2^-14).
const BVH_PAD_REL: f32 = 0x1p-14f;
// 2 * gamma(3): pbrt's widening of the slab interval for its own rounding.
const BVH_GAMMA3_2: f32 = 3.5762793e-7;

// 32 bytes: aabb_min at 0, index at 12, aabb_max at 16, count at 28.
// Inner node: index = second child (the first child is the next node), count = BVH_INNER.
// Leaf: triangles index .. index + count of the reordered triangle list.
struct BvhNode {
    aabb_min: vec3<f32>,
    index: u32,
    aabb_max: vec3<f32>,
    count: u32,
}

struct BvhRay {
    origin: vec3<f32>,
    inv_dir: vec3<f32>,
    // The spatial widening, per axis in t.
    pad_t: vec3<f32>,
}

fn bvh_ray(origin: vec3<f32>, dir: vec3<f32>, scene_scale: f32) -> BvhRay {
    let tiny = abs(dir) < vec3<f32>(BVH_DIR_MIN);
    let signed_min = select(vec3<f32>(BVH_DIR_MIN), vec3<f32>(-BVH_DIR_MIN), dir < vec3<f32>(0.0));
    let d = select(dir, signed_min, tiny);
    let inv_dir = vec3<f32>(1.0) / d;
    let delta = BVH_PAD_REL * (max(max(abs(origin.x), abs(origin.y)), abs(origin.z)) + scene_scale);
    return BvhRay(origin, inv_dir, abs(inv_dir) * delta);
}

// Widened (t_near, t_far) of a node's box; empty when x > y.
fn bvh_interval(r: BvhRay, node: BvhNode) -> vec2<f32> {
    let t0 = (node.aabb_min - r.origin) * r.inv_dir;
    let t1 = (node.aabb_max - r.origin) * r.inv_dir;
    let near = min(t0, t1) - r.pad_t;
    let far = max(t0, t1) + r.pad_t;
    let tn = max(max(near.x, near.y), near.z);
    let tf = min(min(far.x, far.y), far.z);
    // Scaled rather than offset by |t| * gamma, so that an infinite t stays infinite.
    let tn_w = tn * select(1.0 + BVH_GAMMA3_2, 1.0 - BVH_GAMMA3_2, tn >= 0.0);
    let tf_w = tf * select(1.0 - BVH_GAMMA3_2, 1.0 + BVH_GAMMA3_2, tf >= 0.0);
    return vec2<f32>(tn_w, tf_w);
}

// Whether the interval can hold an accepted hit; both ends inclusive (ties at t_max).
fn bvh_overlaps(iv: vec2<f32>, t_min: f32, t_max: f32) -> bool {
    return iv.x <= iv.y && iv.y >= t_min && iv.x <= t_max;
}
