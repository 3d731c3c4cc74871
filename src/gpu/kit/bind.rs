//! Bind-group layouts and entries from the one binding map every pass shares (group 0):
//!
//! | binding | what                                                       | access     |
//! |--------:|------------------------------------------------------------|------------|
//! | 0       | the pass's parameters (dynamic offset, 256-byte slots)     | uniform    |
//! | 1       | positions, `vec4<f32>`                                     | read       |
//! | 2       | triangles, `vec4<u32>`                                     | read       |
//! | 3       | the pass's output (hits / out_hits / counts)               | read_write |
//! | 4       | `tri_data`, the method's per-triangle `vec4<f32>`s         | read       |
//! | 5       | the input rays (ray batches, the count pass)               | read       |
//! | 6..=12  | the BVH: 6 `BvhParams`, 7 `tri_ids`, 8–10 nodes, 11 triangles1, 12 positions1 | uniform / read |
//! | 13      | the BVH's escape indices                                   | read       |
//! | 14      | the pass's resume state (src/gpu/plan.rs, the budget)      | read_write |
//! | 15      | a two-level scene's instances (a dummy over one BVH)       | read       |
//! | 16..=19 | the BVH's inline vertices past the second binding          | read       |
//! | 20, 21  | the BVH's 4-wide quantized nodes (read by the wide kernel) | read       |
//!
//! The resolve pass has its own small map: 0 params, 1 hits (read), 2/3/4 the depth, bary and
//! ids storage textures, 5 the scene's instance table, 6 the instance texture.

use crate::layout::BvhParams;

// The numbers come from the shaders' side, where a test checks every composed module against
// them: the host binds what the WGSL declares, by construction.
pub use crate::shaders::binding_map::{
    BVH_FIRST, BVH_LAST, ESCAPES, INSTANCES, MORE_POSITIONS, OUTPUT, PARAMS, POSITIONS, RAYS,
    RESUME, TRIANGLES, TRI_DATA, WIDE_NODES,
};

/// What a pass binds beyond the scene (bindings 1, 2, 4 and, for a BVH, 6..=12).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    /// Output at 3 only (the image pass's carried hits).
    Hits,
    /// Output at 3 and input rays at 5 (ray batches, the count pass).
    HitsAndRays,
}

/// A dynamic-offset uniform at binding 0 holding a `params_size`-byte struct.
pub fn params_entry(params_size: u64) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding: PARAMS,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: true,
            min_binding_size: wgpu::BufferSize::new(params_size),
        },
        count: None,
    }
}

/// A storage buffer at `binding`.
pub fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A write-only 2-D storage texture at `binding`.
pub fn texture_entry(binding: u32, format: wgpu::TextureFormat) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::StorageTexture {
            access: wgpu::StorageTextureAccess::WriteOnly,
            format,
            view_dimension: wgpu::TextureViewDimension::D2,
        },
        count: None,
    }
}

/// Layout entries 6..=21: the `BvhParams` uniform, then read-only storage (id map, three node
/// bindings, the second triangle and position bindings, the escape indices), the resume
/// state (read_write), the instances, the inline vertices' further bindings and the wide nodes.
pub fn bvh_layout_entries() -> Vec<wgpu::BindGroupLayoutEntry> {
    let mut v = vec![wgpu::BindGroupLayoutEntry {
        binding: BVH_FIRST,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<BvhParams>() as u64),
        },
        count: None,
    }];
    v.extend((BVH_FIRST + 1..=BVH_LAST).map(|b| storage_entry(b, true)));
    v.push(storage_entry(ESCAPES, true));
    v.push(storage_entry(RESUME, false));
    v.push(storage_entry(INSTANCES, true));
    v.extend(MORE_POSITIONS.map(|b| storage_entry(b, true)));
    v.extend(WIDE_NODES.map(|b| storage_entry(b, true)));
    v
}

/// The layout of a pass over a scene: params (`params_size` bytes) at 0, the scene at 1, 2
/// and 4, the output at 3, the rays at 5 where `output` has them, the BVH at 6..=14 where
/// `bvh`.
pub fn pass_layout_entries(
    params_size: u64,
    output: Output,
    bvh: bool,
) -> Vec<wgpu::BindGroupLayoutEntry> {
    let mut v = vec![
        params_entry(params_size),
        storage_entry(POSITIONS, true),
        storage_entry(TRIANGLES, true),
        storage_entry(OUTPUT, false),
        storage_entry(TRI_DATA, true),
    ];
    if output == Output::HitsAndRays {
        v.push(storage_entry(RAYS, true));
    }
    if bvh {
        v.extend(bvh_layout_entries());
    }
    v
}

/// The resolve pass's layout: params at 0, hits at 1, the three targets at 2, 3, 4, the
/// scene's instance table at 5 and the instance target (`instance`) at 6.
pub fn resolve_layout_entries(
    params_size: u64,
    formats: [wgpu::TextureFormat; 3],
    instance: wgpu::TextureFormat,
) -> Vec<wgpu::BindGroupLayoutEntry> {
    let mut v = vec![params_entry(params_size), storage_entry(1, true)];
    v.extend((2..).zip(formats).map(|(b, f)| texture_entry(b, f)));
    v.push(storage_entry(5, true));
    v.push(texture_entry(6, instance));
    v
}

/// A bind-group entry.
pub fn entry(binding: u32, resource: wgpu::BindingResource<'_>) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry { binding, resource }
}

/// A binding of the first `bytes` of `buffer`.
pub fn prefix(buffer: &wgpu::Buffer, bytes: u64) -> wgpu::BindingResource<'_> {
    wgpu::BindingResource::Buffer(wgpu::BufferBinding {
        buffer,
        offset: 0,
        size: wgpu::BufferSize::new(bytes),
    })
}
