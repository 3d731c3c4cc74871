//! The BVH's GPU structs (src/accel/bvh.wgsl, shaders/bvh_bindings.wgsl): a flat
//! [`BvhNode`] (layout and meaning: [`crate::accel::bvh`]) and the traversal's [`BvhParams`].
//! Checked against the WGSL by tests/shaders.rs (and, with the constants, tests/bvh_wgsl.rs).

use std::mem::{offset_of, size_of};

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

/// The BVH uniform of the traversal. WGSL: `BvhParams`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct BvhParams {
    pub scene_scale: f32,
    pub node_count: u32,
    /// Elements per binding of the split arrays (see `gpu::scene`).
    pub node_split: u32,
    pub tri_split: u32,
    pub vert_split: u32,
    /// Two levels: nodes `0..tlas_nodes` are the top level's (0 over one BVH).
    pub tlas_nodes: u32,
    /// Two levels: the instances the top level holds.
    pub instance_count: u32,
    /// Wide nodes (`BvhKernel::Wide`); 0 where there are none (the wide kernel then leaves
    /// every ray to the continuation).
    pub wide_count: u32,
    /// Wide nodes per binding (split over two, like the nodes over three).
    pub wide_split: u32,
    pub _pad0: u32,
    pub _pad1: u32,
    pub _pad2: u32,
}

/// One BVH node, exactly as stored in the GPU buffer (layout and meaning: [`crate::accel::bvh`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct BvhNode {
    pub aabb_min: [f32; 3],
    /// Inner: the second child's node index. Leaf: the first triangle in the reordered list.
    pub index: u32,
    pub aabb_max: [f32; 3],
    /// Leaf: the triangle count. Inner: [`BvhNode::INNER`].
    pub count: u32,
}

const _: () = {
    assert!(size_of::<BvhNode>() == 32);
    assert!(offset_of!(BvhNode, aabb_min) == 0);
    assert!(offset_of!(BvhNode, index) == 12);
    assert!(offset_of!(BvhNode, aabb_max) == 16);
    assert!(offset_of!(BvhNode, count) == 28);
};

impl BvhNode {
    /// The `count` of an inner node.
    pub const INNER: u32 = u32::MAX;

    pub fn leaf(min: Vec3, max: Vec3, first: u32, count: u32) -> Self {
        BvhNode {
            aabb_min: min.to_array(),
            index: first,
            aabb_max: max.to_array(),
            count,
        }
    }
    pub fn inner(min: Vec3, max: Vec3, second_child: u32) -> Self {
        BvhNode {
            aabb_min: min.to_array(),
            index: second_child,
            aabb_max: max.to_array(),
            count: Self::INNER,
        }
    }
    pub fn is_leaf(&self) -> bool {
        self.count != Self::INNER
    }
    pub fn min(&self) -> Vec3 {
        Vec3::from(self.aabb_min)
    }
    pub fn max(&self) -> Vec3 {
        Vec3::from(self.aabb_max)
    }
}

pub(super) fn bvh_params_fields() -> Vec<(&'static str, usize)> {
    super::fields!(BvhParams: scene_scale, node_count, node_split, tri_split, vert_split, tlas_nodes, instance_count, wide_count, wide_split)
}

pub(super) fn bvh_node_fields() -> Vec<(&'static str, usize)> {
    super::fields!(BvhNode: aabb_min, index, aabb_max, count)
}
