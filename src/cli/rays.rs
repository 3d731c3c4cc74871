//! `tuvcast rays SCENE RAYS.npy -o HITS.npy`: cast an arbitrary batch of rays (see
//! docs/rays.md and [`tuvcast::gpu::rays`]).
//!
//! Input: `float32`, shape `(N, 6)` (`ox, oy, oz, dx, dy, dz`) or `(N, 8)` (`..., t_min,
//! t_max`). Output, written together and atomically ([`tuvcast::io::AtomicSet`]):
//! `HITS.npy`, `float32 (N, 6)`: `t, u, v, nx, ny, nz`; `HITS_ids.npy` (the same stem with
//! `_ids`), `uint32 (N,)`: triangle ids, `4294967295` on a miss; and the glTF sources of
//! those ids ([`tuvcast::ids::SourceIds`]), each `uint32 (N,)`, `4294967295` on a miss:
//! `HITS_instance_ids.npy`, `HITS_mesh_ids.npy`, `HITS_primitive_ids.npy` and
//! `HITS_primitive_triangle_ids.npy` (the render folder's names after the stem).
//!
//! Beyond the first hit ([`tuvcast::gpu::rays::hits`]): `--any` writes `uint8 (N,)`, 1 where
//! anything lies in (t_min, t_max); `--count` writes `uint32 (N,)`, the crossings in range;
//! `--list` writes `OUT.npy`, `uint32 (N + 1,)` offsets (ray r's hits are `offsets[r] ..
//! offsets[r + 1]` of the flat arrays), and beside it `OUT_t.npy` `float32 (M,)`, `OUT_uv.npy`
//! `float32 (M, 2)`, `OUT_ids.npy` `uint32 (M,)` (triangle ids) and `OUT_instance_ids.npy`
//! `uint32 (M,)`, each ray's hits sorted by (t, id).

use std::path::{Path, PathBuf};

use anyhow::{bail, Context as _, Result};
use clap::Args;
use tuvcast::ids::SourceIds;
use tuvcast::io::{self, AtomicSet, NpyData};
use tuvcast::{
    Accel, GpuScene, HitCaster, Method, RayCasterOptions, RayDesc, RaySort, Renderer, UploadOptions,
};

#[derive(Args, Debug, Clone)]
pub struct RaysArgs {
    /// The glTF file (.gltf or .glb).
    pub scene: PathBuf,
    /// Rays: float32 .npy of shape (N, 6) [ox, oy, oz, dx, dy, dz] or (N, 8) [..., t_min, t_max].
    pub rays: PathBuf,
    /// Output .npy: float32 (N, 6) [t, u, v, nx, ny, nz]; triangle ids go to <stem>_ids.npy
    /// next to it, and their instance, mesh, primitive and triangle-within-primitive ids to
    /// <stem>_instance_ids.npy, <stem>_mesh_ids.npy, <stem>_primitive_ids.npy and
    /// <stem>_primitive_triangle_ids.npy.
    #[arg(short, long, default_value = "hits.npy")]
    pub out: PathBuf,
    /// Which glTF scene to load [default: the file's default scene].
    #[arg(long = "scene", value_name = "N")]
    pub scene_index: Option<usize>,
    /// Ray/triangle intersection method.
    #[arg(long, default_value = "mt", value_parser = super::render::parse_method)]
    pub method: Method,
    /// Acceleration, as for `tuvcast render` (none, bvh or flat, two-level, auto).
    #[arg(long, default_value = "auto", value_parser = super::render::parse_accel)]
    pub accel: Accel,
    /// Reorder the rays before casting them (same answers): auto sorts when the batch's
    /// neighbours are less alike than sorting would make them (docs/rays.md, "Speed").
    #[arg(long, default_value = "auto", value_parser = parse_sort)]
    pub sort: RaySort,
    /// t_min for (N, 6) input, in units of each ray's direction.
    #[arg(long, default_value_t = 0.0)]
    pub t_min: f32,
    /// t_max for (N, 6) input, in units of each ray's direction.
    #[arg(long, default_value_t = f32::INFINITY)]
    pub t_max: f32,
    /// Occlusion instead of the nearest hit: OUT is uint8 (N,), 1 where anything lies in
    /// (t_min, t_max).
    #[arg(long, group = "query")]
    pub any: bool,
    /// Count every crossing in (t_min, t_max): OUT is uint32 (N,).
    #[arg(long, group = "query")]
    pub count: bool,
    /// List every crossing in (t_min, t_max), sorted by t: OUT is uint32 (N + 1,) offsets, with
    /// <stem>_t.npy float32 (M,), <stem>_uv.npy float32 (M, 2), <stem>_ids.npy uint32 (M,) and
    /// <stem>_instance_ids.npy uint32 (M,) beside it.
    #[arg(long, group = "query")]
    pub list: bool,
}

fn parse_sort(s: &str) -> Result<RaySort, String> {
    RaySort::from_name(s).ok_or_else(|| format!("unknown sort {s:?}: auto, on or off"))
}

/// A file written next to `out`: `<stem>_<suffix>` (the stem of `out`, "hits" if it has none).
pub fn sibling_path(out: &Path, suffix: &str) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "hits".into());
    out.with_file_name(format!("{stem}_{suffix}"))
}

/// The ids file written next to `out`: `<stem>_ids.npy`.
pub fn ids_path(out: &Path) -> PathBuf {
    sibling_path(out, io::IDS_NPY)
}

