//! [`Intersector`]: what a cast module's `intersect()` forwards to. Every product [`Method`]
//! is one; the lab (feature `lab`, [`crate::lab::candidates`]) adds candidates that are not
//! product methods but plug into the same `intersect()` contract, so they run through the
//! same passes (the BVH path included) without joining the product's method list.
//!
//! An `Intersector` is made only from a [`Method`] or inside the crate (the lab's fixed
//! candidates): the passes build trusted modules from it, so no caller may hand in WGSL.

use super::sources::*;
use crate::methods::Method;

/// A method's WGSL: its files in order, the call that `intersect` forwards to, and the product
/// method whose per-triangle data (`tri_data`) and device features it needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Intersector {
    name: &'static str,
    files: &'static [&'static str],
    call: &'static str,
    data: Method,
}

impl Intersector {
    /// A lab candidate (see the module docs: crate-internal, so every module stays one the
    /// crate wrote).
    #[cfg(feature = "lab")]
    pub(crate) const fn lab(
        name: &'static str,
        files: &'static [&'static str],
        call: &'static str,
        data: Method,
    ) -> Intersector {
        Intersector {
            name,
            files,
            call,
            data,
        }
    }

    pub fn name(&self) -> &'static str {
        self.name
    }

    /// The product method whose scene upload this intersector reads
    /// ([`crate::GpuScene::upload_for`]); for a product method, itself.
    pub fn data_method(&self) -> Method {
        self.data
    }

    /// The WGSL files, joined, and the `intersect` glue.
    pub(crate) fn wgsl(&self) -> String {
        format!(
            "{}\nfn intersect(orig: vec3<f32>, dir: vec3<f32>, tri: u32, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> Isect {{\n    return {};\n}}",
            self.files.join("\n"),
            self.call
        )
    }
}

impl From<Method> for Intersector {
    fn from(method: Method) -> Intersector {
        let (files, call): (&'static [&'static str], &'static str) = match method {
            Method::Mt => (&[MT], "intersect_mt(orig, dir, a, b, c)"),
            Method::Mt97 => (&[MT97], "intersect_mt97(orig, dir, a, b, c)"),
            Method::Mt97Cull => (&[MT97_CULL], "intersect_mt97_cull(orig, dir, tri, a, b, c)"),
            Method::Watertight => (
                &[WATERTIGHT_COMMON, WATERTIGHT],
                "intersect_watertight(orig, dir, a, b, c)",
            ),
            Method::WatertightNoF64 => (
                &[WATERTIGHT_COMMON, WATERTIGHT_NOF64],
                "intersect_watertight_nof64(orig, dir, a, b, c)",
            ),
            Method::BaldwinWeber => (&[BALDWIN_WEBER], "intersect_baldwin_weber(orig, dir, tri)"),
            Method::HavelHerout => (&[HAVEL_HEROUT], "intersect_havel_herout(orig, dir, tri)"),
            Method::MtF64 => (&[MT_F64], "intersect_mt_f64(orig, dir, a, b, c)"),
        };
        Intersector {
            name: method.name(),
            files,
            call,
            data: method,
        }
    }
}
