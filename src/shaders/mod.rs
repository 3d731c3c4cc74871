//! WGSL sources and their composition. One `.wgsl` per entry point under `shaders/`, shared
//! declarations in `common.wgsl`, the scene's bindings in `scene_bindings.wgsl`, one file per
//! intersection method and one per traversal; the host concatenates the pieces (naga has no
//! `#include`), so each module is a single, self-contained WGSL text that the naga tests
//! validate ([`all_modules`]). Two plug-in points make a module: the method (`intersect()`)
//! and the traversal (`trace()`).
//!
//! # The method interface
//!
//! Every method file defines one function, and [`compose`] adds the glue that entry points
//! call:
//!
//! ```wgsl
//! fn intersect(orig: vec3<f32>, dir: vec3<f32>, tri: u32,
//!              a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> Isect
//! ```
//!
//! `tri` is the index into the uploaded triangle buffer; `a, b, c` are its vertices. A method
//! with per-triangle precomputation reads `tri_data[k * tri + i]` (`k` =
//! [`Method::vec4s_per_triangle`]) and may read the triangle's flags `triangles[tri].w`; both
//! bindings come from `scene_bindings.wgsl`, which [`compose`] puts in every cast module.
//! `tri_data` is [`Method::precompute`] uploaded by [`crate::GpuScene::upload_for`] (a dummy
//! 16-byte buffer for methods that precompute nothing), indexed like the triangle buffer.
//!
//! What `intersect` forwards to is an [`Intersector`]: every product [`Method`] is one, and the
//! lab adds its candidates for the default (`lab::candidates`, `shaders/lab/`) that are not
//! product methods; the module builders take either (`impl Into<Intersector>`), and
//! [`crate::RayCaster::with_intersector`] runs one through the product's passes.
//!
//! # The traversal interface
//!
//! A [`Traversal`] file decides which triangles a ray meets, and defines:
//!
//! ```wgsl
//! fn trace(o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32,
//!          start: Hit, span: vec2<u32>) -> Traced
//! fn load_tri(slot: u32) -> vec4<u32>
//! fn load_pos(i: u32) -> vec3<f32>
//! ```
//!
//! `trace` returns the nearest hit of the ray `o + t·d` with `t_min < t < t_max` that beats
//! `start` (smaller `t`, an exact tie to the smaller ORIGINAL triangle id: `closer` in
//! `common.wgsl`), each candidate tested with `intersect()`; `start` is "no hit" (`t_max`,
//! `MISS_ID`) or the hit carried from the previous chunk. `span` = (first, count) is the chunk
//! of the triangle list to search, for traversals that search the list in chunks. `Traced`
//! holds the hit and `slot`, the index of its triangle in the traversal's own triangle buffer,
//! which `load_tri` reads (its vertices via `load_pos`), for the caller's normal.
//!
//! * `trace_list.wgsl` ([`Traversal::List`]): brute force over the span; `slot` is the id.
//! * `trace_bvh.wgsl` ([`Traversal::Bvh`]): the BVH of `src/accel` over the whole scene (the
//!   host plans one chunk and `span` is not read), with the BVH's bindings
//!   (`bvh_bindings.wgsl`) and the stack-and-pop walk (`bvh_walk.wgsl`); `slot` is the
//!   REORDERED index, and `intersect`'s `tri` too. Its entry points call `trace_budgeted`,
//!   which stops a walk after a step budget and says whether it finished; the continuation
//!   (`bvh_resume.wgsl`) completes the rest (src/gpu/plan.rs, the budget).
//!
//! `bvh_walk.wgsl` is itself generic over a *ray packet* (see its header): `trace_bvh.wgsl`
//! walks one ray; the primary-ray kernels `cast_bvh_subgroup.wgsl` (a subgroup's rays) and
//! `cast_bvh_quad.wgsl` (a 2x2 quad) and `cast_bvh_packet.wgsl` (a block of up to 4x4, with
//! first-active-ray and frustum culling) bring their own packets to the same walk
//! (`bvh_walk_local.wgsl` holds the child choice of the packets held by one invocation); the
//! 4-wide kernels run the one-ray and the quad packets through `wide_walk.wgsl` instead: a
//! `walk_packet` over the quantized wide nodes (four boxes per fetch), with the same leaves
//! and continuation. Every
//! traversal gives bit-identical answers: same `intersect`, same acceptance rule, and a
//! conservative box test.
//!
//! # The binding map
//!
//! One map for every cast pass, group 0 ([`binding_map`], checked against every module):
//!
//! | binding | what                                                     | declared in         |
//! | ------- | -------------------------------------------------------- | ------------------- |
//! | 0       | the pass's parameters (uniform)                           | the entry point     |
//! | 1, 2    | `positions`, `triangles`                                  | scene_bindings.wgsl |
//! | 3       | the pass's output (`read_write`)                          | the entry point     |
//! | 4       | `tri_data`                                                | scene_bindings.wgsl |
//! | 5       | `rays`, the input rays (`cast_rays`, `cast_count`)        | the entry point     |
//! | 6..=12  | `bvh`, `tri_ids`, `nodes`..`nodes2`, `triangles1`, `positions1` | bvh_bindings.wgsl |
//! | 13      | `escapes`, the stackless continuation's escape indices    | bvh_bindings.wgsl   |
//! | 14      | `resume` (`read_write`), the pass's resume state           | bvh_bindings.wgsl   |
//! | 15      | `instances`, a two-level scene's instances                 | tlas_bindings.wgsl  |
//! | 16..=19 | `positions2`..`positions5`, the BVH's further inline vertices | bvh_bindings.wgsl |
//! | 20      | `carry` (`read_write`), an all-hits query's per-ray state     | hits_common.wgsl    |
//! | 21      | `offsets`, a list fill's per-ray segments                    | hits_fill.wgsl      |
//! | 23, 24  | `wide_nodes`, `wide_nodes1`, the 4-wide quantized nodes    | wide_bindings.wgsl  |
//!
//! `resolve` has its own: 0 parameters, 1 hits, 2/3/4 the depth, barycentric and id textures;
//! `resume_arm` too: 0 the resume state, 1 the continuation's indirect arguments.

pub mod binding_map;
mod compose;
mod hits;
mod intersector;
mod sources;

pub use crate::methods::Method;
pub use compose::{
    all_modules, bvh_module, bvh_packet_module, bvh_quad_module, bvh_resume_module,
    bvh_subgroup_module, bvh_wide_module, bvh_wide_quad_module, cast_module, compose,
    compose_traced, count_module, modules_of, point_modules, points_bvh_module, points_module,
    rays_bvh_module, rays_module, rays_tlas_module, resolve_module, resume_arm_module, tlas_module,
    tlas_packet_module, tlas_quad_module, tlas_resume_module, Traversal,
};
pub use hits::{hits_entry, hits_module, hits_sort_module, HitsKind};
pub use intersector::Intersector;
pub use sources::*;
