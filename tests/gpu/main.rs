//! Every integration test that drives the library on a GPU adapter (lavapipe in CI), in one
//! binary (one link of wgpu instead of one per file). Each test fails, never skips, where no
//! adapter exists. `scripts/test.sh` re-runs the whole binary on Debian's stock Mesa 22.3.

#[path = "../common/mod.rs"]
mod common;

mod bvh_budget;
mod bvh_gpu;
mod bvh_large;
mod bvh_wgsl_gpu;
mod candidates;
mod embed;
mod golden_render;
mod gpu_faults;
mod gpu_reference;
mod hits;
mod hits_embed;
mod methods;
mod occupancy;
mod packet_frustum;
mod points;
mod rays;
mod rays_sort;
mod real_accuracy;
mod safety;
mod scale_sweep;
mod stability;
mod two_level;
mod two_level_api;
mod two_level_big;
mod views;
