//! The intersection methods by name: what each needs from the device and what it stores per
//! triangle. Their WGSL lives in `shaders/` and is composed by [`crate::shaders`].

use crate::error::{Error, Result};
use crate::scene::Geometry;

/// A ray/triangle intersection method, selected when the pipeline is created.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize)]
#[non_exhaustive]
pub enum Method {
    /// Möller–Trumbore with no fixed epsilon, double-sided (the default): MT97's arithmetic,
    /// refusing only `det == 0`, with inclusive barycentric bounds. Scale-invariant, and
    /// bit-identical to [`Method::Mt97`] wherever MT97 hits.
    #[default]
    Mt,
    /// Möller–Trumbore 1997 as the paper writes it: double-sided, with its fixed epsilon 1e-6 on
    /// the determinant (which drops every triangle with edges below ~1e-3: kept as the
    /// literal reference, not a default).
    Mt97,
    /// Möller–Trumbore 1997, the paper's back-face culling branch (honours mirrored instances).
    Mt97Cull,
    /// Woop–Benthin–Wald 2013 watertight test with the paper's f64 fallback (needs SHADER_F64).
    Watertight,
    /// Woop–Benthin–Wald 2013 with exact-sign FMA differences of products instead of f64.
    WatertightNoF64,
    /// Baldwin–Weber 2016: precomputed per-triangle affine transform.
    BaldwinWeber,
    /// Havel–Herout 2010: precomputed plane and two barycentric edge planes.
    HavelHerout,
    /// Möller–Trumbore in f64 (needs SHADER_F64).
    MtF64,
}

impl Method {
    pub const ALL: &'static [Method] = &[
        Method::Mt,
        Method::Mt97,
        Method::Mt97Cull,
        Method::Watertight,
        Method::WatertightNoF64,
        Method::BaldwinWeber,
        Method::HavelHerout,
        Method::MtF64,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Method::Mt => "mt",
            Method::Mt97 => "mt97",
            Method::Mt97Cull => "mt97-cull",
            Method::Watertight => "watertight",
            Method::WatertightNoF64 => "watertight-nof64",
            Method::BaldwinWeber => "baldwin-weber",
            Method::HavelHerout => "havel-herout",
            Method::MtF64 => "mt-f64",
        }
    }

    pub fn from_name(s: &str) -> Option<Method> {
        Method::ALL.iter().copied().find(|m| m.name() == s)
    }

    /// `vec4<f32>`s of `tri_data` per triangle (0: the method reads no `tri_data`).
    pub fn vec4s_per_triangle(self) -> usize {
        match self {
            Method::BaldwinWeber | Method::HavelHerout => 3,
            _ => 0,
        }
    }

    /// GPU bytes per triangle that the method itself needs beyond the shared vertex and index
    /// buffers (its precomputation). MT97 stores nothing: "minimum storage".
    pub fn extra_bytes_per_triangle(self) -> usize {
        16 * self.vec4s_per_triangle()
    }

    /// What the method precomputes per triangle, in words.
    pub fn precomputes(self) -> &'static str {
        match self {
            Method::Mt | Method::Mt97 | Method::Mt97Cull | Method::MtF64 => {
                "nothing (vertices and indices only)"
            }
            Method::Watertight | Method::WatertightNoF64 => "nothing (the shear is per ray)",
            Method::BaldwinWeber => {
                "the 3x4 world-to-barycentric transform with the free column (3 vec4)"
            }
            Method::HavelHerout => "the plane (n, d) and two barycentric edge planes (3 vec4)",
        }
    }

    /// What the method promises, in one line (the method table in docs/methods.md is
    /// rendered from this and the functions beside it).
    pub fn promise(self) -> &'static str {
        match self {
            Method::Mt => "Möller–Trumbore with no fixed epsilon: MT97's arithmetic with the edges normalised by an exact power of two, refusing only `det == 0`, inclusive bounds; scale-invariant; MT97's bits wherever MT97 hits",
            Method::Mt97 => "MT 1997 as the paper writes it (the literal variant, kept for reference): double-sided, `|det| < 1e-6` refused",
            Method::Mt97Cull => "the paper's culling branch: front faces only (CCW seen from the ray), deferred division; a mirrored instance (triangle flags bit 0) has the sign of det, u, v, t flipped (exact negations)",
            Method::Watertight => "Woop–Benthin–Wald 2013 with the paper's f64 recomputation where an edge function is exactly 0; pbrt-v4's conservative t bound",
            Method::WatertightNoF64 => "the same guarantee without f64 or FMA (exact-sign differences of products)",
            Method::BaldwinWeber => "Baldwin–Weber 2016; one division",
            Method::HavelHerout => "Havel–Herout 2010; one division",
            Method::MtF64 => "MT in f64 in the shader (vertices and ray converted exactly), relative epsilon `|det| ≤ 1e-12·|e1|·|e2|`",
        }
    }

    /// The method's per-triangle data, [`Method::vec4s_per_triangle`] vec4s per triangle in
    /// triangle order (empty for methods that precompute nothing). Computed in f64, rounded
    /// once to f32.
    pub fn precompute(self, geometry: &Geometry) -> Vec<[f32; 4]> {
        super::precompute::precompute(self, geometry)
    }

    /// Whether the shader uses f64 (needs [`wgpu::Features::SHADER_F64`]).
    pub fn requires_f64(self) -> bool {
        matches!(self, Method::Watertight | Method::MtF64)
    }

    /// Whether `device` can run the method.
    pub fn available(self, device: &wgpu::Device) -> bool {
        self.check(device).is_ok()
    }

    /// `Ok` where `device` can run the method, else [`Error::MissingFeature`] naming it.
    pub fn check(self, device: &wgpu::Device) -> Result<()> {
        if self.requires_f64() && !device.features().contains(wgpu::Features::SHADER_F64) {
            return Err(Error::MissingFeature(format!(
                "the {} method needs wgpu::Features::SHADER_F64, which this device lacks \
                 (the adapter does not offer it, or the device was created without it)",
                self.name()
            )));
        }
        Ok(())
    }
}
