//! The GPU toolkit every pass is built from: parameter slots ([`params`]), buffer growth
//! ([`buffers`]), readback ([`readback`]), bind-group layouts and entries from the one binding
//! map ([`bind`]), and trusted pipeline creation and error scopes ([`pipeline`]).
//!
//! The passes ([`crate::gpu::pass`], [`crate::gpu::rays`], the lab's count pass) only decide
//! *what* to dispatch (with [`crate::gpu::plan`]); how buffers, bindings and pipelines are
//! made is written once, here.

pub mod bind;
pub mod buffers;
pub mod params;
pub mod pipeline;
pub mod readback;

pub use bind::{bvh_layout_entries, entry, pass_layout_entries, resolve_layout_entries, Output};
pub use buffers::{create, grow, grown_size, upload_bytes, Scratch};
pub use params::{ParamSlots, PARAM_STRIDE};
pub use pipeline::{compute_pipeline, compute_pipeline_with, scoped, wait};
pub use readback::{copy_rows, padded_row_bytes, read_buffer, read_pod, read_rows};
