//! The image pass, [`RayCaster`]: recorded into the caller's encoder, writing the caller's
//! target textures. Its options ([`options`]), its targets ([`targets`]), its shared pipelines
//! ([`pipelines`]), one view's state ([`view`]) and the caster ([`caster`]) are apart; what
//! it dispatches comes from the pure planner ([`crate::gpu::plan`]).

pub mod caster;
pub mod options;
pub(crate) mod pipelines;
pub(crate) mod resume;
pub(crate) mod steps;
pub mod targets;
pub mod view;

pub use crate::gpu::plan::{Plan, BVH_TESTS_PER_RAY};
pub use caster::RayCaster;
pub use options::{BvhKernel, DepthKind, RayCasterOptions, RaySort, RenderOptions, PACKET_SIDES};
pub use targets::{
    create_instance_target, create_layered_targets, create_targets, Targets, BARY_FORMAT,
    DEPTH_FORMAT, IDS_FORMAT, INSTANCE_FORMAT,
};
pub use view::ViewPass;
