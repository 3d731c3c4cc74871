//! Per-ray (or per-pixel) results as the dict Open3D returns: `t_hit`, `geometry_ids`,
//! `primitive_ids`, `primitive_uvs`, `primitive_normals`, and tuvcast's `instance_ids`, each
//! moved into numpy with the input's leading shape.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{shape_with, to_numpy};
use crate::geometry_ids::HitIds;

/// Nearest-hit columns for `lead`-shaped input. `normals` is empty where the query has none.
pub struct HitColumns {
    pub lead: Vec<usize>,
    pub t: Vec<f32>,
    pub uv: Vec<f32>,
    pub normals: Vec<f32>,
    pub ids: HitIds,
}

impl HitColumns {
    /// The dict, with `extra` (name, column of the leading shape) added.
    pub fn into_dict<'py>(
        self,
        py: Python<'py>,
        extra: Vec<(&str, Vec<f32>)>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let lead = self.lead;
        d.set_item("t_hit", to_numpy(py, lead.clone(), self.t))?;
        d.set_item(
            "geometry_ids",
            to_numpy(py, lead.clone(), self.ids.geometry),
        )?;
        d.set_item(
            "primitive_ids",
            to_numpy(py, lead.clone(), self.ids.primitive),
        )?;
        d.set_item(
            "primitive_uvs",
            to_numpy(py, shape_with(&lead, &[2]), self.uv),
        )?;
        if !self.normals.is_empty() {
            d.set_item(
                "primitive_normals",
                to_numpy(py, shape_with(&lead, &[3]), self.normals),
            )?;
        }
        d.set_item(
            "instance_ids",
            to_numpy(py, lead.clone(), self.ids.instance),
        )?;
        for (name, column) in extra {
            d.set_item(name, to_numpy(py, lead.clone(), column))?;
        }
        Ok(d)
    }
}
