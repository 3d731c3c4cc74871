//! `cast_rays`: the nearest hit per ray, through [`tuvcast::Renderer::cast_rays`] (the
//! ray-batch path, semantics in [`tuvcast::gpu::rays`]).

use pyo3::prelude::*;
use tuvcast::RayDesc;

use crate::arrays::with_f32_rows;
use crate::errors::{to_py, value_error};
use crate::queries::columns::HitColumns;
use crate::scene::Ready;

/// Rays of shape `(..., 6)` (Open3D's `ox, oy, oz, dx, dy, dz`; t in `(0, inf)`) or
/// `(..., 8)` (`..., t_min, t_max`, as `tuvcast rays` reads), float32, with their leading
/// shape. Non-finite origins and directions, and NaN or +inf `t_min` and NaN `t_max`, are
/// refused: the library would report them as invalid rays (misses), which hides a bug in the
/// caller's ray generation. A zero direction stays a miss, as in Open3D.
pub fn rays(obj: &Bound<'_, PyAny>) -> PyResult<(Vec<usize>, Vec<RayDesc>)> {
    with_f32_rows(
        obj,
        "rays",
        &[6, 8],
        "(..., 6) or (..., 8)",
        |lead, cols, d| {
            let mut out = Vec::with_capacity(d.len() / cols);
            for (i, r) in d.chunks_exact(cols).enumerate() {
                let (t_min, t_max) = if cols == 8 {
                    (r[6], r[7])
                } else {
                    (0.0, f32::INFINITY)
                };
                if !r[..6].iter().all(|x| x.is_finite())
                    || t_max.is_nan()
                    || t_min.is_nan()
                    || t_min == f32::INFINITY
                {
                    return Err(value_error(format!(
                        "rays: ray {i} is not finite: {r:?} (origin and direction must be \
                     finite, t_min finite or -inf, t_max not NaN)"
                    )));
                }
                out.push(RayDesc {
                    origin: [r[0], r[1], r[2]],
                    dir: [r[3], r[4], r[5]],
                    t_min,
                    t_max,
                });
            }
            Ok((lead.to_vec(), out))
        },
    )
}

/// The nearest hit of each ray.
pub fn cast(ready: Ready<'_>, lead: Vec<usize>, rays: &[RayDesc]) -> PyResult<HitColumns> {
    let res = ready
        .up
        .renderer
        .cast_rays(&ready.up.gpu, rays)
        .map_err(to_py)?;
    let n = res.hits.len();
    let (mut t, mut uv, mut normals, mut ids) = (
        Vec::with_capacity(n),
        Vec::with_capacity(2 * n),
        Vec::with_capacity(3 * n),
        Vec::with_capacity(n),
    );
    for h in &res.hits {
        t.push(h.t);
        uv.extend([h.u, h.v]);
        normals.extend(h.normal);
        ids.push(h.id);
    }
    Ok(HitColumns {
        lead,
        t,
        uv,
        normals,
        ids: ready.geometries.hit_ids(ready.scene, &ids),
    })
}
