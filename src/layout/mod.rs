//! Host mirrors of every WGSL struct that crosses the CPU/GPU boundary, in one place, with the
//! registry ([`mirrors`]) that `tests/shaders.rs` checks against naga's layout of the WGSL.
//!
//! A leaf module: it depends on neither wgpu nor `gpu/`, so that `accel/` can own its node
//! type's behaviour without depending on the GPU code, and so that the layouts can be read
//! and tested without a device.

mod bvh;
mod cast;
#[cfg(feature = "lab")]
mod count;
mod hits;
mod instance;
mod points;
mod rays;
mod resume;
mod wide;

pub use bvh::{BvhNode, BvhParams};
pub use cast::{CastParams, Hit};
#[cfg(feature = "lab")]
pub use count::{CountOut, CountParams};
pub use hits::{HitsCarry, ListHit, SortParams, CARRY_BYTES, LIST_HIT_BYTES};
pub use instance::{GpuInstance, INSTANCE_MIRRORED};
pub use points::{PointIn, PointInstance, PointOut, PointParams, POINT_IN_BYTES, POINT_OUT_BYTES};
pub use rays::{RayDesc, RayHit, RayParams, HIT_BYTES, RAY_BYTES, RAY_INVALID};
pub use resume::{ResumeHead, RESUME_HEAD_BYTES};
pub use wide::WideNode;

/// (WGSL field name, host byte offset) of each field of `$t`, in declaration order. `wgsl as
/// host` names a host field that the WGSL calls differently. Padding fields (a leading `_`)
/// are left out, as the layout test leaves out the WGSL ones.
macro_rules! fields {
    (@off $t:ty, $name:ident) => { std::mem::offset_of!($t, $name) };
    (@off $t:ty, $name:ident, $host:ident) => { std::mem::offset_of!($t, $host) };
    ($t:ty: $($name:ident $(as $host:ident)?),* $(,)?) => {
        vec![$((stringify!($name), $crate::layout::fields!(@off $t, $name $(, $host)?))),*]
    };
}
pub(crate) use fields;

/// Which composed shader module declares a mirrored struct (any method's module will do: the
/// structs do not depend on the method).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Module {
    /// `shaders::resolve_module()` (common.wgsl).
    Resolve,
    /// `shaders::bvh_module(m)` (bvh.wgsl, bvh_bindings.wgsl).
    Bvh,
    /// `shaders::bvh_wide_module(m)` (wide_bindings.wgsl).
    Wide,
    /// `shaders::rays_module(m)` (rays_common.wgsl).
    Rays,
    /// `shaders::tlas_module(m)` (tlas_bindings.wgsl).
    TwoLevel,
    /// `shaders::compose(m, shaders::CAST_COUNT)` (cast_count.wgsl).
    Count,
    /// `shaders::hits_module(m, HitsKind::Fill, Traversal::List)` (hits_common.wgsl,
    /// hits_fill.wgsl).
    Hits,
    /// `shaders::hits_sort_module()` (hits_sort.wgsl).
    HitsSort,
    /// `shaders::points_bvh_module()` (point_common.wgsl).
    Points,
}

/// One host mirror of a WGSL struct: its name in the WGSL, its size, and its fields.
#[derive(Clone, Debug, PartialEq)]
pub struct Mirror {
    /// The WGSL struct's name.
    pub name: &'static str,
    /// `size_of` the host struct (must equal the WGSL struct's span).
    pub size: usize,
    /// (WGSL field name, host offset), padding left out.
    pub fields: Vec<(&'static str, usize)>,
    /// Where the WGSL struct is declared.
    pub module: Module,
}

impl Mirror {
    fn of<T>(name: &'static str, module: Module, fields: Vec<(&'static str, usize)>) -> Mirror {
        Mirror {
            name,
            size: std::mem::size_of::<T>(),
            fields,
            module,
        }
    }
}

/// Every host mirror of a WGSL struct. Adding a struct that crosses the boundary means adding
/// it here; `tests/shaders.rs` then checks it.
pub fn mirrors() -> Vec<Mirror> {
    #[allow(unused_mut)]
    let mut v = vec![
        Mirror::of::<CastParams>("CastParams", Module::Resolve, cast::cast_params_fields()),
        Mirror::of::<Hit>("Hit", Module::Resolve, cast::hit_fields()),
        Mirror::of::<RayParams>("RayParams", Module::Rays, rays::ray_params_fields()),
        Mirror::of::<RayDesc>("RayDesc", Module::Rays, rays::ray_desc_fields()),
        Mirror::of::<RayHit>("RayHit", Module::Rays, rays::ray_hit_fields()),
        Mirror::of::<BvhParams>("BvhParams", Module::Bvh, bvh::bvh_params_fields()),
        Mirror::of::<BvhNode>("BvhNode", Module::Bvh, bvh::bvh_node_fields()),
        Mirror::of::<ResumeHead>("ResumeHead", Module::Bvh, resume::resume_head_fields()),
        Mirror::of::<WideNode>("WideNode", Module::Wide, wide::wide_node_fields()),
        Mirror::of::<GpuInstance>(
            "TlInstance",
            Module::TwoLevel,
            instance::gpu_instance_fields(),
        ),
        Mirror::of::<HitsCarry>("HitsCarry", Module::Hits, hits::hits_carry_fields()),
        Mirror::of::<ListHit>("ListHit", Module::Hits, hits::list_hit_fields()),
        Mirror::of::<SortParams>("SortParams", Module::HitsSort, hits::sort_params_fields()),
        Mirror::of::<PointParams>("PointParams", Module::Points, points::point_params_fields()),
        Mirror::of::<PointIn>("PointIn", Module::Points, points::point_in_fields()),
        Mirror::of::<PointOut>("PointOut", Module::Points, points::point_out_fields()),
        Mirror::of::<PointInstance>(
            "PointInstance",
            Module::Points,
            points::point_instance_fields(),
        ),
    ];
    #[cfg(feature = "lab")]
    v.extend([
        Mirror::of::<CountParams>("CountParams", Module::Count, count::count_params_fields()),
        Mirror::of::<CountOut>("CountOut", Module::Count, count::count_out_fields()),
    ]);
    v
}
