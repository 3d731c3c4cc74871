//! The ray-batch pass's structs (shaders/rays_common.wgsl): [`RayDesc`] in, [`RayHit`] out, and
//! one dispatch's [`RayParams`]. Checked against the WGSL by tests/shaders.rs. Semantics and
//! units: [`crate::gpu::rays`].

use bytemuck::{Pod, Zeroable};

/// `flags` bit: the ray was invalid (zero or non-finite direction, non-finite origin, NaN t
/// range) and reported as a miss.
pub const RAY_INVALID: u32 = 1;

/// One ray, 32 bytes. WGSL: `RayDesc` (`origin: vec4<f32>`, `dir: vec4<f32>`, with `t_min` and
/// `t_max` in the `w` components).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct RayDesc {
    pub origin: [f32; 3],
    /// Hits need `t > t_min` (units of `dir`).
    pub t_min: f32,
    /// Any non-zero, finite length; `t` is measured in units of it.
    pub dir: [f32; 3],
    /// Hits need `t < t_max` (units of `dir`); `f32::INFINITY` for no bound.
    pub t_max: f32,
}

impl RayDesc {
    /// A ray with `t_min = 0`, `t_max = +inf`.
    pub fn new(origin: [f32; 3], dir: [f32; 3]) -> RayDesc {
        RayDesc {
            origin,
            t_min: 0.0,
            dir,
            t_max: f32::INFINITY,
        }
    }

    /// Whether the GPU will treat this ray as invalid (see [`crate::gpu::rays`]).
    pub fn is_invalid(&self) -> bool {
        !(self.origin.iter().all(|x| x.is_finite())
            && self.dir.iter().all(|x| x.is_finite())
            && self.dir != [0.0; 3]
            && !self.t_min.is_nan()
            && !self.t_max.is_nan())
    }
}

/// One ray's nearest hit, 32 bytes. WGSL: `RayHit`. See [`crate::gpu::rays`].
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct RayHit {
    /// Distance in units of the ray's direction; `+inf` on a miss.
    pub t: f32,
    pub u: f32,
    pub v: f32,
    /// Triangle id; `u32::MAX` ([`crate::MISS_ID`]) on a miss.
    pub id: u32,
    /// Unit geometric normal `normalize(cross(B − A, C − A))`; `(0, 0, 0)` on a miss.
    pub normal: [f32; 3],
    /// Bit 0 ([`RAY_INVALID`]): the ray was invalid.
    pub flags: u32,
}

impl RayHit {
    pub fn is_hit(&self) -> bool {
        self.id != crate::MISS_ID
    }
    pub fn is_invalid(&self) -> bool {
        self.flags & RAY_INVALID != 0
    }
}

/// One ray-batch dispatch's parameters: a block of rays × a chunk of triangles. WGSL:
/// `RayParams`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct RayParams {
    pub ray_first: u32,
    pub ray_count: u32,
    pub tri_first: u32,
    pub tri_count: u32,
    /// 1 on the first chunk: start from "no hit" instead of reading the hits.
    pub first_chunk: u32,
    /// 1 on the last chunk: write the normal and the final miss values.
    pub last_chunk: u32,
    pub _pad: [u32; 2],
}

/// Bytes per ray in a rays buffer.
pub const RAY_BYTES: u64 = std::mem::size_of::<RayDesc>() as u64;
/// Bytes per hit in a hits buffer.
pub const HIT_BYTES: u64 = std::mem::size_of::<RayHit>() as u64;

pub(super) fn ray_params_fields() -> Vec<(&'static str, usize)> {
    super::fields!(RayParams: ray_first, ray_count, tri_first, tri_count, first_chunk, last_chunk)
}

pub(super) fn ray_desc_fields() -> Vec<(&'static str, usize)> {
    // The WGSL packs t_min and t_max into the w components of these two vec4s.
    super::fields!(RayDesc: origin, dir)
}

pub(super) fn ray_hit_fields() -> Vec<(&'static str, usize)> {
    super::fields!(RayHit: t, u, v, id, n as normal, flags)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_rays_on_the_host() {
        assert!(!RayDesc::new([0.0; 3], [0.0, 0.0, 1e-30]).is_invalid());
        assert!(RayDesc::new([0.0; 3], [0.0; 3]).is_invalid());
        assert!(RayDesc::new([f32::NAN, 0.0, 0.0], [1.0, 0.0, 0.0]).is_invalid());
        assert!(RayDesc::new([0.0; 3], [f32::INFINITY, 0.0, 0.0]).is_invalid());
        let mut r = RayDesc::new([0.0; 3], [1.0, 0.0, 0.0]);
        r.t_max = f32::NAN;
        assert!(r.is_invalid());
    }
}
