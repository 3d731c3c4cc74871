//! `compute_occupancy`, and the occupancy sign of `compute_signed_distance`: the library's
//! [`tuvcast::occupancy`] (crossing parity of one ray for a closed scene, else a vote of
//! `nsamples` rays; [`tuvcast::OccupancyMethod`] says which).

use pyo3::prelude::*;
use tuvcast::{occupancy, Occupancy, OccupancyMethod};

use crate::errors::{to_py, value_error};
use crate::scene::Ready;

/// What decides for `nsamples` on this scene: `"parity"` (closed) or `"vote"`.
pub fn method_name(m: OccupancyMethod) -> &'static str {
    match m {
        OccupancyMethod::Parity => "parity",
        OccupancyMethod::Vote { .. } => "vote",
    }
}

/// `nsamples` as the library takes it: positive and odd (a vote without ties).
pub fn samples(nsamples: i64) -> PyResult<u32> {
    match u32::try_from(nsamples) {
        Ok(n) if n % 2 == 1 => Ok(n),
        _ => Err(value_error(format!(
            "nsamples must be a positive odd number (a vote without ties), got {nsamples}"
        ))),
    }
}

/// Inside (1) or outside (0) per point.
pub fn inside(ready: Ready<'_>, points: &[[f32; 3]], nsamples: u32) -> PyResult<Occupancy> {
    let closed = ready.up.closed(ready.scene);
    let (c, r, gpu) = ready.up.hits()?;
    occupancy(c, r.device(), r.queue(), gpu, closed, points, nsamples).map_err(to_py)
}

/// Which method [`inside`] uses for `nsamples` on this scene: the library's own choice, asked
/// with no points (nothing is cast).
pub fn would_use(ready: Ready<'_>, nsamples: u32) -> PyResult<OccupancyMethod> {
    Ok(inside(ready, &[], nsamples)?.method)
}
