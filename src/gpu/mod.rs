//! Everything that touches wgpu. Functions take `&Device, &Queue` from the caller; only
//! [`context::GpuContext`] (used by the CLI, the [`renderer::Renderer`] and tests) creates them.

pub mod bvh_scene;
pub mod context;
pub mod count;
pub mod pass;
pub mod rays;
pub mod renderer;
pub mod scene;
