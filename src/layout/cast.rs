//! The image pass's structs (shaders/common.wgsl): one dispatch's [`CastParams`] and a pixel's
//! carried [`Hit`]. Checked against the WGSL by tests/shaders.rs.

use bytemuck::{Pod, Zeroable};

/// One dispatch's parameters (a pixel tile and a triangle chunk). WGSL: `CastParams`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct CastParams {
    pub o0: [f32; 4],
    pub o_dx: [f32; 4],
    pub o_dy: [f32; 4],
    pub d0: [f32; 4],
    pub d_dx: [f32; 4],
    pub d_dy: [f32; 4],
    pub forward: [f32; 4],
    pub image_size: [u32; 2],
    pub tile_origin: [u32; 2],
    pub tile_size: [u32; 2],
    pub tri_first: u32,
    pub tri_count: u32,
    pub t_min: f32,
    pub t_max: f32,
    pub first_chunk: u32,
    pub depth_kind: u32,
    pub shared_origin: u32,
    /// 1 when the resolve writes the caller's instance target.
    pub instance_target: u32,
    pub _pad: [u32; 2],
}

/// The nearest accepted intersection: distance `t` along the ray, barycentrics `(u, v)` and the
/// triangle id. WGSL: `Hit` (a pixel's nearest hit so far, carried between chunks). On the CPU
/// it is also [`crate::accel::Hit`], where `id` is the **original** triangle id (an index into
/// [`Geometry::triangles`](crate::Geometry::triangles), not into a BVH's reordered list).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct Hit {
    pub t: f32,
    pub u: f32,
    pub v: f32,
    pub id: u32,
}

pub(super) fn cast_params_fields() -> Vec<(&'static str, usize)> {
    super::fields!(CastParams: o0, o_dx, o_dy, d0, d_dx, d_dy, forward, image_size,
        tile_origin, tile_size, tri_first, tri_count, t_min, t_max, first_chunk, depth_kind,
        shared_origin, instance_target)
}

pub(super) fn hit_fields() -> Vec<(&'static str, usize)> {
    super::fields!(Hit: t, u, v, id)
}
