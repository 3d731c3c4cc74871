//! `tuvcast query SCENE POINTS.npy (--occupancy | --distance | --signed-distance | --closest)
//! -o OUT.npy`: per-point queries (see docs/query.md and [`tuvcast::gpu::points`]).
//!
//! Input: `float32`, shape `(N, 3)`, finite. Output, written together and atomically
//! ([`tuvcast::io::AtomicSet`]): `OUT.npy`, `float32 (N,)` (distances) or `float32 (N, 3)`
//! (closest points), and `OUT_ids.npy` (the same stem with `_ids`), `uint32 (N,)`: the closest
//! triangle's id, `4294967295` where none (an empty scene).

use std::path::PathBuf;

use anyhow::{bail, Context as _, Result};
use clap::{ArgGroup, Args};
use tuvcast::gpu::points::{PointQuery, PointScene, SignMode};
use tuvcast::gpu::rays::hits::scene_is_closed;
use tuvcast::io::{self, AtomicSet, NpyData};
use tuvcast::{
    occupancy, Accel, GpuContext, GpuScene, HitCaster, Method, Occupancy, OccupancyMethod,
    RayCasterOptions, UploadOptions,
};

#[derive(Args, Debug, Clone)]
#[command(group(ArgGroup::new("what").required(true).args(["occupancy", "distance", "signed_distance", "closest"])))]
pub struct QueryArgs {
    /// The glTF file (.gltf or .glb).
    pub scene: PathBuf,
    /// Points: float32 .npy of shape (N, 3), finite.
    pub points: PathBuf,
    /// Inside (1) or outside (0) per point, uint8 (N,), by crossing parity.
    #[arg(long)]
    pub occupancy: bool,
    /// Unsigned distance to the surface, float32 (N,).
    #[arg(long)]
    pub distance: bool,
    /// Signed distance (negative inside), float32 (N,); the sign from `--sign`.
    #[arg(long)]
    pub signed_distance: bool,
    /// The closest point of the surface, float32 (N, 3).
    #[arg(long)]
    pub closest: bool,
    /// Where the signed distance's sign comes from: pseudo-normal (the closest feature's
    /// angle-weighted pseudo-normal; exact for closed manifold meshes) or occupancy (crossing
    /// parity).
    #[arg(long, default_value = "pseudo-normal", value_parser = parse_sign)]
    pub sign: SignMode,
    /// Output .npy; the closest triangles' ids go to <stem>_ids.npy next to it.
    #[arg(short, long, default_value = "query.npy")]
    pub out: PathBuf,
    /// Which glTF scene to load [default: the file's default scene].
    #[arg(long = "scene", value_name = "N")]
    pub scene_index: Option<usize>,
    /// Acceleration, as for `tuvcast render` (none, bvh or flat, two-level, auto).
    #[arg(long, default_value = "auto", value_parser = super::render::parse_accel)]
    pub accel: Accel,
    /// Rays per point for occupancy where the scene is not closed (odd): the majority of their
    /// crossing parities. A closed scene takes one ray's parity, which is exact.
    #[arg(long, default_value_t = 5)]
    pub nsamples: u32,
}

fn parse_sign(s: &str) -> Result<SignMode, String> {
    SignMode::from_name(s).ok_or_else(|| format!("unknown sign {s:?}: pseudo-normal or occupancy"))
}

/// Reads an (N, 3) float32 array of finite points.
pub fn read_points(path: &std::path::Path) -> Result<Vec<[f32; 3]>> {
    let arr = io::read_npy(path)?;
    if !matches!(arr.shape.as_slice(), [_, 3]) {
        bail!(
            "{}: points must have shape (N, 3), got {:?}",
            path.display(),
            arr.shape
        );
    }
    let NpyData::F32(v) = arr.data else {
        bail!(
            "{}: points must be float32, got {}",
            path.display(),
            arr.data.dtype_name()
        );
    };
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        bail!(
            "{}: point {} is not finite ({:?})",
            path.display(),
            i / 3,
            &v[i / 3 * 3..i / 3 * 3 + 3]
        );
    }
    Ok(v.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect())
}

