//! Cameras: `tuvcast.Camera` for `render`, and the rays of `create_rays_pinhole` in Open3D's
//! two forms. Both build a library [`tuvcast::Camera`] and take its f64 pixel rays
//! ([`tuvcast::Camera::pixel_ray`]), so a render and a cast of these rays see the same rays.
//!
//! Open3D's conventions, which the rays keep so that its users get the same rays:
//! - `intrinsic_matrix` puts pixel centres at `col + 0.5` (a centred principal point is
//!   `(W/2, H/2)`); tuvcast's OpenCV `cx` is Open3D's minus 0.5.
//! - `extrinsic_matrix` is world-to-camera in the OpenCV frame (+X right, +Y down, +Z ahead).
//! - The fov form takes the *horizontal* field of view, and its image is turned by 180° about
//!   the view axis against a look-at camera with that `up` (Open3D's own rays: top-left
//!   pixel looks down-right). [`Camera.look_at`] is tuvcast's upright camera instead.
//! - Directions are scaled so that their component along the optical axis is 1, so `t_hit`
//!   of these rays is the camera-space depth `z`.

use glam::{DMat4, DVec3, DVec4};
use pyo3::prelude::*;
use tuvcast::{Camera as LibCamera, Projection};

use crate::arrays::{f64_fixed, to_numpy};
use crate::errors::{to_py, value_error};

/// How a camera is placed and projected, before its image size is known.
#[derive(Clone, Copy, Debug)]
enum Form {
    /// tuvcast's look-at: vertical fov in degrees, upright image.
    LookAt {
        eye: DVec3,
        center: DVec3,
        up: DVec3,
        vfov_deg: f64,
    },
    /// Open3D's matrices: K (row-major) and world-to-camera (OpenCV frame).
    Matrices { k: [f64; 9], world_to_cam: DMat4 },
    /// Open3D's fov form: horizontal fov in degrees, turned by 180°.
    Open3dFov {
        eye: DVec3,
        center: DVec3,
        up: DVec3,
        hfov_deg: f64,
    },
}

impl Form {
    fn build(&self, width: u32, height: u32) -> tuvcast::Result<LibCamera> {
        match *self {
            Form::LookAt {
                eye,
                center,
                up,
                vfov_deg,
            } => LibCamera::perspective_vfov(
                width,
                height,
                vfov_deg,
                tuvcast::look_at(eye, center, up)?,
            ),
            Form::Matrices { k, world_to_cam } => {
                let projection = Projection::Perspective {
                    fx: k[0],
                    fy: k[4],
                    cx: k[2] - 0.5,
                    cy: k[5] - 0.5,
                };
                let flip = DMat4::from_diagonal(DVec4::new(1.0, -1.0, -1.0, 1.0));
                LibCamera::new(width, height, projection, world_to_cam.inverse() * flip)
            }
            Form::Open3dFov {
                eye,
                center,
                up,
                hfov_deg,
            } => {
                if !(hfov_deg.is_finite() && hfov_deg > 0.0 && hfov_deg < 180.0) {
                    return Err(tuvcast::Error::InvalidArgument(format!(
                        "horizontal field of view must be in (0, 180) degrees, got {hfov_deg}"
                    )));
                }
                let f = 0.5 * width as f64 / (0.5 * hfov_deg.to_radians()).tan();
                let projection = Projection::Perspective {
                    fx: f,
                    fy: f,
                    cx: 0.5 * width as f64 - 0.5,
                    cy: 0.5 * height as f64 - 0.5,
                };
                let turn = DMat4::from_diagonal(DVec4::new(-1.0, -1.0, 1.0, 1.0));
                let pose = tuvcast::look_at(eye, center, up)? * turn;
                LibCamera::new(width, height, projection, pose)
            }
        }
    }
}

fn vec3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<DVec3> {
    let v = f64_fixed(obj, name, &[3])?;
    Ok(DVec3::new(v[0], v[1], v[2]))
}

fn matrices(intrinsic: &Bound<'_, PyAny>, extrinsic: &Bound<'_, PyAny>) -> PyResult<Form> {
    let k: [f64; 9] = f64_fixed(intrinsic, "intrinsic_matrix", &[3, 3])?
        .try_into()
        .expect("checked to be 3x3");
    if k[1] != 0.0 || k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0 {
        return Err(value_error(format!(
            "intrinsic_matrix must be [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] (no skew), got {k:?}"
        )));
    }
    let e = f64_fixed(extrinsic, "extrinsic_matrix", &[4, 4])?;
    let mut cols = [0.0; 16];
    cols.copy_from_slice(&e);
    // Row-major in, glam is column-major.
    let world_to_cam = DMat4::from_cols_array(&cols).transpose();
    Ok(Form::Matrices { k, world_to_cam })
}

