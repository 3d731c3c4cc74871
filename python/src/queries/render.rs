//! `render`: one view through [`tuvcast::Renderer::render`] (the image path), read back as
//! the cast columns per pixel (`t_hit` along the unit-length ray), plus `z`, the camera-space
//! depth.

use pyo3::prelude::*;
use tuvcast::RenderOptions;

use crate::errors::to_py;
use crate::queries::columns::HitColumns;
use crate::scene::Ready;

/// The frame of `camera`, with its `z` column.
pub fn render(ready: Ready<'_>, camera: &tuvcast::Camera) -> PyResult<(HitColumns, Vec<f32>)> {
    let frame = ready
        .up
        .renderer
        .render(&ready.up.gpu, camera, &RenderOptions::default())
        .map_err(to_py)?;
    let lead = vec![frame.height as usize, frame.width as usize];
    let uv = frame.uv.iter().flatten().copied().collect();
    let ids = ready.geometries.hit_ids(ready.scene, &frame.ids);
    Ok((
        HitColumns {
            lead,
            t: frame.t,
            uv,
            normals: Vec::new(),
            ids,
        },
        frame.z,
    ))
}
