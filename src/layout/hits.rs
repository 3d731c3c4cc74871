//! The all-hits queries' structs (shaders/hits_common.wgsl, hits_fill.wgsl): one dispatch's
//! [`HitsParams`], one ray's state between dispatches [`HitsCarry`], and one entry of a hit
//! list [`ListHit`]. Checked against the WGSL by tests/cpu/shaders.rs.

use bytemuck::{Pod, Zeroable};

/// One query dispatch's parameters. WGSL: `HitsParams`, 32 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct HitsParams {
    /// The list's block of rays (0 and the batch over a BVH).
    pub ray_first: u32,
    pub ray_count: u32,
    /// The list's chunk of triangles.
    pub tri_first: u32,
    pub tri_count: u32,
    /// 1 on a ray's first dispatch (no hits yet; over a BVH, start at the root).
    pub first_chunk: u32,
    /// 1 on the list's last chunk (write the output).
    pub last_chunk: u32,
    /// A BVH dispatch's grid width in workgroups.
    pub groups_x: u32,
    pub _pad: u32,
}

/// One ray's query state between dispatches. WGSL: `HitsCarry`, 8 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct HitsCarry {
    /// Hits so far (any: 0 or 1; count: the count; fill: the cursor).
    pub n: u32,
    /// Bit 0: the ray was invalid; bit 1: the walk was ended by its visitor.
    pub flags: u32,
}

/// One hit of a list (count-then-fill). WGSL: `ListHit`, 20 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ListHit {
    /// In units of the ray's given direction.
    pub t: f32,
    pub u: f32,
    pub v: f32,
    /// The original (flattened) triangle id.
    pub id: u32,
    /// Its instance id (the scene's instance table).
    pub instance: u32,
}

/// Bytes per [`HitsCarry`].
pub const CARRY_BYTES: u64 = std::mem::size_of::<HitsCarry>() as u64;
/// Bytes per [`ListHit`].
pub const LIST_HIT_BYTES: u64 = std::mem::size_of::<ListHit>() as u64;

pub(super) fn hits_params_fields() -> Vec<(&'static str, usize)> {
    super::fields!(HitsParams: ray_first, ray_count, tri_first, tri_count, first_chunk, last_chunk, groups_x)
}

pub(super) fn hits_carry_fields() -> Vec<(&'static str, usize)> {
    super::fields!(HitsCarry: n, flags)
}

pub(super) fn list_hit_fields() -> Vec<(&'static str, usize)> {
    super::fields!(ListHit: t, u, v, id, instance)
}
