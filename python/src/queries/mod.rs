//! The queries, one file each: a function from the scene's [`Ready`](crate::scene::Ready)
//! state and the checked input to columns of results, and the dict those become. Adding a
//! query is a file here, a method in `scene.rs` that calls it, its stub in `tuvcast/*.pyi`
//! and its test.

pub mod cast;
pub mod columns;
pub mod hits;
pub mod occupancy;
pub mod points;
pub mod render;
