// The two-level walk's instance hooks (tlas_walk.wgsl) for trace_bvh.wgsl's one-ray packet.

fn packet_enter_instance(p: ptr<function, Packet>, slot: u32) {
    (*p).world = world_ray((*p).lane);
    (*p).lane = entered((*p).lane, (*p).world, slot);
}

fn packet_leave_instance(p: ptr<function, Packet>) {
    (*p).lane = left((*p).lane, (*p).world);
}
