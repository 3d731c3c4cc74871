// The two-level walk's instance hooks (tlas_walk.wgsl) for cast_bvh_quad.wgsl's 2x2 packet:
// all four rays move into the instance together (a lane outside the image too; it never
// steers the walk, `live`).

fn packet_enter_instance(p: ptr<function, Packet>, slot: u32) {
    for (var j = 0u; j < QUAD; j = j + 1u) {
        (*p).worlds[j] = world_ray((*p).lanes[j]);
        (*p).lanes[j] = entered((*p).lanes[j], (*p).worlds[j], slot);
    }
}

fn packet_leave_instance(p: ptr<function, Packet>) {
    for (var j = 0u; j < QUAD; j = j + 1u) {
        (*p).lanes[j] = left((*p).lanes[j], (*p).worlds[j]);
    }
}
