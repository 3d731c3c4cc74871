//! The ids users ask for next to the flattened triangle id: per element, the instance, the
//! glTF mesh, the primitive and the triangle within the primitive ([`SourceIds`]), and what
//! each instance id names in the file ([`instance_map`]).
//!
//! Every one of them is a pure function of the flattened triangle id and the [`Scene`]
//! ([`Scene::triangle_source`]): triangle ids mean the same in every acceleration mode, so
//! these are computed on the host after readback, for images and ray batches alike, and never
//! cost the GPU a buffer.
//!
//! [`Scene`]: crate::Scene
//! [`Scene::triangle_source`]: crate::Scene::triangle_source

mod instance_map;
mod source_ids;

pub use instance_map::{instance_map, InstanceEntry};
pub use source_ids::SourceIds;
