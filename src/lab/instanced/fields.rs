//! The recipes: fields of seeded, rotated, non-uniformly scaled (optionally mirrored) spheres,
//! under an identity or a nested parent transform, with one mesh or two meshes of which one
//! has two primitives; and the benches' 10,000- and 1,000-instance scenes.
//!
//! Lengths are in units of the sphere's radius (1) times `scale`: nothing else sets a
//! magnitude, so a scene built with `scale = 2^k` is the `scale = 1` scene scaled exactly.

use glam::{DQuat, DVec3};

use super::{Group, InstancedLayout, Trs};
use crate::procedural::{icosphere, uv_sphere_about, SplitMix64};
use crate::scene::Geometry;

/// Where the placements sit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Arrangement {
    /// A cube-shaped grid, 3 radii apart, with a little seeded jitter: neighbours never touch
    /// (the largest scale, 1.3, plus the jitter stays under half the spacing).
    Grid,
    /// Uniform in a cube holding about as many spheres as the grid: spheres overlap, so the
    /// nearest hit is often in another instance than the first one a ray enters.
    Random,
}

/// A field of spheres: `instances` placements of one sphere of about `triangles` triangles.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldSpec {
    pub instances: usize,
    /// About this many triangles per sphere (see [`sphere`]).
    pub triangles: usize,
    pub seed: u64,
    /// Uniform scale of the whole scene (applied to the parent transform); a power of two
    /// scales it exactly.
    pub scale: f64,
    pub arrangement: Arrangement,
    /// Every `mirror_every`-th placement (the last of each run of that many) has a negative x
    /// scale: a negative determinant. 0: none mirrors.
    pub mirror_every: usize,
}

impl FieldSpec {
    /// `instances` spheres of about `triangles` triangles on the grid, seed 1, scale 1, none
    /// mirrored.
    pub fn new(instances: usize, triangles: usize) -> FieldSpec {
        FieldSpec {
            instances,
            triangles,
            seed: 1,
            scale: 1.0,
            arrangement: Arrangement::Grid,
            mirror_every: 0,
        }
    }
}

crate::builder::with_fields!(FieldSpec {
    with_seed: seed: u64,
    with_scale: scale: f64,
    with_arrangement: arrangement: Arrangement,
    with_mirror_every: mirror_every: usize,
});

/// A unit sphere of about `triangles` triangles: the icosphere of `20·4^s` triangles where
/// one is within 10% (20,000 → 20,480; 82,000 → 81,920, which makes the 819M drawn
/// triangles for 10,000 instances), else the UV sphere of about that many
/// ([`uv_sphere_about`]).
pub fn sphere(triangles: usize) -> Geometry {
    let target = triangles.max(1) as f64;
    let near = (0..=9u32).find(|&s| ((20 * 4usize.pow(s)) as f64 / target - 1.0).abs() <= 0.1);
    match near {
        Some(s) => icosphere(s),
        None => uv_sphere_about(triangles),
    }
}

/// `[lo, hi)` from the generator.
fn uniform(rng: &mut SplitMix64, lo: f64, hi: f64) -> f64 {
    let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    lo + (hi - lo) * u
}

/// A uniformly distributed rotation (Shoemake's method from three uniforms).
fn rotation(rng: &mut SplitMix64) -> DQuat {
    let (u1, u2, u3) = (
        uniform(rng, 0.0, 1.0),
        uniform(rng, 0.0, std::f64::consts::TAU),
        uniform(rng, 0.0, std::f64::consts::TAU),
    );
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    DQuat::from_xyzw(a * u2.sin(), a * u2.cos(), b * u3.sin(), b * u3.cos())
}

