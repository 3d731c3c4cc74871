//! How a mirror rounds: [`Plain`] rounds every product and sum (what the WGSL says), [`Fused`]
//! evaluates `dot`, `cross` and `a - s*b` with single-rounding `mul_add` where a compiler that
//! contracts would (explicit WGSL `fma` is `mul_add` in both). The accuracy suite runs the
//! mirrors both ways to ask whether the device fuses multiply-adds.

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