pub fn run(a: &QueryArgs) -> Result<()> {
    if a.out.extension().and_then(|e| e.to_str()) != Some("npy") {
        bail!("--out must name a .npy file, got {}", a.out.display());
    }
    if a.nsamples % 2 == 0 {
        bail!(
            "--nsamples must be odd (a vote without ties), got {}",
            a.nsamples
        );
    }
    let points = read_points(&a.points)?;
    let (scene, _) = super::load_scene(Some(&a.scene), a.scene_index)?;
    let ctx = GpuContext::new()?;
    let up = UploadOptions::with_accel(a.accel);
    // Crossing parity needs each crossing counted once: the watertight method (docs/rays.md).
    // It precomputes nothing per triangle, so the point query pays nothing for it.
    let method = Method::Watertight;
    let gpu = GpuScene::upload_scene(&ctx.device, &ctx.queue, &scene, &up, method)?;
    let parity = a.occupancy || (a.signed_distance && a.sign == SignMode::Occupancy);
    let inside = if parity {
        let mut hc = HitCaster::new(RayCasterOptions::default().with_method(method))?;
        let closed = scene_is_closed(&scene);
        Some(occupancy(
            &mut hc,
            &ctx.device,
            &ctx.queue,
            &gpu,
            closed,
            &points,
            a.nsamples,
        )?)
    } else {
        None
    };
    if let (true, Some(occ)) = (a.occupancy, &inside) {
        return write_occupancy(a, occ, gpu.accel().name());
    }
    let pseudo = a.signed_distance && a.sign == SignMode::PseudoNormal;
    let ps = PointScene::new(&ctx.device, &ctx.queue, &scene, &gpu, pseudo)?;
    let mut q = PointQuery::new(&ctx.device, RayCasterOptions::default().with_method(method))?;
    let mut res = q.run(&ctx.device, &ctx.queue, &gpu, &ps, &points)?;
    if let Some(occ) = &inside {
        // The sign from crossing parity: negative inside.
        for (r, &i) in res.iter_mut().zip(&occ.inside) {
            r.signed_dist = if i == 1 { -r.dist } else { r.dist };
        }
    }

    let n = res.len();
    let ids: Vec<u32> = res.iter().map(|r| r.id).collect();
    let ids_out = super::rays::ids_path(&a.out);
    let mut set = AtomicSet::new();
    if a.closest {
        let data: Vec<f32> = res.iter().flat_map(|r| r.point).collect();
        set.add_bytes(&a.out, &io::encode_npy(&[n, 3], &data)?)?;
    } else {
        let pick = |r: &tuvcast::gpu::points::PointOut| {
            if a.signed_distance {
                r.signed_dist
            } else {
                r.dist
            }
        };
        let data: Vec<f32> = res.iter().map(pick).collect();
        set.add_bytes(&a.out, &io::encode_npy(&[n], &data)?)?;
    }
    set.add_bytes(&ids_out, &io::encode_npy(&[n], &ids)?)?;
    set.commit()
        .with_context(|| format!("writing {} and {}", a.out.display(), ids_out.display()))?;
    println!(
        "points: {n}, accel: {}; wrote {} and {}",
        gpu.accel().name(),
        a.out.display(),
        ids_out.display()
    );
    Ok(())
}

/// `--occupancy`: OUT.npy, uint8 (N,), alone (there is no closest triangle to name).
fn write_occupancy(a: &QueryArgs, occ: &Occupancy, accel: &str) -> Result<()> {
    let n = occ.inside.len();
    let mut set = AtomicSet::new();
    set.add_bytes(&a.out, &io::encode_npy(&[n], &occ.inside)?)?;
    set.commit()
        .with_context(|| format!("writing {}", a.out.display()))?;
    let how = match occ.method {
        OccupancyMethod::Parity => "crossing parity (the scene is closed)".to_string(),
        OccupancyMethod::Vote { nsamples } => {
            format!("a vote of {nsamples} rays' parities (the scene is not closed)")
        }
    };
    println!(
        "points: {n}, accel: {accel}, inside: {}; by {how}; wrote {}",
        occ.inside.iter().filter(|&&i| i == 1).count(),
        a.out.display()
    );
    Ok(())
}
