//! Camera options shared by `render` (and `bench`), and how they pick a camera.
//!
//! Precedence: `--camera` (a glTF camera) or `--eye/--target` (look-at) place the camera;
//! `--intrinsics`, `--ortho` or `--vfov` choose the projection. With no option, the scene's
//! first glTF camera is used, or else an automatic camera that frames the scene's bounds.

use anyhow::{bail, Context, Result};
use clap::Args;
use glam::DVec3;
use tuvcast::{Camera, GltfProjection, Projection, Scene};

#[derive(Args, Debug, Clone, Default)]
pub struct CameraArgs {
    /// Image width in pixels.
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    /// Image height in pixels [default: 480, or the glTF camera's aspect ratio].
    #[arg(long)]
    pub height: Option<u32>,
    /// Look-at camera position, "X,Y,Z" (scene units).
    #[arg(long, value_parser = super::parse_vec3, allow_hyphen_values = true)]
    pub eye: Option<[f64; 3]>,
    /// Look-at target, "X,Y,Z" [default: the centre of the scene's bounds].
    #[arg(long, value_parser = super::parse_vec3, allow_hyphen_values = true)]
    pub target: Option<[f64; 3]>,
    /// Look-at up vector, "X,Y,Z".
    #[arg(long, value_parser = super::parse_vec3, allow_hyphen_values = true, default_value = "0,1,0")]
    pub up: [f64; 3],
    /// Vertical field of view in degrees [default: 45, or the glTF camera's].
    #[arg(long)]
    pub vfov: Option<f64>,
    /// Pinhole intrinsics "FX,FY,CX,CY" in pixels, OpenCV convention (pixel centres at integer
    /// coordinates; a centred principal point is ((W-1)/2, (H-1)/2)).
    #[arg(long, value_parser = super::parse_vec4, conflicts_with_all = ["vfov", "ortho"])]
    pub intrinsics: Option<[f64; 4]>,
    /// Orthographic camera: the view's full height in scene units (width follows the aspect).
    #[arg(long, conflicts_with = "vfov")]
    pub ortho: Option<f64>,
    /// A glTF camera of the scene, by index or name.
    #[arg(long, conflicts_with_all = ["eye", "target"])]
    pub camera: Option<String>,
}

impl CameraArgs {
    /// The camera these options describe for `scene`.
    pub fn resolve(&self, scene: &Scene) -> Result<Camera> {
        let chosen = match &self.camera {
            Some(key) => Some(scene.find_camera(key).with_context(|| {
                let names: Vec<String> = scene
                    .cameras()
                    .iter()
                    .enumerate()
                    .map(|(i, c)| format!("{i}: {}", c.name.as_deref().unwrap_or("(unnamed)")))
                    .collect();
                format!(
                    "no glTF camera {key:?} in the scene (it has {}: [{}])",
                    scene.cameras().len(),
                    names.join(", ")
                )
            })?),
            None if self.eye.is_none() && self.target.is_none() => scene.cameras().first(),
            None => None,
        };
        let width = self.width;
        let height = match (self.height, chosen.map(|c| c.projection)) {
            (Some(h), _) => h,
            (
                None,
                Some(GltfProjection::Perspective {
                    aspect_ratio: Some(a),
                    ..
                }),
            ) if a > 0.0 && a.is_finite() => ((width as f64 / a).round() as u32).max(1),
            _ => 480,
        };
        if width == 0 || height == 0 {
            bail!("image size {width}x{height}: width and height must be at least 1");
        }

        // Placement.
        let bounds = scene.bounds();
        let c2w = if let Some(c) = chosen {
            c.cam_to_world
        } else if let Some(eye) = self.eye {
            let target = self.target.map(DVec3::from_array).unwrap_or_else(|| {
                if bounds.is_empty() {
                    DVec3::ZERO
                } else {
                    bounds.center()
                }
            });
            tuvcast::look_at(DVec3::from_array(eye), target, DVec3::from_array(self.up))?
        } else if self.target.is_some() {
            bail!("--target needs --eye");
        } else {
            Camera::framing(&bounds, width, height)?.cam_to_world()
        };

        // Projection.
        let projection = if let Some([fx, fy, cx, cy]) = self.intrinsics {
            Projection::Perspective { fx, fy, cx, cy }
        } else if let Some(h) = self.ortho {
            Projection::Orthographic {
                width: h * width as f64 / height as f64,
                height: h,
            }
        } else if let Some(v) = self.vfov {
            if !(v.is_finite() && v > 0.0 && v < 180.0) {
                bail!("--vfov must be in (0, 180) degrees, got {v}");
            }
            Projection::from_vfov(width, height, v.to_radians())
        } else if let Some(c) = chosen {
            c.projection.fit(width, height)
        } else {
            Projection::from_vfov(width, height, 45f64.to_radians())
        };
        Ok(Camera::new(width, height, projection, c2w)?)
    }
}
