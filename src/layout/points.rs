//! The point query's host mirrors (shaders/point_common.wgsl): its per-dispatch parameters,
//! its 16-byte input points and 48-byte outputs, and a two-level instance's world transform.
//! Checked against naga's layout of the WGSL by tests/cpu/shaders.rs.

use bytemuck::{Pod, Zeroable};

/// WGSL: `PointParams`, 48 bytes, one parameter slot per dispatch.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct PointParams {
    pub point_first: u32,
    pub point_count: u32,
    pub tri_first: u32,
    pub tri_count: u32,
    /// 1 on the first triangle chunk (start from nothing rather than the carry).
    pub first_chunk: u32,
    /// 1 on the last triangle chunk (write the final values).
    pub last_chunk: u32,
    /// 1 when pseudo-normals are bound (signed distances written, else NaN).
    pub has_sign: u32,
    /// 1 over a two-level scene.
    pub two_level: u32,
    /// The power of two that squared distances are taken at (near 1 / `coord_scale`).
    pub inv_scale: f32,
    /// The scene's largest world coordinate magnitude.
    pub coord_scale: f32,
    pub _pad: [u32; 2],
}

/// WGSL: `PointIn`, 16 bytes: x, y, z and an unused w (a `vec4<f32>` buffer serves).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct PointIn {
    pub p: [f32; 4],
}

impl PointIn {
    pub fn new(p: [f32; 3]) -> PointIn {
        PointIn {
            p: [p[0], p[1], p[2], 0.0],
        }
    }
}

/// WGSL: `PointOut`, 48 bytes per point (docs/query.md, "Layouts").
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct PointOut {
    /// The closest point on the surface, world space (NaN without a triangle).
    pub point: [f32; 3],
    /// The unsigned distance (+inf for an empty scene, NaN for a non-finite point).
    pub dist: f32,
    /// The closest triangle's unit geometric normal normalize(cross(B − A, C − A)).
    pub normal: [f32; 3],
    /// The signed distance (negative inside) by the closest feature's pseudo-normal; NaN
    /// where the query was made without pseudo-normals.
    pub signed_dist: f32,
    /// Barycentrics of the closest point: weight of B, weight of C.
    pub u: f32,
    pub v: f32,
    /// The closest triangle's original id; `u32::MAX` where none.
    pub id: u32,
    /// Its instance id; `u32::MAX` where none.
    pub inst: u32,
}

/// WGSL: `PointInstance`, 64 bytes per two-level instance slot: world-from-object rows and a
/// lower bound on the linear part's smallest singular value (in `sigma[0]`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct PointInstance {
    pub row0: [f32; 4],
    pub row1: [f32; 4],
    pub row2: [f32; 4],
    pub sigma: [f32; 4],
}

/// Bytes of one input point and of one output record.
pub const POINT_IN_BYTES: u64 = std::mem::size_of::<PointIn>() as u64;
pub const POINT_OUT_BYTES: u64 = std::mem::size_of::<PointOut>() as u64;

const _: () = assert!(POINT_IN_BYTES == 16 && POINT_OUT_BYTES == 48);
const _: () = assert!(std::mem::size_of::<PointParams>() == 48);
const _: () = assert!(std::mem::size_of::<PointInstance>() == 64);

pub(super) fn point_params_fields() -> Vec<(&'static str, usize)> {
    super::fields!(PointParams: point_first, point_count, tri_first, tri_count, first_chunk,
        last_chunk, has_sign, two_level, inv_scale, coord_scale)
}

pub(super) fn point_in_fields() -> Vec<(&'static str, usize)> {
    super::fields!(PointIn: p)
}

pub(super) fn point_out_fields() -> Vec<(&'static str, usize)> {
    super::fields!(PointOut: point, dist, normal, signed_dist, u, v, id, inst)
}

pub(super) fn point_instance_fields() -> Vec<(&'static str, usize)> {
    super::fields!(PointInstance: row0, row1, row2, sigma)
}
