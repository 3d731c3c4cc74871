//! How a mirror rounds: [`Plain`] rounds every product and sum (what the WGSL says), [`Fused`]
//! evaluates `dot`, `cross` and `a - s*b` with single-rounding `mul_add` where a compiler that
//! contracts would (explicit WGSL `fma` is `mul_add` in both). The accuracy suite runs the
//! mirrors both ways to ask whether the device fuses multiply-adds. [`NativeFma`] is what a
//! driver with a true `fma` makes of the builtins (measured on Mesa 26 lavapipe), and
//! [`DeviceArith`] picks the rounding a device's FMA probe says it uses.

use glam::Vec3;

/// How the mirror rounds the products inside `dot`, `cross` and `a - s*b`.
pub trait Arith {
    fn dot(a: Vec3, b: Vec3) -> f32;
    fn cross(a: Vec3, b: Vec3) -> Vec3;
    /// `a - s * b`.
    fn sub_mul(a: f32, s: f32, b: f32) -> f32;
    /// `a * b - c * d` where the WGSL writes it plainly.
    fn diff_prod(a: f32, b: f32, c: f32, d: f32) -> f32;
    /// `s * b + c`, fused under [`Fused`]: `sub_mul(c, -s, b)`, with the same rounding choice.
    fn mul_add(s: f32, b: f32, c: f32) -> f32 {
        Self::sub_mul(c, -s, b)
    }
}

/// Every operation rounded separately.
pub struct Plain;
/// Products contracted into fused multiply-adds.
pub struct Fused;

impl Arith for Plain {
    fn dot(a: Vec3, b: Vec3) -> f32 {
        a.x * b.x + a.y * b.y + a.z * b.z
    }
    fn cross(a: Vec3, b: Vec3) -> Vec3 {
        Vec3::new(
            a.y * b.z - a.z * b.y,
            a.z * b.x - a.x * b.z,
            a.x * b.y - a.y * b.x,
        )
    }
    fn sub_mul(a: f32, s: f32, b: f32) -> f32 {
        a - s * b
    }
    fn diff_prod(a: f32, b: f32, c: f32, d: f32) -> f32 {
        a * b - c * d
    }
}

impl Arith for Fused {
    fn dot(a: Vec3, b: Vec3) -> f32 {
        a.z.mul_add(b.z, a.y.mul_add(b.y, a.x * b.x))
    }
    fn cross(a: Vec3, b: Vec3) -> Vec3 {
        Vec3::new(
            a.y.mul_add(b.z, -(a.z * b.y)),
            a.z.mul_add(b.x, -(a.x * b.z)),
            a.x.mul_add(b.y, -(a.y * b.x)),
        )
    }
    fn sub_mul(a: f32, s: f32, b: f32) -> f32 {
        (-s).mul_add(b, a)
    }
    fn diff_prod(a: f32, b: f32, c: f32, d: f32) -> f32 {
        a.mul_add(b, -(c * d))
    }
}

/// The builtins as a driver with a single-rounding `fma` lowers them: Mesa's NIR builds
/// `cross(a, b)` as `ffma(a.yzx, b.zxy, -(a.zxy * b.yzx))` (`nir_cross3`), so with a native
/// fma (Mesa 26 lavapipe on an FMA3 host) the first product of each component is not rounded;
/// `dot` rounds every product but sums them as `x + (y + z)`. Measured on Mesa 26.2.6 (LLVM 22)
/// against these formulas on 32,768 random vec3 pairs: cross and dot bit-identical on all of
/// them, where [`Plain`] matches 40 % of the crosses and 69 % of the dots. Plain `a*b - c` is
/// not contracted there (the FMA probe), so `sub_mul` and `diff_prod` stay as written.
///
/// That driver also flushes subnormal results to zero (WGSL allows it), which only shows
/// where values fall below 2^-126: candidate A's t numerator on a scene scaled by 2^-40
/// (tests/gpu/candidates.rs). There, on the count pass's 6,912 rays, these formulas with the dot's
/// products and sums and the cross's components flushed match the device bit for bit (t, u, v, id, count), and the same
/// formulas keeping subnormals differ on 164 rays; so those are flushed here.
pub struct NativeFma;

/// `x`, or a zero of its sign where it is subnormal (a flush-to-zero device's result).
fn flush(x: f32) -> f32 {
    if x.is_subnormal() {
        0.0f32.copysign(x)
    } else {
        x
    }
}

impl Arith for NativeFma {
    fn dot(a: Vec3, b: Vec3) -> f32 {
        let (x, y, z) = (flush(a.x * b.x), flush(a.y * b.y), flush(a.z * b.z));
        flush(x + flush(y + z))
    }
    fn cross(a: Vec3, b: Vec3) -> Vec3 {
        Fused::cross(a, b).map(flush)
    }
    fn sub_mul(a: f32, s: f32, b: f32) -> f32 {
        flush(a - flush(s * b))
    }
    fn diff_prod(a: f32, b: f32, c: f32, d: f32) -> f32 {
        flush(flush(a * b) - flush(c * d))
    }
}

/// Which rounding of the mirrors a device uses, chosen from its FMA probe
/// ([`crate::lab::accuracy::probe_fma`]) before any result is compared: a device whose WGSL
/// `fma` rounds once lowers the builtins through it ([`NativeFma`]); one whose `fma` rounds
/// twice rounds everything as written ([`Plain`]). A device that contracts plain `a*b - c`
/// fits neither, and says so ([`DeviceArith::of`] returns `None`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum DeviceArith {
    Plain,
    NativeFma,
}

impl DeviceArith {
    pub fn of(report: &crate::lab::accuracy::FmaReport) -> Option<DeviceArith> {
        match (report.fma_is_fused, report.plain_mul_sub_is_contracted) {
            (_, true) => None,
            (false, false) => Some(DeviceArith::Plain),
            (true, false) => Some(DeviceArith::NativeFma),
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            DeviceArith::Plain => "plain",
            DeviceArith::NativeFma => "native-fma",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn native_fma_rounds_the_first_cross_product_once_and_sums_dot_from_the_right() {
        // a = 1 + 2^-12: a*a = 1 + 2^-11 + 2^-24 exactly, and fl(a*a) drops the 2^-24.
        let a = 1.0f32 + 2f32.powi(-12);
        let p = a * a;
        let c = NativeFma::cross(Vec3::new(0.0, a, p), Vec3::new(0.0, 1.0, a));
        // x = a*a - p*1 with a*a unrounded: 2^-24 (Plain: 0).
        assert_eq!(c.x, 2f32.powi(-24));
        assert_eq!(
            Plain::cross(Vec3::new(0.0, a, p), Vec3::new(0.0, 1.0, a)).x,
            0.0
        );
        // 1 + (2^-24 + 2^-24) = 1 + 2^-23, where (1 + 2^-24) + 2^-24 rounds to 1.
        let e = 2f32.powi(-24);
        let (u, w) = (Vec3::new(1.0, e, e), Vec3::ONE);
        assert_eq!(NativeFma::dot(u, w), 1.0 + 2f32.powi(-23));
        assert_eq!(Plain::dot(u, w), 1.0);
    }
}
