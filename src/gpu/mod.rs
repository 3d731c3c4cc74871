//! Everything that touches wgpu. Functions take `&Device, &Queue` from the caller; only
//! [`context::GpuContext`] (used by the CLI, the [`renderer::Renderer`] and tests) creates them.
//!
//! The passes ([`pass`]: images, [`rays`]: ray batches) are built from one toolkit ([`kit`])
//! and plan their dispatches with one pure planner ([`plan`], with the BVH's step
//! [`budget`]); [`scene`] holds the uploaded geometry and its acceleration.

pub mod budget;
pub mod context;
pub mod kit;
pub mod pass;
pub mod plan;
pub mod points;
pub mod rays;
pub mod renderer;
pub mod scene;
