//! bytes → `tuvcast::load_slice` (GLB or glTF JSON with data URIs; no base folder, so external
//! URIs are refused). Any `Err` is fine; a panic, hang or OOM is a finding.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use tuvcast::{Limits, LoadOptions};

/// Tighter than the defaults so that a file the loader rightly accepts (up to its limits)
/// stays inside libFuzzer's -rss_limit_mb; the checks are the same code.
fn opts() -> LoadOptions {
    LoadOptions::default().with_scene(None).with_limits(
        Limits::default()
            .with_max_file_bytes(1 << 20)
            .with_max_buffer_bytes(16 << 20)
            .with_max_triangles(1 << 20)
            .with_max_vertices(3 << 20)
            .with_max_nodes(1 << 14)
            .with_max_depth(256)
            .with_max_json_tokens(1 << 20),
    )
}

fuzz_target!(|data: &[u8]| {
    let _ = tuvcast::load_slice(data, None, Path::new("fuzz.gltf"), &opts());
});
