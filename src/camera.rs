//! Cameras and the rays they cast.
//!
//! Conventions (also in the README):
//! - Image rows run **top-down**: row 0 is the top of the picture; pixel `(col, row)` is stored
//!   at `row * width + col`.
//! - A primary ray passes through the **pixel centre**, `(col + 0.5, row + 0.5)` in continuous
//!   image coordinates whose origin is the top-left corner of the top-left pixel.
//! - Intrinsics follow **OpenCV**: `fx, fy, cx, cy` in pixels, with pixel centres at integer
//!   coordinates (so the centre of the top-left pixel is (0, 0) and a centred principal point is
//!   `((W−1)/2, (H−1)/2)`), x to the right, y down. The ray of pixel `(col, row)` has the
//!   OpenCV camera-space direction `((col − cx)/fx, (row − cy)/fy, 1)`.
//! - `cam_to_world` uses the **glTF** camera frame: +X right, +Y up, looking down −Z. The OpenCV
//!   frame (+X right, +Y down, +Z forward) is `cam_to_world * diag(1, −1, −1, 1)`.
//! - Depth comes in two kinds: `t`, the distance along the unit-length ray direction, and `z`,
//!   the camera-space depth along the optical axis (`z = t · dot(dir, forward)`; for an
//!   orthographic camera `z = t`, measured from the image plane).

use glam::{DMat3, DMat4, DVec3, Vec3};

use crate::bounds::Bounds;
use crate::error::{Error, Result};

/// How image coordinates map to rays, in the camera's own frame.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum Projection {
    /// A pinhole camera with OpenCV intrinsics, in pixels.
    Perspective { fx: f64, fy: f64, cx: f64, cy: f64 },
    /// Parallel rays along −Z; the full view is `width`×`height` scene units.
    Orthographic { width: f64, height: f64 },
}

impl Projection {
    /// A pinhole with square pixels, a vertical field of view (radians) and a centred
    /// principal point.
    pub fn from_vfov(width: u32, height: u32, vfov: f64) -> Projection {
        let fy = 0.5 * height as f64 / (0.5 * vfov).tan();
        Projection::Perspective {
            fx: fy,
            fy,
            cx: 0.5 * width as f64 - 0.5,
            cy: 0.5 * height as f64 - 0.5,
        }
    }
}

/// A camera fitted to an image: size, projection and placement.
///
/// The fields are private so that every camera has passed [`Camera::new`]'s checks (a size of
/// at least 1×1, finite positive intrinsics or view size, a finite invertible pose made rigid):
/// the ray generator the shaders evaluate is then finite. Build one with [`Camera::new`],
/// [`Camera::perspective_vfov`] or [`Camera::framing`], read it with the getters, and change
/// it with [`Camera::with_size`] or [`Camera::with_pose`], which check again.
///
/// ```compile_fail,E0451
/// // A camera of size 0 with NaN intrinsics cannot be written down...
/// let c = tuvcast::Camera {
///     width: 0,
///     height: 0,
///     projection: tuvcast::Projection::Orthographic { width: f64::NAN, height: 1.0 },
///     cam_to_world: glam::DMat4::ZERO,
/// };
/// ```
///
/// ```compile_fail,E0616
/// // ...nor made from a valid one.
/// let mut c = tuvcast::Camera::framing(&tuvcast::Bounds::EMPTY, 8, 8).unwrap();
/// c.width = 0;
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    width: u32,
    height: u32,
    projection: Projection,
    /// Camera-to-world, glTF frame (+X right, +Y up, −Z forward), rigid.
    cam_to_world: DMat4,
}

/// A ray in f64.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: DVec3,
    /// Unit length.
    pub dir: DVec3,
}

/// The affine ray generator the GPU evaluates in f32: for pixel `(col, row)`,
/// `origin = o0 + col·o_dx + row·o_dy`, `dir = normalize(d0 + col·d_dx + row·d_dy)`.
/// One form for both projections, so the shader has no camera branches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayGen {
    pub o0: Vec3,
    pub o_dx: Vec3,
    pub o_dy: Vec3,
    pub d0: Vec3,
    pub d_dx: Vec3,
    pub d_dy: Vec3,
    /// World-space unit optical axis, for camera-space z.
    pub forward: Vec3,
}

