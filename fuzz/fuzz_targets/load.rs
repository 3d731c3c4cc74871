//! bytes → `tuvcast::load_slice` (GLB or glTF JSON with data URIs; no base folder, so external
//! URIs are refused). Any `Err` is fine; a panic, hang or OOM is a finding.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use tuvcast::{Limits, LoadOptions};

/// `Limits::untrusted()`, tighter than the defaults, so that a file the loader rightly
/// accepts (up to its limits) stays inside libFuzzer's -rss_limit_mb; the checks are the same
/// code.
fn opts() -> LoadOptions {
    LoadOptions::default().with_scene(None).with_limits(Limits::untrusted())
}

fuzz_target!(|data: &[u8]| {
    let _ = tuvcast::load_slice(data, None, Path::new("fuzz.gltf"), &opts());
});
