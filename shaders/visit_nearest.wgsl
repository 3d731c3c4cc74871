// The nearest-hit visitor of the stackless walk (bvh_resume.wgsl's `visit` hook): reordered
// triangle k against the lane under the BVH's acceptance rule (`lane_test`), kept in `best`,
// which the walk's box test then bounds. Never ends a walk early. Composed into every
// nearest-hit continuation (the image's and the ray batches').

fn visit(l: ptr<function, Lane>, k: u32) -> bool {
    (*l).best = lane_test(*l, k, true);
    return false;
}
