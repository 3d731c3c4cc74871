//! [`PointScene`]: what a point query needs of a scene beyond its [`GpuScene`]: the frame its
//! squared distances are taken in (a power of two of the scene's size), the pseudo-normals
//! where signed distances are wanted, and in two levels each instance's world-from-object
//! transform with a lower bound on its smallest singular value (for pruning object-space boxes
//! in world distance: `shaders/cast_points_bvh.wgsl`).

use glam::{DMat3, DMat4};

use super::normals::{pseudo_normals, NORMALS_PER_TRIANGLE};
use crate::error::{Error, Result};
use crate::gpu::kit::upload_bytes;
use crate::gpu::scene::{GpuScene, Stamp};
use crate::layout::PointInstance;
use crate::scene::Scene;

/// The point-query side of an uploaded scene (see the module docs). Made for one
/// [`GpuScene`] generation: [`PointQuery::prepare`](super::PointQuery::prepare) refuses it
/// after that scene's [`GpuScene::update`] or instance change.
pub struct PointScene {
    pub(crate) normals: Option<wgpu::Buffer>,
    pub(crate) instances: wgpu::Buffer,
    pub(crate) coord_scale: f32,
    pub(crate) inv_scale: f32,
    pub(crate) triangles: u32,
    pub(crate) stamp: Stamp,
}

/// The power of two 2^-e with 2^e <= `scale` < 2^(e+1), exactly (1 for a scale that is zero or
/// not finite, e clamped so that both stay normal f32s).
pub fn inv_power_of_two(scale: f32) -> f32 {
    if !(scale.is_finite() && scale > 0.0) {
        return 1.0;
    }
    let e = scale.log2().floor().clamp(-125.0, 125.0) as i32;
    // floor(log2) may be off by one near a power of two; fix it by comparing exactly.
    let e = if 2f32.powi(e) > scale { e - 1 } else { e };
    let e = if 2f32.powi(e + 1) <= scale { e + 1 } else { e };
    2f32.powi(-e.clamp(-125, 125))
}

/// A lower bound on the smallest singular value of `m`'s linear part as the GPU applies it
/// (rounded to f32), less the f32 rounding of A's entries (σ moves by at most ‖ΔA‖₂ ≤ ‖ΔA‖_F ≤
/// 2⁻²⁴‖A‖_F; taken at four times that), and 0 where that leaves nothing (no pruning inside
/// that instance: still correct). The larger of two bounds: σ_min = √λ_min(AᵀA) from the
/// closed-form eigenvalues (less a slack for their f64 error), and 1 / ‖A⁻¹‖_F, which is valid
/// however ill-conditioned A is but loose by up to √3 (0.577 for the identity). The box pruning
/// inside an instance scales by this bound, so a loose one visits every box within 1/σ of the
/// best distance: at 0.577 a point deep inside a 100k-triangle sphere walked ~30× the boxes.
pub fn sigma_lower_bound(m: &DMat4) -> f32 {
    let a = DMat3::from_mat4(*m);
    let fro = |x: DMat3| {
        (x.x_axis.length_squared() + x.y_axis.length_squared() + x.z_axis.length_squared()).sqrt()
    };
    let det = a.determinant();
    if !(det.is_finite() && det != 0.0) {
        return 0.0;
    }
    let rounding = 4.0 * 2f64.powi(-24) * fro(a);
    let loose = 1.0 / fro(a.inverse());
    let s = loose.max(sigma_min_eig(a)) - rounding;
    if !(s.is_finite() && s > 0.0) {
        return 0.0;
    }
    (s * (1.0 - 2f64.powi(-20))) as f32
}

