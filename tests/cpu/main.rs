//! The integration tests that need no GPU adapter, in one binary (one link of wgpu instead of
//! one per file): the glTF loader on the project's assets, Debian's assimp models, the glTF
//! conformance suites, EXT_mesh_gpu_instancing, unread parts and hostile input; fuzz
//! regressions, the CPU BVH, naga checks of the composed WGSL, bad numeric camera input, and
//! the self-test of the golden harness.
//!
//! `golden_harness` sets `TUVCAST_GOLDEN_DIR`, `TUVCAST_GOLDEN_FAILURES` and `TUVCAST_BLESS`
//! for the process; it is here, and not with the golden renders in `tests/gpu`, because no other
//! test in this binary reads those variables.

#[path = "../common/mod.rs"]
mod common;

mod alloc_peak;
mod assimp_models;
mod bad_numeric;
mod bvh;
mod bvh_validate;
mod bvh_wgsl;
mod camera_checked;
mod conformance;
mod error_report;
mod fuzz_regressions;
mod golden_harness;
mod hostile_input;
mod instanced_scenes;
mod instancing;
mod loader_assets;
mod shaders;
mod source_rules;
mod unread_parts;
