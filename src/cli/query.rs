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
use tuvcast::io::{self, AtomicSet, NpyData};
use tuvcast::{Accel, GpuContext, GpuScene, Method, RayCasterOptions, UploadOptions};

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
}

fn parse_sign(s: &str) -> Result<SignMode, String> {
    SignMode::from_name(s).ok_or_else(|| format!("unknown sign {s:?}: pseudo-normal or occupancy"))
}

/// What the occupancy arms answer until crossing parity (`occupancy(...)`) is wired in.
const NO_OCCUPANCY: &str = "occupancy (crossing parity) is not built in this binary yet";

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
    if a.occupancy || (a.signed_distance && a.sign == SignMode::Occupancy) {
        bail!("{NO_OCCUPANCY}: use --signed-distance with --sign pseudo-normal");
    }
    let points = read_points(&a.points)?;
    let (scene, _) = super::load_scene(Some(&a.scene), a.scene_index)?;
    let ctx = GpuContext::new()?;
    let up = UploadOptions::with_accel(a.accel);
    let gpu = GpuScene::upload_scene(&ctx.device, &ctx.queue, &scene, &up, Method::default())?;
    let ps = PointScene::new(&ctx.device, &ctx.queue, &scene, &gpu, a.signed_distance)?;
    let mut q = PointQuery::new(&ctx.device, RayCasterOptions::default())?;
    let res = q.run(&ctx.device, &ctx.queue, &gpu, &ps, &points)?;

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