/// √λ_min(AᵀA) by the trigonometric closed form for a symmetric 3×3 matrix (Smith 1961), less
/// its error: near a repeated eigenvalue the arccosine loses half the digits, an error of at
/// most ~1e-8 λ_max, taken at 1e-7 λ_max. 0 where that leaves nothing.
fn sigma_min_eig(a: DMat3) -> f64 {
    let m = a.transpose() * a;
    let e = |r: usize, c: usize| m.col(c)[r];
    let p1 = e(0, 1).powi(2) + e(0, 2).powi(2) + e(1, 2).powi(2);
    let q = (e(0, 0) + e(1, 1) + e(2, 2)) / 3.0;
    let p2 = (e(0, 0) - q).powi(2) + (e(1, 1) - q).powi(2) + (e(2, 2) - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    let (min, max) = if p == 0.0 {
        (q, q)
    } else {
        let b = (m - DMat3::from_diagonal(glam::DVec3::splat(q))) * (1.0 / p);
        let phi = (b.determinant() / 2.0).clamp(-1.0, 1.0).acos() / 3.0;
        let third = 2.0 * std::f64::consts::PI / 3.0;
        (q + 2.0 * p * (phi + third).cos(), q + 2.0 * p * phi.cos())
    };
    let lo = min - 1e-7 * max;
    if lo > 0.0 {
        lo.sqrt()
    } else {
        0.0
    }
}

impl PointScene {
    /// The point-query side of `gpu`, which must be `scene` as uploaded (the same triangles,
    /// in the same order); with `signed`, the pseudo-normals too (112 bytes per flattened
    /// triangle, computed on the host: see [`super::normals`]).
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        gpu: &GpuScene,
        signed: bool,
    ) -> Result<PointScene> {
        let n = scene.triangle_count();
        // The flattened triangles the GpuScene's ids run over (two levels hold each mesh once).
        let flat = match gpu.two_level_host() {
            Some(two) => (two.instances().iter())
                .map(|i| i.first_id as usize + two.meshes()[i.mesh].geometry.triangle_count())
                .max()
                .unwrap_or(0),
            None => gpu.triangle_count() as usize,
        };
        if n != flat {
            return Err(Error::InvalidArgument(format!(
                "PointScene: the scene has {n} triangles but the GpuScene {flat}"
            )));
        }
        let b = scene.bounds();
        let coord_scale = b.min.abs().max(b.max.abs()).max_element() as f32;
        let coord_scale = if coord_scale.is_finite() {
            coord_scale
        } else {
            0.0
        };
        let normals = signed.then(|| {
            let g = scene.geometry();
            // Per instance id (a node's primitives together), its flattened triangles.
            let groups: Vec<_> = (scene.instance_ranges().into_iter())
                .map(|r| {
                    scene.first_triangle(r.start) as usize..scene.first_triangle(r.end) as usize
                })
                .collect();
            let pn = pseudo_normals(&g, &groups);
            debug_assert_eq!(pn.len(), n * NORMALS_PER_TRIANGLE);
            upload_bytes(
                device,
                queue,
                "tuvcast pseudo-normals",
                bytemuck::cast_slice(&pn),
            )
        });
        let inst: Vec<PointInstance> = match gpu.two_level_host() {
            Some(two) => (two.order().iter())
                .map(|&id| {
                    let w = two.instances()[id as usize].world;
                    let row = |r: usize| w.row(r).as_vec4().to_array();
                    PointInstance {
                        row0: row(0),
                        row1: row(1),
                        row2: row(2),
                        sigma: [sigma_lower_bound(&w), 0.0, 0.0, 0.0],
                    }
                })
                .collect(),
            None => vec![PointInstance::default()],
        };
        let instances = upload_bytes(
            device,
            queue,
            "tuvcast point instances",
            bytemuck::cast_slice(&inst),
        );
        Ok(PointScene {
            normals,
            instances,
            coord_scale,
            inv_scale: inv_power_of_two(coord_scale),
            triangles: gpu.triangle_count(),
            stamp: gpu.stamp(),
        })
    }

    /// Whether signed distances can be answered (the pseudo-normals were made).
    pub fn is_signed(&self) -> bool {
        self.normals.is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inv_power_of_two_brackets_the_scale() {
        for s in [1.0f32, 1.5, 2.0, 0.75, 1e-30, 3e30, 1e6, 0.999_999_9] {
            let k = inv_power_of_two(s);
            assert!(s * k >= 1.0 && s * k < 2.0, "{s}: {k}");
            assert_eq!(k.to_bits() & 0x007f_ffff, 0, "{s}: a power of two");
        }
        assert_eq!(inv_power_of_two(0.0), 1.0);
        assert_eq!(inv_power_of_two(f32::INFINITY), 1.0);
    }

    #[test]
    fn sigma_bounds_the_smallest_stretch() {
        let m = DMat4::from_scale(glam::DVec3::new(2.0, 0.5, 3.0));
        let s = sigma_lower_bound(&m) as f64;
        assert!(s <= 0.5 && s > 0.5 * (1.0 - 1e-5), "{s}");
        assert_eq!(
            sigma_lower_bound(&DMat4::from_scale(glam::DVec3::new(1.0, 0.0, 1.0))),
            0.0
        );
    }

    /// The bound is tight and below the true smallest singular value (by power iteration), on
    /// rotations, shears and near-singular maps; the identity gives 1 to within the f32
    /// rounding allowance, not the Frobenius bound's 0.577.
    #[test]
    fn sigma_is_tight_and_below_the_smallest_stretch() {
        use glam::{DQuat, DVec3};
        let ident = sigma_lower_bound(&DMat4::IDENTITY) as f64;
        assert!(ident <= 1.0 && ident > 1.0 - 1e-5, "{ident}");
        let maps = [
            DMat4::from_quat(DQuat::from_euler(glam::EulerRot::XYZ, 0.3, 1.1, -0.7)),
            DMat4::from_scale_rotation_translation(
                DVec3::new(3.0, 0.25, 1.5),
                DQuat::from_rotation_y(0.9),
                DVec3::new(5.0, -2.0, 1.0),
            ),
            DMat4::from_cols_array(&[
                1.0, 0.0, 0.0, 0.0, 0.8, 1.0, 0.0, 0.0, 0.3, -0.4, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
            ]),
            DMat4::from_scale(DVec3::new(1.0, 1.0, 1e-5)),
        ];
        for m in maps {
            let a = DMat3::from_mat4(m);
            // σ_min by power iteration on (AᵀA)⁻¹ (an independent route: its largest
            // eigenvalue is 1/σ_min²), run to convergence.
            let inv = (a.transpose() * a).inverse();
            let mut x = DVec3::new(0.3, -0.5, 0.8).normalize();
            for _ in 0..2000 {
                x = (inv * x).normalize();
            }
            let true_min = 1.0 / x.dot(inv * x).sqrt();
            let s = sigma_lower_bound(&m) as f64;
            assert!(s <= true_min, "{m:?}: {s} above the true {true_min}");
            // Tight but for the allowance for A's f32 rounding, 4·2⁻²⁴‖A‖_F (absolute).
            let fro =
                (a.x_axis.length_squared() + a.y_axis.length_squared() + a.z_axis.length_squared())
                    .sqrt();
            let allowance = 4.0 * 2f64.powi(-24) * fro;
            assert!(
                s >= true_min * (1.0 - 1e-5) - allowance,
                "{m:?}: {s} loose against {true_min}"
            );
        }
    }
}
