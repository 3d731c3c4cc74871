//! The CPU mirror of the whole count pass (`shaders/cast_count.wgsl`): every triangle tested
//! against every ray with a method's mirror, keeping the nearest hit, the number of hits and
//! the number of non-finite results, as the GPU does.

use rayon::prelude::*;

use super::{Arith, DeviceArith, NativeFma, Plain, Tested, TriInput};
use crate::frame::MISS_ID;
use crate::lab::count::{CountOut, Ray32};
use crate::scene::Geometry;

/// The CPU mirror of `shaders/cast_count.wgsl` for `method` (a product method or a lab
/// candidate), rounding as `A` says.
pub fn count_cpu<A: Arith + Sync>(
    method: impl Into<Tested>,
    geom: &Geometry,
    rays: &[Ray32],
    t_min: f32,
    t_max: f32,
) -> Vec<CountOut> {
    let method = method.into();
    let data = method.data_method().precompute(geom);
    let k = method.data_method().vec4s_per_triangle();
    rays.par_iter()
        .map(|r| {
            let mut best = CountOut {
                t: t_max,
                id: MISS_ID,
                ..Default::default()
            };
            for i in 0..geom.triangle_count() {
                let [a, b, c] = geom.triangle(i);
                let tri = TriInput {
                    a,
                    b,
                    c,
                    mirrored: geom.mirrored.get(i).copied().unwrap_or(false),
                    data: if k == 0 { &[] } else { &data[k * i..k * i + k] },
                };
                let Some(h) = method.mirror::<A>(r.orig, r.dir, &tri) else {
                    continue;
                };
                if !(h.t.is_finite() && h.u.is_finite() && h.v.is_finite()) {
                    best.nonfinite += 1;
                    continue;
                }
                if h.t > t_min && h.t < t_max {
                    best.count += 1;
                    if h.t < best.t || (h.t == best.t && (i as u32) < best.id) {
                        (best.t, best.u, best.v, best.id) = (h.t, h.u, h.v, i as u32);
                    }
                }
            }
            best
        })
        .collect()
}

/// [`count_cpu`] for one rounding, as a plain function.
pub type CountCpu = fn(Tested, &Geometry, &[Ray32], f32, f32) -> Vec<CountOut>;

impl DeviceArith {
    /// [`count_cpu`] rounding as `self` says: the mirror a device's FMA probe chose.
    pub fn count_cpu(self) -> CountCpu {
        match self {
            DeviceArith::Plain => count_cpu::<Plain>,
            DeviceArith::NativeFma => count_cpu::<NativeFma>,
        }
    }
}
