//! The crossover sweep of `tuvcast bench instancing`, for `Accel::Auto`'s
//! `AUTO_TWO_LEVEL_CROSSOVERS` (one per mesh size): fields of spheres on a grid framed by the camera
//! ([`sphere_field`]), for each mesh size every instance count 1, 2, 4, … up to `--sweep-max-
//! instances`, timed flat and in two levels side by side ([`super::instancing_speed::pair`]).
//! A field draws its one mesh `n` times, so its drawn/held triangle ratio is `n`.
//!
//! [`crossover`] reads the answer off one mesh size's rows: the smallest repeat from which,
//! at every larger measured count too, two levels are no slower than flat within the noise
//! (the lower end of the paired ratio's 95 % interval at most 1). [`min_repeat`] takes the
//! largest over mesh sizes (the repeat from which two levels pay for every size measured), or
//! none where some size never gets there.

use anyhow::Result;
use tuvcast::lab::instanced::{sphere_field, FieldSpec};
use tuvcast::GpuContext;

use super::instancing_speed::{pair, Pair};

/// The sweep's parameters, as recorded in the JSON.
#[derive(serde::Serialize, Clone, Debug)]
pub struct SweepSpec {
    /// About this many triangles per sphere ([`tuvcast::lab::instanced::sphere`]).
    pub meshes: Vec<usize>,
    pub max_instances: usize,
    /// Flat is measured only up to this many drawn triangles (its host build is what makes a
    /// sweep slow); past it the row is two-level only.
    pub max_flat_drawn: usize,
    pub width: u32,
    pub height: u32,
    pub rounds: usize,
}

/// One mesh size's rows and where two levels catch up.
#[derive(serde::Serialize, Clone, Debug)]
pub struct MeshSweep {
    /// Triangles of the mesh as built (the sphere's exact count).
    pub mesh_triangles: usize,
    pub rows: Vec<Pair>,
    /// [`crossover`] of the rows.
    pub crossover: Option<usize>,
}

#[derive(serde::Serialize, Clone, Debug)]
pub struct Sweep {
    pub spec: SweepSpec,
    pub meshes: Vec<MeshSweep>,
    /// [`min_repeat`] of the meshes: the repeat from which two levels pay for every size
    /// measured (`auto` interpolates the per-size crossovers instead).
    pub min_repeat: Option<f64>,
}

/// Whether two levels are no slower than flat within the noise in `p`: the paired ratio's
/// interval reaches 1 or below. `None` where flat was not measured.
pub fn no_slower(p: &Pair) -> Option<bool> {
    p.ratio.as_ref().map(|r| r.ci95_lo <= 1.0)
}

/// The smallest instance count (= drawn/held ratio) of `rows` from which every row with flat
/// measured has two levels [`no_slower`]; `None` where the last such row does not.
pub fn crossover(rows: &[Pair]) -> Option<usize> {
    let measured: Vec<&Pair> = rows.iter().filter(|p| p.ratio.is_some()).collect();
    let tail = measured
        .iter()
        .rev()
        .take_while(|p| no_slower(p) == Some(true))
        .count();
    (tail > 0).then(|| measured[measured.len() - tail].instances)
}

/// The largest crossover over `meshes`, or `None` where one has none.
pub fn min_repeat(meshes: &[MeshSweep]) -> Option<f64> {
    let all: Option<Vec<usize>> = meshes.iter().map(|m| m.crossover).collect();
    all?.into_iter().max().map(|n| n as f64)
}

pub fn run(ctx: &GpuContext, spec: &SweepSpec) -> Result<Sweep> {
    let mut meshes = Vec::new();
    for &tris in &spec.meshes {
        let mut rows = Vec::new();
        let mut mesh_triangles = 0;
        let counts = std::iter::successors(Some(1usize), |n| n.checked_mul(2))
            .take_while(|&n| n <= spec.max_instances.max(1));
        for n in counts {
            let layout = sphere_field(&FieldSpec::new(n, tris));
            mesh_triangles = layout.held_triangles();
            let scene = layout.scene()?;
            let camera = layout.camera(spec.width, spec.height)?;
            let drawn = layout.drawn_triangles();
            let fits = if drawn <= spec.max_flat_drawn as u64 {
                Ok(())
            } else {
                Err(format!(
                    "not measured: {drawn} drawn triangles, above the sweep's --sweep-max-flat-drawn {}",
                    spec.max_flat_drawn
                ))
            };
            let name = format!("field {n} x {mesh_triangles}");
            rows.push(pair(ctx, &name, &scene, &camera, spec.rounds, fits, false)?.0);
        }
        meshes.push(MeshSweep {
            mesh_triangles,
            crossover: crossover(&rows),
            rows,
        });
    }
    Ok(Sweep {
        spec: spec.clone(),
        min_repeat: min_repeat(&meshes),
        meshes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::bench::candidates::Spread;
    use crate::cli::bench::instancing_speed::Timed;

    fn row(n: usize, lo: Option<f64>) -> Pair {
        let t = Timed {
            accel: "two-level",
            kernel_ms: Spread::default(),
            upload_ms: 0.0,
            gpu_bytes: 0,
            complete: true,
        };
        Pair {
            scene: String::new(),
            instances: n,
            held_triangles: 1,
            drawn_triangles: n,
            width: 1,
            height: 1,
            timestamps: true,
            flat: None,
            flat_plain: None,
            flat_refused: None,
            two_level: t,
            ratio: lo.map(|l| Spread {
                ci95_lo: l,
                ..Spread::default()
            }),
            ratio_to_flat_plain: None,
        }
    }

    #[test]
    fn crossover_is_where_two_levels_stay_no_slower() {
        let rows = [
            row(1, Some(1.2)),
            row(2, Some(0.99)),
            row(4, Some(1.05)),
            row(8, Some(1.0)),
            row(16, Some(0.7)),
            row(32, None),
        ];
        // 2 is no slower, but 4 is slower again: the crossover is 8. Unmeasured rows are
        // skipped.
        assert_eq!(crossover(&rows), Some(8));
        assert_eq!(crossover(&rows[..3]), None);
        assert_eq!(crossover(&[]), None);
        let m = |c| MeshSweep {
            mesh_triangles: 1,
            rows: Vec::new(),
            crossover: c,
        };
        assert_eq!(min_repeat(&[m(Some(8)), m(Some(32))]), Some(32.0));
        assert_eq!(min_repeat(&[m(Some(8)), m(None)]), None);
    }
}
