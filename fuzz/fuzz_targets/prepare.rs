//! bytes → scene → `Scene::geometry()` → `gpu::scene::pack` (the CPU side of a GPU upload:
//! validation and buffer packing), with no device. Also checks the invariants the shaders rely
//! on: every packed index is below the vertex count and every position is finite.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use tuvcast::{Limits, LoadOptions};

fuzz_target!(|data: &[u8]| {
    let opts = LoadOptions::default().with_scene(None).with_limits(Limits::untrusted());
    let Ok(scene) = tuvcast::load_slice(data, None, Path::new("fuzz.gltf"), &opts) else {
        return;
    };
    let _ = scene.bounds();
    for id in [0, scene.triangle_count() as u32, u32::MAX] {
        let _ = scene.triangle_source(id);
    }
    let geometry = scene.geometry();
    assert_eq!(geometry.triangle_count(), scene.triangle_count());
    let limits = wgpu::Limits::default();
    if let Ok(packed) = tuvcast::gpu::scene::pack(&geometry, &limits) {
        let n = packed.positions.len() as u32;
        assert!(packed
            .triangles
            .iter()
            .all(|t| t[0] < n && t[1] < n && t[2] < n));
        assert!(packed
            .positions
            .iter()
            .all(|p| p.iter().all(|c| c.is_finite())));
        assert!(packed.vertex_buffer_bytes() <= limits.max_storage_buffer_binding_size);
    }
});
