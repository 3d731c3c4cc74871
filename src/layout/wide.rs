//! The 4-wide quantized BVH node as stored on the GPU (shaders/wide_bindings.wgsl): layout
//! only; what the fields mean and how they are made is [`crate::accel::wide`]. Checked against
//! naga's layout of the WGSL by tests/cpu/shaders.rs (the [`super::mirrors`] registry).

use std::mem::{offset_of, size_of};

use bytemuck::{Pod, Zeroable};

/// One 4-wide node: 64 bytes, four `vec4<u32>` (one 16-word fetch tests four boxes). WGSL:
/// `WideNode`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct WideNode {
    /// The quantization grid's origin (f32 bits, per axis).
    pub origin: [u32; 3],
    /// Bits 0..24: the per-axis biased power-of-two exponents of the grid step (8 bits each,
    /// an f32's exponent field); bits 24..32: the number of non-empty children.
    pub exps: u32,
    /// Per axis, child j's lower plane in grid steps, in byte j.
    pub lo: [u32; 3],
    /// Child j's upper plane on x, in byte j.
    pub hi_x: u32,
    /// Child j's upper planes on y and z, in byte j.
    pub hi_yz: [u32; 2],
    /// Byte j: child j's leaf triangle count, or `WIDE_INNER`, or `WIDE_EMPTY`.
    pub kinds: u32,
    pub _pad: u32,
    /// Child j: an inner child's wide node index, a leaf's first (reordered) triangle.
    pub child: [u32; 4],
}

const _: () = {
    assert!(size_of::<WideNode>() == 64);
    assert!(offset_of!(WideNode, exps) == 12);
    assert!(offset_of!(WideNode, lo) == 16);
    assert!(offset_of!(WideNode, hi_x) == 28);
    assert!(offset_of!(WideNode, hi_yz) == 32);
    assert!(offset_of!(WideNode, kinds) == 40);
    assert!(offset_of!(WideNode, child) == 48);
};

pub(super) fn wide_node_fields() -> Vec<(&'static str, usize)> {
    super::fields!(WideNode: origin, exps, lo, hi_x, hi_yz, kinds, child)
}
