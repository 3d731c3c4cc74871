//! Arbitrary ray batches: [`RayBatch`] (recorded into the caller's encoder, rays and hits in the
//! caller's buffers) and [`Renderer::cast_rays`](crate::Renderer::cast_rays) (from a slice).
//!
//! # Per-ray semantics, next to Open3D
//!
//! | tuvcast [`RayHit`]     | Open3D `RaycastingScene.cast_rays` | on a miss            |
//! | ---------------------- | ---------------------------------- | -------------------- |
//! | `t`                    | `t_hit`                            | `+inf` (both)        |
//! | —  (one geometry)      | `geometry_ids`                     | Open3D: `INVALID_ID` |
//! | `id` (triangle index)  | `primitive_ids`                    | `u32::MAX` (both)    |
//! | `u`, `v`               | `primitive_uvs`                    | `(0, 0)` (both)      |
//! | `normal`               | `primitive_normals`                | `(0, 0, 0)` (both)   |
//! | `flags` bit 0          | —                                  | invalid ray          |
//!
//! * `t` is in **units of the given direction**, as in Open3D: the hit point is
//!   `origin + t · dir` whatever `|dir|` is. `t_min` and `t_max` are in the same units; a hit
//!   needs `t_min < t < t_max`. (Internally the direction is normalised, so the intersection
//!   method sees the same unit-length rays as the image path, and `t` is divided by `|dir|`.)
//! * `(u, v)`: `P = (1−u−v)·A + u·B + v·C` in the triangle's index order (Open3D uses the same
//!   barycentric convention for `primitive_uvs`).
//! * `normal`: the unit geometric normal `normalize(cross(B − A, C − A))` in the index order of
//!   [`Geometry`](crate::Geometry) (the file's vertex order), *not* flipped to face the ray.
//!   Open3D's `primitive_normals` is the same cross product.
//! * `id` indexes [`Scene::geometry`](crate::Scene::geometry)'s triangles; map it back to glTF
//!   nodes with [`Scene::triangle_source`](crate::Scene::triangle_source). tuvcast has one
//!   geometry, so there is no `geometry_ids`.
//! * Ties: the smaller `t` wins, an exact tie goes to the smaller triangle id (as in the image
//!   path).
//! * **Invalid rays** — a direction that is `(0, 0, 0)` or has a non-finite component, a
//!   non-finite origin, or a NaN `t_min`/`t_max` — give a miss with `flags & 1 == 1`, and are
//!   counted ([`RayResults::invalid_rays`]); they never propagate NaN. `t_min > t_max` is a
//!   valid, empty range (a plain miss).
//! * Directions are used in f32; `|dir|` must stay below ~1e38 (it is normalised without
//!   overflow, by its largest component first).
//!
//! # Buffer layouts (for [`RayBatch`])
//!
//! * rays: `count` × 32 bytes, [`RayDesc`]: `origin.xyz, t_min, dir.xyz, t_max` as `f32`
//!   (WGSL `struct { origin: vec4<f32>, dir: vec4<f32> }`). Usage: `STORAGE` (plus however you
//!   fill it, e.g. `COPY_DST`).
//! * hits: `count` × 32 bytes, [`RayHit`]: `t, u, v: f32, id: u32, normal: [f32; 3], flags: u32`
//!   (WGSL `struct { t: f32, u: f32, v: f32, id: u32, n: vec3<f32>, flags: u32 }`). Usage:
//!   `STORAGE` (plus `COPY_SRC` to read it back). The pass writes every element `0..count`.
//!
//! # Dispatches
//!
//! Triangles are tested in chunks of at most [`RayCasterOptions::max_chunk`] (≤ 32,768 by
//! default: Mesa 22.3 lavapipe ends an invocation after 65,535 loop iterations) and rays in
//! blocks sized so that rays × chunk ≤ [`RayCasterOptions::max_tests_per_dispatch`], and at
//! most `max_compute_workgroups_per_dimension` × 64 rays ([`crate::gpu::plan::ray_steps`]).
//! The nearest hit is carried between chunks in the hits buffer itself, so a batch needs no
//! scratch memory beyond its parameters.
//!
//! # Acceleration
//!
//! A plain scene is searched brute force: every ray against every triangle, in chunks. A scene
//! uploaded with a BVH ([`GpuScene::upload_accel`]) is traversed instead: the module is
//! [`crate::shaders::rays_bvh_module`] (the triangle loop replaced by `bvh_trace`), and the
//! plan has one "chunk" covering the whole scene, since the traversal bounds its own loop
//! iterations. Answers are bit-identical to the plain list (same method, same acceptance
//! rule); `id` is the original triangle id.
//!
//! [`RayCasterOptions::max_chunk`]: crate::RayCasterOptions::max_chunk
//! [`RayCasterOptions::max_tests_per_dispatch`]: crate::RayCasterOptions::max_tests_per_dispatch
//! [`GpuScene::upload_accel`]: crate::GpuScene::upload_accel

mod batch;
pub mod hits;
mod slice;
pub mod sort;

pub use crate::layout::{RayDesc, RayHit, HIT_BYTES, RAY_BYTES, RAY_INVALID};
pub use batch::RayBatch;
pub(crate) use slice::SliceCaster;
pub use sort::RaySort;

use crate::error::Result;

/// What [`Renderer::cast_rays`](crate::Renderer::cast_rays) returns.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RayResults {
    /// One per input ray, in order.
    pub hits: Vec<RayHit>,
    /// Rays that were invalid (reported as misses with [`RAY_INVALID`] set).
    pub invalid_rays: usize,
}

/// Maps `buf` and reads its first `n` hits.
pub fn read_hits(device: &wgpu::Device, buf: &wgpu::Buffer, n: usize) -> Result<Vec<RayHit>> {
    crate::gpu::kit::read_pod(device, buf, n)
}
