//! Host mirrors of the WGSL structs that cross the CPU/GPU boundary.
//!
//! KEEP IN SYNC with shaders/common.wgsl (`CastParams`, `Hit`). `tests/shaders.rs` checks each
//! struct's size and field offsets against naga's layout of the WGSL.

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
    pub _pad: [u32; 3],
}

/// A pixel's nearest hit so far. WGSL: `Hit`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct Hit {
    pub t: f32,
    pub u: f32,
    pub v: f32,
    pub id: u32,
}

/// (name, offset) of each field, in declaration order, for the layout test.
pub fn cast_params_fields() -> Vec<(&'static str, usize)> {
    use std::mem::offset_of;
    vec![
        ("o0", offset_of!(CastParams, o0)),
        ("o_dx", offset_of!(CastParams, o_dx)),
        ("o_dy", offset_of!(CastParams, o_dy)),
        ("d0", offset_of!(CastParams, d0)),
        ("d_dx", offset_of!(CastParams, d_dx)),
        ("d_dy", offset_of!(CastParams, d_dy)),
        ("forward", offset_of!(CastParams, forward)),
        ("image_size", offset_of!(CastParams, image_size)),
        ("tile_origin", offset_of!(CastParams, tile_origin)),
        ("tile_size", offset_of!(CastParams, tile_size)),
        ("tri_first", offset_of!(CastParams, tri_first)),
        ("tri_count", offset_of!(CastParams, tri_count)),
        ("t_min", offset_of!(CastParams, t_min)),
        ("t_max", offset_of!(CastParams, t_max)),
        ("first_chunk", offset_of!(CastParams, first_chunk)),
        ("depth_kind", offset_of!(CastParams, depth_kind)),
        ("shared_origin", offset_of!(CastParams, shared_origin)),
    ]
}

/// (name, offset) of each field of [`Hit`].
pub fn hit_fields() -> Vec<(&'static str, usize)> {
    use std::mem::offset_of;
    vec![
        ("t", offset_of!(Hit, t)),
        ("u", offset_of!(Hit, u)),
        ("v", offset_of!(Hit, v)),
        ("id", offset_of!(Hit, id)),
    ]
}
