// The resume state of a BVH view or ray batch (src/gpu/plan.rs, "the budget"): a header and
// one u32 per ray, in one storage buffer. Composed into every BVH module (binding 14 of
// bvh_bindings.wgsl) and into resume_arm.wgsl, which arms the next continuation dispatch.
//
// KEEP IN SYNC with src/layout/resume.rs (checked by tests/cpu/shaders.rs): `ResumeHead`.

// `next[i]` of a ray whose walk is over.
const BVH_DONE: u32 = 0xffffffffu;

struct ResumeHead {
    // Set (to 1) by any ray that is left unfinished by a dispatch; read and cleared by the
    // arm dispatch that follows it.
    pending: atomic<u32>,
    // The continuation's workgroups, stored into the indirect arguments when it is needed.
    groups_x: u32,
    groups_y: u32,
    groups_z: u32,
    // Steps each invocation of a first pass may take (bvh_walk.wgsl), and each ray of a
    // continuation dispatch (bvh_resume.wgsl).
    walk_budget: u32,
    resume_budget: u32,
    // Rays of the view or batch: in two levels, `next[rays + i]` holds ray i's top-level leaf
    // while its continuation is inside an instance (tlas_resume.wgsl).
    rays: u32,
    _pad0: u32,
}

struct Resume {
    head: ResumeHead,
    // Per ray (pixel y * width + x, or ray index): the node its continuation starts at, or
    // BVH_DONE. Written by the first pass for every ray it covers. In two levels, a second
    // `rays` words follow (see `rays`).
    next: array<u32>,
}