/// The rigid part of an affine transform: translation kept, scale and shear removed
/// (Gram–Schmidt on the x and y axes; z completes a right-handed frame, flipped where the input
/// mirrors so that −Z stays the input's viewing direction).
pub fn rigid_frame(m: DMat4) -> DMat4 {
    let m3 = DMat3::from_mat4(m);
    let x = m3.x_axis.normalize();
    let y = (m3.y_axis - x * x.dot(m3.y_axis)).normalize();
    let z = x.cross(y) * m3.z_axis.dot(x.cross(y)).signum();
    DMat4::from_cols(
        x.extend(0.0),
        y.extend(0.0),
        z.extend(0.0),
        m.w_axis.truncate().extend(1.0),
    )
}

/// Camera-to-world for a camera at `eye` looking at `target`, with `up` as the rough up.
pub fn look_at(eye: DVec3, target: DVec3, up: DVec3) -> Result<DMat4> {
    if !(eye.is_finite() && target.is_finite() && up.is_finite()) {
        return Err(Error::InvalidArgument(
            "look-at eye, target and up must be finite".into(),
        ));
    }
    let f = target - eye;
    // Relative to the larger of the two points, so that a scene in nanometres works like one
    // in kilometres; `== 0.0` covers eye = target = 0 (an exact zero, at any scale).
    if f.length() == 0.0 || f.length() <= 1e-12 * eye.length().max(target.length()) {
        return Err(Error::InvalidArgument(
            "look-at eye and target coincide: the view direction has zero length".into(),
        ));
    }
    if up.length() == 0.0 {
        return Err(Error::InvalidArgument(
            "look-at up vector has zero length".into(),
        ));
    }
    let f = f.normalize();
    let r = f.cross(up);
    if r.length() <= 1e-9 * up.length() {
        return Err(Error::InvalidArgument(
            "look-at up vector is parallel to the view direction".into(),
        ));
    }
    let r = r.normalize();
    let u = r.cross(f);
    Ok(DMat4::from_cols(
        r.extend(0.0),
        u.extend(0.0),
        (-f).extend(0.0),
        eye.extend(1.0),
    ))
}

fn check_size(width: u32, height: u32) -> Result<()> {
    if width == 0 || height == 0 {
        return Err(Error::InvalidArgument(format!(
            "image size {width}x{height}: width and height must be at least 1"
        )));
    }
    Ok(())
}

impl Camera {
    /// Checks the camera and builds it. Fails on a zero size, non-finite or non-positive
    /// parameters, or a cam-to-world that is not finite and invertible.
    pub fn new(
        width: u32,
        height: u32,
        projection: Projection,
        cam_to_world: DMat4,
    ) -> Result<Self> {
        check_size(width, height)?;
        match projection {
            Projection::Perspective { fx, fy, cx, cy } => {
                if !(fx.is_finite() && fy.is_finite() && cx.is_finite() && cy.is_finite()) {
                    return Err(Error::InvalidArgument(
                        "camera intrinsics must be finite".into(),
                    ));
                }
                if fx <= 0.0 || fy <= 0.0 {
                    return Err(Error::InvalidArgument(format!(
                        "focal lengths must be positive (fx = {fx}, fy = {fy})"
                    )));
                }
            }
            Projection::Orthographic { width, height } => {
                if !(width.is_finite() && height.is_finite() && width > 0.0 && height > 0.0) {
                    return Err(Error::InvalidArgument(format!(
                        "orthographic view size must be positive and finite ({width} x {height})"
                    )));
                }
            }
        }
        if !cam_to_world.is_finite() || cam_to_world.determinant().abs() < 1e-300 {
            return Err(Error::InvalidArgument(
                "camera-to-world must be finite and invertible".into(),
            ));
        }
        let rigid = rigid_frame(cam_to_world);
        Ok(Camera {
            width,
            height,
            projection,
            cam_to_world: rigid,
        })
    }

