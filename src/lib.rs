//! tuvcast: a GPU ray caster. A WGSL compute shader runs the Möller–Trumbore ray/triangle test
//! per pixel over triangles held in storage buffers; the host loads glTF, uploads with wgpu and
//! reads back per-pixel depth, barycentric and triangle-id images.
//!
//! Data flows one way: glTF → [`Scene`] → [`Geometry`] → GPU buffers → the pass → readback →
//! outputs. See the README for the conventions (row order, pixel centres, depth kinds,
//! barycentric order, miss values).

pub mod camera;
pub mod diff;
pub mod error;
pub mod frame;
pub mod output;
pub mod scene;

pub use camera::{look_at, Camera, Projection, Ray, RayGen};
pub use error::{Error, Result};
pub use frame::{Frame, MISS_ID};
pub use scene::{Bounds, Geometry, GltfProjection, Instance, Mesh, Scene, SceneCamera, TriangleSource};
pub mod gltf_load;
pub use gltf_load::{load, load_slice, Limits, LoadOptions};
pub mod gpu;
pub mod shaders;

pub use gpu::context::{GpuContext, GpuFaults};
pub use gpu::pass::{DepthKind, RayCaster, RayCasterOptions, RenderOptions, Targets};
pub use gpu::renderer::{RenderStats, Renderer, DEFAULT_MAX_IMAGE_PIXELS};
pub use gpu::scene::GpuScene;
pub use shaders::Method;
pub mod reference;
pub mod procedural;