/// Reads an (N, 6) or (N, 8) float32 array as rays.
pub fn read_rays(path: &Path, t_min: f32, t_max: f32) -> Result<Vec<RayDesc>> {
    let arr = io::read_npy(path)?;
    let cols = match arr.shape.as_slice() {
        [_, c @ (6 | 8)] => *c,
        s => bail!(
            "{}: rays must have shape (N, 6) or (N, 8), got {s:?}",
            path.display()
        ),
    };
    let NpyData::F32(v) = arr.data else {
        bail!(
            "{}: rays must be float32, got {}",
            path.display(),
            arr.data.dtype_name()
        );
    };
    Ok(v.chunks_exact(cols)
        .map(|r| RayDesc {
            origin: [r[0], r[1], r[2]],
            dir: [r[3], r[4], r[5]],
            t_min: if cols == 8 { r[6] } else { t_min },
            t_max: if cols == 8 { r[7] } else { t_max },
        })
        .collect())
}

pub fn run(a: &RaysArgs) -> Result<()> {
    if a.out.extension().and_then(|e| e.to_str()) != Some("npy") {
        bail!("--out must name a .npy file, got {}", a.out.display());
    }
    let rays = read_rays(&a.rays, a.t_min, a.t_max)?;
    let (scene, _) = super::load_scene(Some(&a.scene), a.scene_index)?;
    let mut renderer = Renderer::new(
        RayCasterOptions::default()
            .with_method(a.method)
            .with_ray_sort(a.sort),
    )?
    .with_upload_options(UploadOptions::with_accel(a.accel));
    let gpu = renderer.upload_scene(&scene)?;
    if a.any || a.count || a.list {
        return run_query(a, &renderer, &gpu, &rays);
    }
    let res = renderer.cast_rays(&gpu, &rays)?;

    let n = res.hits.len();
    let mut data = Vec::with_capacity(n * 6);
    for h in &res.hits {
        data.extend([h.t, h.u, h.v, h.normal[0], h.normal[1], h.normal[2]]);
    }
    let ids: Vec<u32> = res.hits.iter().map(|h| h.id).collect();
    let sources = SourceIds::of(&scene, &ids);
    let ids_out = ids_path(&a.out);
    let mut set = AtomicSet::new();
    set.add_bytes(&a.out, &io::encode_npy(&[n, 6], &data)?)?;
    set.add_bytes(&ids_out, &io::encode_npy(&[n], &ids)?)?;
    for (name, column) in io::source_id_columns(&sources) {
        set.add_bytes(sibling_path(&a.out, name), &io::encode_npy(&[n], column)?)?;
    }
    set.commit()
        .with_context(|| format!("writing {} and {}", a.out.display(), ids_out.display()))?;
    let hits = res.hits.iter().filter(|h| h.is_hit()).count();
    println!(
        "rays: {n}, hits: {hits}, misses: {}, invalid rays: {}",
        n - hits,
        res.invalid_rays
    );
    println!(
        "wrote {} and {} (and the {} source-id files next to it)",
        a.out.display(),
        ids_out.display(),
        io::source_id_columns(&sources).len()
    );
    if res.invalid_rays > 0 {
        eprintln!(
            "tuvcast: warning: {} invalid ray(s) (zero or non-finite direction, non-finite origin, NaN t range) reported as misses",
            res.invalid_rays
        );
    }
    Ok(())
}

/// `--any`, `--count` or `--list`: the all-hits queries, written together and atomically.
fn run_query(a: &RaysArgs, renderer: &Renderer, gpu: &GpuScene, rays: &[RayDesc]) -> Result<()> {
    let (d, q) = (renderer.device(), renderer.queue());
    let mut caster = HitCaster::new(RayCasterOptions::default().with_method(a.method))?;
    let n = rays.len();
    let mut set = AtomicSet::new();
    let summary = if a.any {
        let any: Vec<u8> = caster
            .any(d, q, gpu, rays)?
            .into_iter()
            .map(u8::from)
            .collect();
        set.add_bytes(&a.out, &io::encode_npy(&[n], &any)?)?;
        let hit = any.iter().filter(|&&x| x == 1).count();
        format!("rays: {n}, occluded: {hit}, clear: {}", n - hit)
    } else if a.count {
        let counts = caster.count(d, q, gpu, rays)?;
        set.add_bytes(&a.out, &io::encode_npy(&[n], &counts)?)?;
        let total: u64 = counts.iter().map(|&c| c as u64).sum();
        format!("rays: {n}, crossings: {total}")
    } else {
        let list = caster.list(d, q, gpu, rays)?;
        let m = list.t.len();
        let uv: Vec<f32> = list.uv.iter().flatten().copied().collect();
        set.add_bytes(&a.out, &io::encode_npy(&[n + 1], &list.offsets)?)?;
        set.add_bytes(
            sibling_path(&a.out, "t.npy"),
            &io::encode_npy(&[m], &list.t)?,
        )?;
        set.add_bytes(
            sibling_path(&a.out, "uv.npy"),
            &io::encode_npy(&[m, 2], &uv)?,
        )?;
        set.add_bytes(ids_path(&a.out), &io::encode_npy(&[m], &list.ids)?)?;
        let inst = sibling_path(&a.out, io::INSTANCE_IDS_NPY);
        set.add_bytes(inst, &io::encode_npy(&[m], &list.instance_ids)?)?;
        format!("rays: {n}, crossings: {m}")
    };
    set.commit()
        .with_context(|| format!("writing {}", a.out.display()))?;
    println!("{summary}");
    println!("wrote {}", a.out.display());
    Ok(())
}
