//! `test_occlusions`, `count_intersections` and `list_intersections`: beyond the first hit,
//! through the library's [`tuvcast::HitCaster`] (semantics in [`tuvcast::gpu::rays::hits`]:
//! a hit has `t_min < t < t_max`; with a watertight method each surface crossing counts once
//! across shared edges and vertices).

use pyo3::prelude::*;
use pyo3::types::PyDict;
use tuvcast::RayDesc;

use crate::arrays::{shape_with, to_numpy};
use crate::errors::{to_py, value_error};
use crate::scene::Ready;

/// The rays with Open3D's `tnear` and `tfar` of `test_occlusions` applied: for `(..., 6)`
/// rays they are the range; for `(..., 8)` rays the range is each ray's own, narrowed to them.
pub fn with_range(mut rays: Vec<RayDesc>, tnear: f32, tfar: f32) -> PyResult<Vec<RayDesc>> {
    if tnear.is_nan() || tfar.is_nan() || tnear == f32::INFINITY {
        return Err(value_error(format!(
            "tnear and tfar must not be NaN, and tnear not +inf: got tnear={tnear}, tfar={tfar}"
        )));
    }
    for r in &mut rays {
        r.t_min = r.t_min.max(tnear);
        r.t_max = r.t_max.min(tfar);
    }
    Ok(rays)
}

/// Per ray, whether anything lies in its range.
pub fn any(ready: Ready<'_>, rays: &[RayDesc]) -> PyResult<Vec<bool>> {
    let (c, r, gpu) = ready.up.hits()?;
    c.any(r.device(), r.queue(), gpu, rays).map_err(to_py)
}

/// Per ray, the crossings in its range, as Open3D's int32.
pub fn count(ready: Ready<'_>, rays: &[RayDesc]) -> PyResult<Vec<i32>> {
    let (c, r, gpu) = ready.up.hits()?;
    let counts = c.count(r.device(), r.queue(), gpu, rays).map_err(to_py)?;
    // A count is at most the scene's triangles, which a device holds far fewer than 2^31 of.
    Ok(counts
        .into_iter()
        .map(|n| n.min(i32::MAX as u32) as i32)
        .collect())
}

/// Every crossing of every ray, sorted per ray by (t, id): Open3D's flat columns.
pub struct ListColumns {
    pub ray_splits: Vec<u32>,
    pub ray_ids: Vec<u32>,
    pub t: Vec<f32>,
    pub uv: Vec<f32>,
    pub ids: crate::geometry_ids::HitIds,
}

pub fn list(ready: Ready<'_>, rays: &[RayDesc]) -> PyResult<ListColumns> {
    let (c, r, gpu) = ready.up.hits()?;
    let list = c.list(r.device(), r.queue(), gpu, rays).map_err(to_py)?;
    let ray_ids = (list.offsets.windows(2).enumerate())
        .flat_map(|(r, w)| std::iter::repeat_n(r as u32, (w[1] - w[0]) as usize))
        .collect();
    Ok(ListColumns {
        ids: ready.geometries.hit_ids(ready.scene, &list.ids),
        ray_ids,
        t: list.t,
        uv: list.uv.into_iter().flatten().collect(),
        ray_splits: list.offsets,
    })
}

impl ListColumns {
    /// Open3D's dict (its keys, flat arrays, `ray_ids` into the flattened rays), plus
    /// `instance_ids`.
    pub fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        let m = self.t.len();
        d.set_item(
            "ray_splits",
            to_numpy(py, vec![self.ray_splits.len()], self.ray_splits),
        )?;
        d.set_item("ray_ids", to_numpy(py, vec![m], self.ray_ids))?;
        d.set_item("t_hit", to_numpy(py, vec![m], self.t))?;
        d.set_item("geometry_ids", to_numpy(py, vec![m], self.ids.geometry))?;
        d.set_item("primitive_ids", to_numpy(py, vec![m], self.ids.primitive))?;
        d.set_item(
            "primitive_uvs",
            to_numpy(py, shape_with(&[m], &[2]), self.uv),
        )?;
        d.set_item("instance_ids", to_numpy(py, vec![m], self.ids.instance))?;
        Ok(d)
    }
}
