//! The intersection methods: their names and device needs ([`Method`]) and their per-triangle
//! precomputation ([`precompute`]). Their WGSL lives in `shaders/`, composed by
//! [`crate::shaders`]; their CPU mirrors are lab code (`tuvcast::lab::mirror`, feature `lab`).

pub mod method;
pub mod precompute;

pub use method::Method;