    /// A pinhole from a vertical field of view in degrees.
    pub fn perspective_vfov(
        width: u32,
        height: u32,
        vfov_deg: f64,
        cam_to_world: DMat4,
    ) -> Result<Self> {
        if !(vfov_deg.is_finite() && vfov_deg > 0.0 && vfov_deg < 180.0) {
            return Err(Error::InvalidArgument(format!(
                "vertical field of view must be in (0, 180) degrees, got {vfov_deg}"
            )));
        }
        check_size(width, height)?;
        Camera::new(
            width,
            height,
            Projection::from_vfov(width, height, vfov_deg.to_radians()),
            cam_to_world,
        )
    }

    /// An automatic camera that frames `bounds` from the front-right-above, 45° vertical fov.
    pub fn framing(bounds: &Bounds, width: u32, height: u32) -> Result<Self> {
        let vfov = 45f64;
        // Every length below is the bounds' own (or, for a single point, 1e-6 of its distance
        // from the origin), never a fixed magnitude: scaling the scene by 2^k scales the eye
        // by 2^k exactly, so the image does not change (tests/gpu/scale_sweep.rs).
        let (center, radius) = if bounds.is_empty() {
            (DVec3::ZERO, 1.0)
        } else {
            let c = bounds.center();
            let r = 0.5 * bounds.diagonal();
            let r = if r > 0.0 {
                r
            } else if c.length() > 0.0 {
                1e-6 * c.length()
            } else {
                1e-6
            };
            (c, r)
        };
        let aspect = width.max(1) as f64 / height.max(1) as f64;
        // Fit the bounding sphere in the narrower of the two fovs.
        let half_v = (0.5 * vfov).to_radians();
        let half_h = (half_v.tan() * aspect).atan();
        let dist = radius / half_v.min(half_h).sin() * 1.05;
        let dir = DVec3::new(0.55, 0.45, 1.0).normalize();
        let eye = center + dir * dist;
        let c2w = look_at(eye, center, DVec3::Y)?;
        Camera::perspective_vfov(width, height, vfov, c2w)
    }

    /// Image width in pixels (at least 1).
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Image height in pixels (at least 1).
    pub fn height(&self) -> u32 {
        self.height
    }
    /// The projection, in pixels (pinhole) or scene units (orthographic).
    pub fn projection(&self) -> Projection {
        self.projection
    }
    /// Camera-to-world, glTF frame (+X right, +Y up, −Z forward), rigid.
    pub fn cam_to_world(&self) -> DMat4 {
        self.cam_to_world
    }
    /// This camera with another pose, checked as by [`Camera::new`].
    pub fn with_pose(&self, cam_to_world: DMat4) -> Result<Camera> {
        Camera::new(self.width, self.height, self.projection, cam_to_world)
    }
    /// This camera's projection and pose at another image size, unscaled (intrinsics stay in
    /// the old pixels), checked as by [`Camera::new`].
    pub fn with_size(&self, width: u32, height: u32) -> Result<Camera> {
        Camera::new(width, height, self.projection, self.cam_to_world)
    }

    /// World-space unit optical axis.
    pub fn forward(&self) -> DVec3 {
        -self.cam_to_world.z_axis.truncate()
    }

    /// The f64 ray through continuous image point `(x, y)` (pixel centres at `col + 0.5`).
    pub fn ray_at(&self, x: f64, y: f64) -> Ray {
        let m = DMat3::from_mat4(self.cam_to_world);
        let eye = self.cam_to_world.w_axis.truncate();
        match self.projection {
            Projection::Perspective { fx, fy, cx, cy } => {
                let d = DVec3::new((x - 0.5 - cx) / fx, -(y - 0.5 - cy) / fy, -1.0);
                Ray {
                    origin: eye,
                    dir: (m * d).normalize(),
                }
            }
            Projection::Orthographic { width, height } => {
                let ox = (x / self.width as f64 - 0.5) * width;
                let oy = (0.5 - y / self.height as f64) * height;
                Ray {
                    origin: eye + m * DVec3::new(ox, oy, 0.0),
                    dir: self.forward(),
                }
            }
        }
    }

