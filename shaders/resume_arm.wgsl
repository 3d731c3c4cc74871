// Entry point: arms (or disarms) the next continuation dispatch of a BVH view or ray batch
// (src/gpu/plan.rs, "the budget"). One invocation, run between the dispatches: the indirect
// arguments get the continuation's full grid if the dispatch before left any ray unfinished,
// else zero workgroups, and the flag is cleared for the next one. A separate dispatch because
// one dispatch may not both write the arguments (storage) and read them (indirect), and the
// flag cannot be cleared by the dispatch that sets it (no barrier between workgroups).
// Composed after resume_state.wgsl.

@group(0) @binding(0) var<storage, read_write> resume: Resume;
@group(0) @binding(1) var<storage, read_write> resume_args: array<u32, 3>;

@compute @workgroup_size(1, 1, 1)
fn arm_resume() {
    let armed = atomicExchange(&resume.head.pending, 0u) != 0u;
    resume_args[0] = select(0u, resume.head.groups_x, armed);
    resume_args[1] = select(0u, resume.head.groups_y, armed);
    resume_args[2] = select(0u, resume.head.groups_z, armed);
}
