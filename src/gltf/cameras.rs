//! A glTF camera placed by its node → [`SceneCamera`]: the projection as the file gives it,
//! checked, and the node's transform with its scale removed.

use ::gltf::json;
use glam::DMat4;

use super::Loader;
use crate::camera::rigid_frame;
use crate::error::Result;
use crate::scene::{GltfProjection, SceneCamera};

impl Loader<'_> {
    /// Camera `ci`, placed by node `ni` at `world`.
    pub(super) fn camera(
        &self,
        ci: usize,
        ni: usize,
        node: &json::Node,
        world: DMat4,
    ) -> Result<SceneCamera> {
        let cam = self
            .root
            .cameras
            .get(ci)
            .ok_or_else(|| self.bad(format!("node {ni}: camera {ci} does not exist")))?;
        let projection = match (&cam.perspective, &cam.orthographic) {
            (Some(p), _) => {
                let yfov = p.yfov as f64;
                if !(yfov.is_finite() && yfov > 0.0 && yfov < std::f64::consts::PI) {
                    return Err(self.bad(format!("camera {ci}: yfov {yfov} is not in (0, π)")));
                }
                GltfProjection::Perspective {
                    yfov,
                    aspect_ratio: p.aspect_ratio.map(f64::from),
                }
            }
            (None, Some(o)) => {
                let (xmag, ymag) = (o.xmag as f64, o.ymag as f64);
                if !(xmag.is_finite() && ymag.is_finite() && xmag != 0.0 && ymag != 0.0) {
                    return Err(self.bad(format!(
                        "camera {ci}: orthographic xmag/ymag ({xmag}, {ymag}) must be finite and non-zero"
                    )));
                }
                GltfProjection::Orthographic {
                    xmag: xmag.abs(),
                    ymag: ymag.abs(),
                }
            }
            (None, None) => {
                return Err(self.bad(format!("camera {ci}: neither perspective nor orthographic")))
            }
        };
        Ok(SceneCamera {
            camera: ci,
            node: ni,
            name: cam.name.clone().or_else(|| node.name.clone()),
            cam_to_world: rigid_frame(world),
            projection,
        })
    }
}
