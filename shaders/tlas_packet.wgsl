// The two-level walk's instance hooks (tlas_walk.wgsl) for cast_bvh_packet.wgsl's block: all
// its rays move into the instance together, and the block's slab bounds with them (the world
// ones are kept). Each counts its loop in the packet's budget (cast_bvh_packet.wgsl's header):
// a spent packet does not enter, so its rays stay in world space and the walk, whose root
// test then fails, only pops; it leaves at most once more, the instance it was in.

fn packet_enter_instance(p: ptr<function, Packet>, slot: u32) {
    // The test that follows is of the instance's root, entered next where taken.
    (*p).single = true;
    let count = (*p).count;
    // The walk's iteration, one per ray here and one per ray in `packet_frustum`.
    if (!packet_spend(p, 1u + 2u * count)) {
        return;
    }
    (*p).work = (*p).work + 1u + 2u * count;
    for (var j = 0u; j < count; j = j + 1u) {
        packet_lanes[j] = entered(packet_lanes[j], packet_worlds[j], slot);
    }
    (*p).frustum = packet_frustum(p);
}

fn packet_leave_instance(p: ptr<function, Packet>) {
    let count = (*p).count;
    if (packet_spend(p, count)) {
        (*p).work = (*p).work + count;
    }
    for (var j = 0u; j < count; j = j + 1u) {
        packet_lanes[j] = left(packet_lanes[j], packet_worlds[j]);
    }
    (*p).frustum = (*p).world_frustum;
}
