//! tuvcast: a GPU ray caster. A WGSL compute shader runs the Möller–Trumbore ray/triangle test
//! per pixel over triangles held in storage buffers; the host loads glTF, uploads with wgpu and
//! reads back per-pixel depth, barycentric and triangle-id images.
//!
//! Data flows one way: glTF → [`Scene`] → [`Geometry`] → acceleration → GPU buffers → the pass
//! → readback → outputs. See the README for the conventions (row order, pixel centres, depth
//! kinds, barycentric order, miss values).
//!
//! ```
//! use tuvcast::{Camera, RenderOptions, Renderer};
//!
//! # fn main() -> tuvcast::Result<()> {
//! let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/default.glb");
//! let scene = tuvcast::load(&path, &Default::default())?; // glTF → Scene
//! let geometry = scene.geometry(); // world-space triangles
//! let camera = Camera::framing(&geometry.bounds(), 64, 48)?; // or look_at / intrinsics / glTF
//! let mut renderer = Renderer::new(Default::default())?; // a headless device
//! let gpu = renderer.upload(&geometry)?; // GpuScene
//! let frame = renderer.render(&gpu, &camera, &RenderOptions::default())?;
//! assert!(frame.hit_count() > 0);
//! println!("{} hits; id → glTF: {:?}", frame.hit_count(), scene.triangle_source(frame.ids[0]));
//! # Ok(())
//! # }
//! ```
//!
//! The lab (feature `lab`, on with the default `cli`): `tuvcast::lab` holds what measures tuvcast
//! rather than what an embedder runs (CPU mirrors, references, accuracy and stability suites).

pub mod accel;
pub mod bounds;
mod builder;
pub mod camera;
pub mod diff;
pub mod error;
pub mod frame;
pub mod frame_stack;
pub mod gltf;
pub mod gpu;
pub mod ids;
pub mod io;
#[cfg(feature = "lab")]
pub mod lab;
pub mod layout;
pub mod methods;
pub mod procedural;
pub mod scene;
pub mod shaders;

pub use accel::Accel;
pub use bounds::Bounds;
pub use camera::{look_at, Camera, Projection, Ray, RayGen};
pub use error::{Error, Result};
pub use frame::{Frame, MISS_ID};
pub use frame_stack::FrameStack;
// `self::` because the name `gltf` alone also means the glTF crate this module builds on.
pub use self::gltf::{load, load_slice, Limits, LoadOptions};
pub use gpu::context::{GpuContext, GpuFaults};
pub use gpu::pass::{BvhKernel, DepthKind, RayCaster, RayCasterOptions, RenderOptions, Targets};
pub use gpu::points::{PointIn, PointOut, PointQuery, PointScene, SignMode};
pub use gpu::rays::hits::{occupancy, HitCaster, HitList, HitQuery, Occupancy, OccupancyMethod};
pub use gpu::rays::{RayBatch, RayResults, RaySort};
pub use gpu::renderer::{RenderStats, Renderer, DEFAULT_MAX_IMAGE_PIXELS};
pub use gpu::scene::{GpuScene, UploadOptions};
pub use layout::{RayDesc, RayHit};
pub use methods::Method;
pub use scene::{Geometry, GltfProjection, Instance, Mesh, Scene, SceneCamera, TriangleSource};
