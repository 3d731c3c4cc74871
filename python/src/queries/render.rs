//! `render` and `render_many`: one view through [`tuvcast::Renderer::render`], or many through
//! [`tuvcast::Renderer::render_many`] (one call, one scene binding, batches of views), read
//! back as the cast columns per pixel (`t_hit` along the unit-length ray), plus `z`, the
//! camera-space depth.

use pyo3::prelude::*;
use tuvcast::{Frame, RenderOptions};

use crate::errors::to_py;
use crate::queries::columns::HitColumns;
use crate::scene::Ready;

/// The columns of `frame` (with its `z` column), of leading shape `lead`.
fn columns(ready: &Ready<'_>, frame: Frame, lead: Vec<usize>) -> (HitColumns, Vec<f32>) {
    let uv = frame.uv.iter().flatten().copied().collect();
    let ids = ready.geometries.hit_ids(ready.scene, &frame.ids);
    (
        HitColumns {
            lead,
            t: frame.t,
            uv,
            normals: Vec::new(),
            ids,
        },
        frame.z,
    )
}

/// The frame of `camera`, `(height, width)`.
pub fn render(ready: Ready<'_>, camera: &tuvcast::Camera) -> PyResult<(HitColumns, Vec<f32>)> {
    let frame = ready
        .up
        .renderer
        .render(&ready.up.gpu, camera, &RenderOptions::default())
        .map_err(to_py)?;
    let lead = vec![frame.height as usize, frame.width as usize];
    Ok(columns(&ready, frame, lead))
}

/// The frames of `cameras`, stacked `(views, height, width)`.
pub fn render_many(
    ready: Ready<'_>,
    cameras: &[tuvcast::Camera],
) -> PyResult<(HitColumns, Vec<f32>)> {
    let stack = ready
        .up
        .renderer
        .render_many(&ready.up.gpu, cameras, &RenderOptions::default())
        .map_err(to_py)?;
    let lead = vec![
        stack.views as usize,
        stack.height as usize,
        stack.width() as usize,
    ];
    Ok(columns(&ready, stack.all, lead))
}
