// Entry point `cast_points`: the point query over the plain triangle list (Accel::None),
// brute force over one chunk of triangles per dispatch (the host plans chunks of at most
// `max_chunk` triangles: Mesa 22.3's loop limit), the best candidate carried between chunks
// in the output (point_common.wgsl). Composed after scene_bindings.wgsl, point_closest.wgsl
// and point_common.wgsl. In the list, the slot of a triangle is its id.

fn list_tri(i: u32) -> PointTri {
    let t = triangles[i];
    return PointTri(positions[t.x].xyz, positions[t.y].xyz, positions[t.z].xyz);
}

@compute @workgroup_size(64, 1, 1)
fn cast_points(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= pparams.point_count) {
        return;
    }
    let i = pparams.point_first + gid.x;
    let p = point_at(i);
    if (point_bad(p)) {
        point_invalid(i);
        return;
    }
    var b = no_best();
    if (pparams.first_chunk == 0u) {
        b = point_carried(i);
    }
    let end = pparams.tri_first + pparams.tri_count;
    for (var k = pparams.tri_first; k < end; k = k + 1u) {
        b = best_after(b, p, list_tri(k), k, k, 0u);
    }
    if (pparams.last_chunk == 0u) {
        point_carry(i, b);
    } else if (b.id == MISS_ID) {
        point_finish(i, p, b, PointTri(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0)));
    } else {
        point_finish(i, p, b, list_tri(b.slot));
    }
}
