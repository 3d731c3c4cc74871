//! One instance of a two-level scene as the traversal reads it (shaders/tlas_bindings.wgsl,
//! binding 15): how to move a world ray into the instance's object space, where its mesh's
//! BVH starts, and its ids. Checked against the WGSL by tests/cpu/shaders.rs.

use bytemuck::{Pod, Zeroable};

/// WGSL: `TlInstance`, 64 bytes, one per top-level leaf, in the top level's leaf order.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuInstance {
    /// Object-from-world as three rows: object.x = row0 · (world, 1), and so on; the linear
    /// part's rows also carry a world-space normal (n_world = Σ n_i · row_i.xyz).
    pub row0: [f32; 4],
    pub row1: [f32; 4],
    pub row2: [f32; 4],
    /// The node index of the root of the instance's mesh BVH in the combined node array.
    pub root: u32,
    /// The flattened scene's triangle id of the instance's first triangle: ids stay the
    /// flattened ones in two levels.
    pub first_id: u32,
    /// Bit 0: the transform mirrors (negative determinant; culling methods flip their test).
    pub flags: u32,
    /// The mesh's largest object-space coordinate magnitude: the slab test's widening there.
    pub scale: f32,
}

const _: () = assert!(std::mem::size_of::<GpuInstance>() == 64);

/// `flags` bit of a mirrored instance (the triangles' own flag bit, `triangles[k].w`).
pub const INSTANCE_MIRRORED: u32 = 1;

pub(super) fn gpu_instance_fields() -> Vec<(&'static str, usize)> {
    super::fields!(GpuInstance: row0, row1, row2, root, first_id, flags, scale)
}
