//! The all-hits queries' structs (shaders/hits_common.wgsl, hits_fill.wgsl): one ray's state
//! between dispatches [`HitsCarry`] and one entry of a hit list [`ListHit`] (their dispatch
//! parameters are the ray batches' [`super::RayParams`]). Checked against the WGSL by tests/cpu/shaders.rs.

use bytemuck::{Pod, Zeroable};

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

pub(super) fn hits_carry_fields() -> Vec<(&'static str, usize)> {
    super::fields!(HitsCarry: n, flags)
}

pub(super) fn list_hit_fields() -> Vec<(&'static str, usize)> {
    super::fields!(ListHit: t, u, v, id, instance)
}

/// One round of the list sort. WGSL: `SortParams`, 16 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct SortParams {
    /// Hits in the list.
    pub hits: u32,
    /// Rays (segments).
    pub rays: u32,
    /// Which pairs the round compares (0 or 1).
    pub parity: u32,
    pub _pad: u32,
}

pub(super) fn sort_params_fields() -> Vec<(&'static str, usize)> {
    super::fields!(SortParams: hits, rays, parity)
}