/// The local transforms of `spec`'s placements (scale not yet applied: it goes on the
/// parent).
fn locals(spec: &FieldSpec) -> Vec<Trs> {
    const SPACING: f64 = 3.0;
    let mut rng = SplitMix64(spec.seed);
    let n = spec.instances;
    let side = (1..).find(|s: &usize| s.pow(3) >= n).unwrap_or(1);
    let half = (side as f64 - 1.0) / 2.0;
    (0..n)
        .map(|k| {
            let at = match spec.arrangement {
                Arrangement::Grid => {
                    let cell = DVec3::new(
                        (k % side) as f64,
                        (k / side % side) as f64,
                        (k / (side * side)) as f64,
                    );
                    let jitter = DVec3::new(
                        uniform(&mut rng, -0.15, 0.15),
                        uniform(&mut rng, -0.15, 0.15),
                        uniform(&mut rng, -0.15, 0.15),
                    );
                    (cell - half) * SPACING + jitter
                }
                Arrangement::Random => {
                    let h = SPACING * side as f64 / 2.0;
                    DVec3::new(
                        uniform(&mut rng, -h, h),
                        uniform(&mut rng, -h, h),
                        uniform(&mut rng, -h, h),
                    )
                }
            };
            let r = rotation(&mut rng);
            let mut s = DVec3::new(
                uniform(&mut rng, 0.6, 1.3),
                uniform(&mut rng, 0.6, 1.3),
                uniform(&mut rng, 0.6, 1.3),
            );
            if spec.mirror_every > 0 && k % spec.mirror_every == spec.mirror_every - 1 {
                s.x = -s.x;
            }
            Trs::new(at, r, s)
        })
        .collect()
}

/// `spec.instances` placements of one sphere ([`sphere`]) under the identity scaled by
/// `spec.scale`.
pub fn sphere_field(spec: &FieldSpec) -> InstancedLayout {
    InstancedLayout {
        meshes: vec![vec![sphere(spec.triangles)]],
        parent: Trs::IDENTITY.scaled(spec.scale),
        groups: vec![Group {
            mesh: 0,
            locals: locals(spec),
        }],
    }
}

/// [`sphere_field`] under a parent that rotates, scales non-uniformly (1.5, 0.75, 1.25) and
/// moves: world = parent × local, so rotated placements come out sheared, which a two-level
/// traversal must invert as a general affine map.
pub fn nested_field(spec: &FieldSpec) -> InstancedLayout {
    let parent = Trs::new(
        DVec3::new(4.0, -2.0, 3.0),
        DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7),
        DVec3::new(1.5, 0.75, 1.25),
    );
    InstancedLayout {
        parent: parent.scaled(spec.scale),
        ..sphere_field(spec)
    }
}

/// Two meshes over two subsets of the placements: the first half draw glTF mesh 0, of two
/// primitives (the sphere and a small icosphere "head" on top), so each of those placements
/// is two [`crate::Instance`] entries; the rest draw mesh 1, a squashed icosphere of a
/// quarter of the sphere's triangles.
pub fn shared_meshes(spec: &FieldSpec) -> InstancedLayout {
    let moved = |g: Geometry, by: glam::Vec3, scale: glam::Vec3| {
        let pos = g.positions.iter().map(|p| *p * scale + by).collect();
        Geometry::new(pos, g.triangles)
    };
    let head = moved(
        icosphere(1),
        glam::Vec3::new(0.0, 0.9, 0.0),
        glam::Vec3::splat(0.35),
    );
    let squashed = moved(
        sphere(spec.triangles / 4),
        glam::Vec3::ZERO,
        glam::Vec3::new(1.0, 0.5, 0.8),
    );
    let mut locals = locals(spec);
    let rest = locals.split_off(locals.len() / 2);
    InstancedLayout {
        meshes: vec![vec![sphere(spec.triangles), head], vec![squashed]],
        parent: Trs::IDENTITY.scaled(spec.scale),
        groups: vec![
            Group { mesh: 0, locals },
            Group {
                mesh: 1,
                locals: rest,
            },
        ],
    }
}

/// The headline scene: 10,000 placements of an 81,920-triangle icosphere on the grid
/// (819,200,000 drawn triangles, 81,920 held).
pub fn bench_10k() -> InstancedLayout {
    sphere_field(&FieldSpec::new(10_000, 82_000))
}

/// Triangles per sphere of [`bench_1k`]: 5,120 (an icosphere), so that its flattened form
/// (5.1M triangles) fits the default limits and lavapipe builds it in seconds, and the bench
/// can time flattened against two-level side by side. Other sizes:
/// `sphere_field(&FieldSpec::new(1_000, t))`.
pub const BENCH_1K_TRIANGLES: usize = 5_120;

/// 1,000 placements of a [`BENCH_1K_TRIANGLES`]-triangle sphere on the grid.
pub fn bench_1k() -> InstancedLayout {
    sphere_field(&FieldSpec::new(1_000, BENCH_1K_TRIANGLES))
}
