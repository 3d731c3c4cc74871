//! `compute_distance`, `compute_signed_distance` (pseudo-normal sign) and
//! `compute_closest_points`: the library's BVH point query ([`tuvcast::gpu::points`]:
//! the nearest triangle by the exact point–triangle distance, ties to the smaller id).

use pyo3::prelude::*;
use pyo3::types::PyDict;
use tuvcast::gpu::points::PointOut;

use crate::arrays::{shape_with, to_numpy, with_f32_rows};
use crate::errors::{to_py, value_error};
use crate::scene::Ready;

/// Query points of shape `(..., 3)`, float32, finite (as `tuvcast query` reads them: the
/// library gives a non-finite point NaN answers, which hides a bug upstream), with their
/// leading shape.
pub fn points(obj: &Bound<'_, PyAny>) -> PyResult<(Vec<usize>, Vec<[f32; 3]>)> {
    with_f32_rows(obj, "query_points", &[3], "(..., 3)", |lead, _, d| {
        if let Some(i) = d.iter().position(|x| !x.is_finite()) {
            return Err(value_error(format!(
                "query_points: point {} is not finite: {:?}",
                i / 3,
                &d[i / 3 * 3..i / 3 * 3 + 3]
            )));
        }
        let pts = d.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        Ok((lead.to_vec(), pts))
    })
}

/// The point query's answer for every point; `signed` also makes the signed distances.
pub fn query(ready: Ready<'_>, signed: bool, points: &[[f32; 3]]) -> PyResult<Vec<PointOut>> {
    let (q, ps, r, gpu) = ready.up.points(ready.scene, signed)?;
    q.run(r.device(), r.queue(), gpu, ps, points).map_err(to_py)
}

/// Open3D's `compute_closest_points` dict: `points`, `geometry_ids`, `primitive_ids`,
/// `primitive_uvs`, `primitive_normals`, plus `instance_ids`, of the points' leading shape.
pub fn closest_dict<'py>(
    py: Python<'py>,
    lead: Vec<usize>,
    out: &[PointOut],
    ids: crate::geometry_ids::HitIds,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let flat = |f: &dyn Fn(&PointOut) -> Vec<f32>| -> Vec<f32> { out.iter().flat_map(f).collect() };
    d.set_item(
        "points",
        to_numpy(py, shape_with(&lead, &[3]), flat(&|o| o.point.to_vec())),
    )?;
    d.set_item("geometry_ids", to_numpy(py, lead.clone(), ids.geometry))?;
    d.set_item("primitive_ids", to_numpy(py, lead.clone(), ids.primitive))?;
    d.set_item(
        "primitive_uvs",
        to_numpy(py, shape_with(&lead, &[2]), flat(&|o| vec![o.u, o.v])),
    )?;
    d.set_item(
        "primitive_normals",
        to_numpy(py, shape_with(&lead, &[3]), flat(&|o| o.normal.to_vec())),
    )?;
    d.set_item("instance_ids", to_numpy(py, lead, ids.instance))?;
    Ok(d)
}