    /// The f64 ray of pixel `(col, row)`, through its centre.
    pub fn pixel_ray(&self, col: u32, row: u32) -> Ray {
        self.ray_at(col as f64 + 0.5, row as f64 + 0.5)
    }

    /// The affine generator the shader evaluates (see [`RayGen`]).
    pub fn ray_gen(&self) -> RayGen {
        let m = DMat3::from_mat4(self.cam_to_world);
        let eye = self.cam_to_world.w_axis.truncate();
        let fwd = self.forward();
        match self.projection {
            Projection::Perspective { fx, fy, cx, cy } => RayGen {
                o0: eye.as_vec3(),
                o_dx: Vec3::ZERO,
                o_dy: Vec3::ZERO,
                d0: (m * DVec3::new(-cx / fx, cy / fy, -1.0)).as_vec3(),
                d_dx: (m * DVec3::new(1.0 / fx, 0.0, 0.0)).as_vec3(),
                d_dy: (m * DVec3::new(0.0, -1.0 / fy, 0.0)).as_vec3(),
                forward: fwd.as_vec3(),
            },
            Projection::Orthographic { width, height } => {
                let sx = width / self.width as f64;
                let sy = height / self.height as f64;
                RayGen {
                    o0: (eye
                        + m * DVec3::new(
                            (0.5 / self.width as f64 - 0.5) * width,
                            (0.5 - 0.5 / self.height as f64) * height,
                            0.0,
                        ))
                    .as_vec3(),
                    o_dx: (m * DVec3::new(sx, 0.0, 0.0)).as_vec3(),
                    o_dy: (m * DVec3::new(0.0, -sy, 0.0)).as_vec3(),
                    d0: fwd.as_vec3(),
                    d_dx: Vec3::ZERO,
                    d_dy: Vec3::ZERO,
                    forward: fwd.as_vec3(),
                }
            }
        }
    }

    /// The 3×3 intrinsic matrix K in the OpenCV convention (row-major), for a pinhole camera.
    pub fn k_matrix(&self) -> Option<[[f64; 3]; 3]> {
        match self.projection {
            Projection::Perspective { fx, fy, cx, cy } => {
                Some([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])
            }
            Projection::Orthographic { .. } => None,
        }
    }

    /// Camera-to-world in the OpenCV frame (+X right, +Y down, +Z forward).
    pub fn cam_to_world_opencv(&self) -> DMat4 {
        self.cam_to_world * DMat4::from_diagonal(glam::DVec4::new(1.0, -1.0, -1.0, 1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn look_at_and_framing_have_no_fixed_length_scale() {
        // A camera a few picometres from its target is a camera (the floor was max(|eye|, 1)).
        let tiny = 2f64.powi(-40);
        assert!(look_at(DVec3::Z * tiny, DVec3::ZERO, DVec3::Y).is_ok());
        // Framing bounds scaled by 2^k scales the eye by 2^k exactly and keeps the rotation.
        let b = Bounds {
            min: DVec3::new(-1.0, -0.5, -2.0),
            max: DVec3::new(3.0, 1.0, 0.25),
        };
        let c0 = Camera::framing(&b, 64, 48).unwrap();
        for k in [-40, -10, 10, 40] {
            let s = 2f64.powi(k);
            let bk = Bounds {
                min: b.min * s,
                max: b.max * s,
            };
            let ck = Camera::framing(&bk, 64, 48).unwrap();
            assert_eq!(
                ck.cam_to_world.w_axis,
                c0.cam_to_world.w_axis * glam::DVec4::new(s, s, s, 1.0)
            );
            assert_eq!(
                DMat3::from_mat4(ck.cam_to_world),
                DMat3::from_mat4(c0.cam_to_world)
            );
        }
        // A single point is framed relative to its distance from the origin.
        let p = DVec3::new(tiny, 0.0, 0.0);
        let c = Camera::framing(&Bounds { min: p, max: p }, 64, 48).unwrap();
        let d = (c.cam_to_world.w_axis.truncate() - p).length();
        assert!(d > 0.0 && d < 1e-3 * tiny, "{d}");
    }
}
