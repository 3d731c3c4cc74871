//! The count pass's structs (shaders/cast_count.wgsl), for the lab's accuracy and stability
//! suites: one dispatch's [`CountParams`] and one ray's [`CountOut`]. Checked against the WGSL
//! by tests/shaders.rs. Rays go in as [`super::RayDesc`] (the shader ignores the `w`s).

use bytemuck::{Pod, Zeroable};

/// One count dispatch's parameters: all rays × one triangle chunk. WGSL: `CountParams`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct CountParams {
    pub ray_count: u32,
    pub tri_first: u32,
    pub tri_count: u32,
    pub first_chunk: u32,
    pub t_min: f32,
    pub t_max: f32,
    pub _pad: [u32; 2],
}

/// One ray's result. WGSL: `CountOut`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct CountOut {
    /// Nearest hit (t_max on a miss).
    pub t: f32,
    pub u: f32,
    pub v: f32,
    /// Nearest triangle, `MISS_ID` on a miss.
    pub id: u32,
    /// Triangles reported hit with t_min < t < t_max.
    pub count: u32,
    /// Tests that reported a hit with a non-finite t, u or v.
    pub nonfinite: u32,
    pub _pad: [u32; 2],
}

pub(super) fn count_params_fields() -> Vec<(&'static str, usize)> {
    super::fields!(CountParams: ray_count, tri_first, tri_count, first_chunk, t_min, t_max)
}

pub(super) fn count_out_fields() -> Vec<(&'static str, usize)> {
    super::fields!(CountOut: t, u, v, id, count, nonfinite)
}
