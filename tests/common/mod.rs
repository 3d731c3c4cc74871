//! Helpers shared by the integration tests. Each test crate uses a different subset, so unused
//! items are expected.
#![allow(dead_code)]

pub mod cli;
pub mod errors;
pub mod gltf_count;
pub mod golden;
pub mod gpu;
pub mod hostile;
