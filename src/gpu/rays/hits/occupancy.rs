//! Occupancy (inside/outside) of points: the count query on rays from each point.
//!
//! * **Parity**, for closed scenes ([`super::scene_is_closed`], [`super::geometry_is_closed`]):
//!   one ray from each point along [`PARITY_DIRECTION`], t in (0, inf); inside where it
//!   crosses the surface an odd number of times. With a watertight method every crossing is
//!   counted once, also through shared edges and vertices, so the parity is the point's
//!   (the generalised winding number's, for consistently oriented closed meshes that do not
//!   overlap; a point inside two overlapping closed meshes counts as outside, as a point
//!   inside an even number of nested shells does). Other methods may lose or double a
//!   crossing at an edge (count 0 or 2: see [`super`]), flipping the answer there.
//! * **Vote**, where the scene is not closed: the parity of `nsamples` rays (odd) along the
//!   fixed directions [`sample_directions`], and inside where most of them say so (Open3D's
//!   `compute_occupancy(nsamples)` does the same with random directions). For a surface with
//!   holes this is a heuristic: a point near a hole can go either way.
//!
//! A point on the surface itself (t = 0 is excluded) and a non-finite point (an invalid
//! ray, no hits) count as outside. The result says which method was used.

use super::HitCaster;
use crate::error::{Error, Result};
use crate::gpu::scene::GpuScene;
use crate::layout::RayDesc;

/// The parity ray's direction: fixed, so answers are reproducible, and away from the axes and
/// the diagonals, along which modelled meshes have most of their edges and vertices.
pub const PARITY_DIRECTION: [f32; 3] = [0.540_302_3, 0.653_643_6, 0.529_836_3];

/// How [`occupancy`] decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OccupancyMethod {
    /// One ray's crossing parity (the scene is closed).
    Parity,
    /// The majority of `nsamples` rays' parities (the scene is not closed).
    Vote { nsamples: u32 },
}

/// Per point, 1 inside and 0 outside, and how it was decided.
#[derive(Clone, Debug, PartialEq)]
pub struct Occupancy {
    pub inside: Vec<u8>,
    pub method: OccupancyMethod,
}

/// `n` unit directions spread over the sphere (a Fibonacci lattice, turned off the axes):
/// the vote's rays.
pub fn sample_directions(n: u32) -> Vec<[f32; 3]> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - (2.0 * i as f64 + 1.0) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * i as f64 + 0.5;
            // Tilted about x by an irrational angle, so that no direction lies in a
            // coordinate plane.
            let (y, z) = (r * phi.sin(), z);
            let (s, c) = 0.3f64.sin_cos();
            [r * phi.cos(), c * y - s * z, s * y + c * z].map(|x| x as f32)
        })
        .collect()
}

/// Inside/outside of `points` against `scene`: parity when `closed` (say so with
/// [`super::scene_is_closed`] or [`super::geometry_is_closed`] of what was uploaded), else a
/// vote of `nsamples` rays per point. `nsamples` must be odd (1 is allowed: one ray's
/// parity, which is what Open3D's default does).
pub fn occupancy(
    caster: &mut HitCaster,
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scene: &GpuScene,
    closed: bool,
    points: &[[f32; 3]],
    nsamples: u32,
) -> Result<Occupancy> {
    if nsamples % 2 == 0 {
        return Err(Error::InvalidArgument(format!(
            "occupancy: nsamples must be odd (a vote without ties), got {nsamples}"
        )));
    }
    let (dirs, method) = if closed {
        (vec![PARITY_DIRECTION], OccupancyMethod::Parity)
    } else {
        (
            sample_directions(nsamples),
            OccupancyMethod::Vote { nsamples },
        )
    };
    let k = dirs.len();
    // Points per query, so that one query's rays stay near 1 Mi.
    let per = ((1usize << 20) / k).max(1);
    let mut inside = Vec::with_capacity(points.len());
    for part in points.chunks(per) {
        let rays: Vec<RayDesc> = part
            .iter()
            .flat_map(|&origin| {
                dirs.iter().map(move |&dir| RayDesc {
                    origin,
                    t_min: 0.0,
                    dir,
                    t_max: f32::INFINITY,
                })
            })
            .collect();
        let counts = caster.count(device, queue, scene, &rays)?;
        inside.extend(counts.chunks(k).map(|c| {
            let odd = c.iter().filter(|&&n| n % 2 == 1).count();
            u8::from(2 * odd > k)
        }));
    }
    Ok(Occupancy { inside, method })
}