/// A camera for `RaycastingScene.render`: placement and projection; the image size is
/// `render`'s.
#[pyclass(module = "tuvcast._tuvcast", frozen)]
#[derive(Clone)]
pub struct Camera {
    form: Form,
}

impl Camera {
    pub fn build(&self, width: u32, height: u32) -> PyResult<LibCamera> {
        self.form.build(width, height).map_err(to_py)
    }
}

#[pymethods]
impl Camera {
    /// A pinhole at `eye` looking at `center`, `up` pointing up in the image, with a vertical
    /// field of view of `fov_deg` degrees (as `tuvcast render --eye --target --up --vfov`).
    #[staticmethod]
    #[pyo3(signature = (eye, center, up=None, fov_deg=45.0))]
    fn look_at(
        eye: &Bound<'_, PyAny>,
        center: &Bound<'_, PyAny>,
        up: Option<&Bound<'_, PyAny>>,
        fov_deg: f64,
    ) -> PyResult<Camera> {
        let up = match up {
            Some(u) => vec3(u, "up")?,
            None => DVec3::Y,
        };
        let form = Form::LookAt {
            eye: vec3(eye, "eye")?,
            center: vec3(center, "center")?,
            up,
            vfov_deg: fov_deg,
        };
        // Checked now (with a 1×1 image), so a bad camera fails where it is made.
        form.build(1, 1).map_err(to_py)?;
        Ok(Camera { form })
    }

    /// A pinhole from Open3D's matrices: `intrinsic_matrix` (3×3, pixel centres at
    /// `col + 0.5`) and `extrinsic_matrix` (4×4 world-to-camera, OpenCV frame), as
    /// `create_rays_pinhole` takes them: a render sees the rays that function makes.
    #[staticmethod]
    fn from_matrices(
        intrinsic_matrix: &Bound<'_, PyAny>,
        extrinsic_matrix: &Bound<'_, PyAny>,
    ) -> PyResult<Camera> {
        let form = matrices(intrinsic_matrix, extrinsic_matrix)?;
        form.build(1, 1).map_err(to_py)?;
        Ok(Camera { form })
    }

    fn __repr__(&self) -> String {
        format!("tuvcast.Camera({:?})", self.form)
    }
}

/// The `(height, width, 6)` float32 rays of `camera` at that size, directions scaled to a
/// unit component along the optical axis.
fn pinhole_rays<'py>(
    py: Python<'py>,
    form: Form,
    width: u32,
    height: u32,
) -> PyResult<Bound<'py, numpy::PyArrayDyn<f32>>> {
    let cam = form.build(width, height).map_err(to_py)?;
    let forward = cam.forward();
    let mut out = Vec::with_capacity(width as usize * height as usize * 6);
    for row in 0..height {
        for col in 0..width {
            let r = cam.pixel_ray(col, row);
            let d = r.dir / r.dir.dot(forward);
            out.extend([r.origin.x, r.origin.y, r.origin.z, d.x, d.y, d.z].map(|x| x as f32));
        }
    }
    Ok(to_numpy(py, vec![height as usize, width as usize, 6], out))
}

/// Open3D's `create_rays_pinhole(intrinsic_matrix, extrinsic_matrix, width_px, height_px)`.
#[pyfunction]
pub fn rays_from_matrices<'py>(
    py: Python<'py>,
    intrinsic_matrix: &Bound<'py, PyAny>,
    extrinsic_matrix: &Bound<'py, PyAny>,
    width_px: u32,
    height_px: u32,
) -> PyResult<Bound<'py, numpy::PyArrayDyn<f32>>> {
    let form = matrices(intrinsic_matrix, extrinsic_matrix)?;
    pinhole_rays(py, form, width_px, height_px)
}

/// Open3D's `create_rays_pinhole(fov_deg, center, eye, up, width_px, height_px)`.
#[pyfunction]
pub fn rays_from_fov<'py>(
    py: Python<'py>,
    fov_deg: f64,
    center: &Bound<'py, PyAny>,
    eye: &Bound<'py, PyAny>,
    up: &Bound<'py, PyAny>,
    width_px: u32,
    height_px: u32,
) -> PyResult<Bound<'py, numpy::PyArrayDyn<f32>>> {
    let form = Form::Open3dFov {
        eye: vec3(eye, "eye")?,
        center: vec3(center, "center")?,
        up: vec3(up, "up")?,
        hfov_deg: fov_deg,
    };
    pinhole_rays(py, form, width_px, height_px)
}
