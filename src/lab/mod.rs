//! The lab (feature `lab`, which the CLI turns on): what measures tuvcast rather than what an
//! embedder runs. The CPU mirrors of the WGSL methods ([`mirror`]), the f64 reference
//! ([`mod@reference`]), the exact reference and accuracy metrics with the GPU FMA probe
//! ([`accuracy`]), the stability suite ([`stability`]), the count pass ([`count`]) and the default method's
//! losing candidates ([`candidates`]); procedural instanced scenes ([`instanced`]) and the GLB
//! writer that saves them ([`glb_writer`]). The
//! benches, reports and tests use it; a library built without default features compiles none
//! of it.

pub mod accuracy;
pub mod candidates;
pub mod count;
pub mod glb_writer;
pub mod hits;
pub mod instanced;
pub mod mirror;
pub mod point_reference;
pub mod reference;
pub mod stability;
