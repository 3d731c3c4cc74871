//! tuvcast: a GPU ray caster. A WGSL compute shader runs the Möller–Trumbore ray/triangle test
//! per pixel over triangles held in storage buffers; the host loads glTF, uploads with wgpu and
//! reads back per-pixel depth, barycentric and triangle-id images.
//!
//! Data flows one way: glTF → [`Scene`] → [`Geometry`] → acceleration → GPU buffers → the pass
//! → readback → outputs. See the README for the conventions (row order, pixel centres, depth
//! kinds, barycentric order, miss values).

pub mod accel;
#[cfg(feature = "lab")]
pub mod accuracy;
pub mod bounds;
pub mod camera;
pub mod diff;
pub mod error;
pub mod frame;
pub mod gltf;
pub mod gpu;
pub mod io;
#[cfg(feature = "lab")]
pub mod lab;
pub mod layout;
pub mod methods;
pub mod procedural;
pub mod reference;
pub mod scene;
pub mod shaders;
#[cfg(feature = "lab")]
pub mod stability;

pub use accel::Accel;
pub use bounds::Bounds;
pub use camera::{look_at, Camera, Projection, Ray, RayGen};
pub use error::{Error, Result};
pub use frame::{Frame, MISS_ID};
// `self::` because the name `gltf` alone also means the glTF crate this module builds on.
pub use self::gltf::{load, load_slice, Limits, LoadOptions};
pub use gpu::context::{GpuContext, GpuFaults};
pub use gpu::pass::{BvhKernel, DepthKind, RayCaster, RayCasterOptions, RenderOptions, Targets};
pub use gpu::rays::{RayBatch, RayResults};
pub use gpu::renderer::{RenderStats, Renderer, DEFAULT_MAX_IMAGE_PIXELS};
pub use gpu::scene::{GpuScene, UploadOptions};
pub use layout::{RayDesc, RayHit};
pub use methods::Method;
pub use scene::{Geometry, GltfProjection, Instance, Mesh, Scene, SceneCamera, TriangleSource};
#[doc(hidden)]
pub mod example_support;
