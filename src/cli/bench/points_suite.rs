//! `tuvcast bench points` (outside CI): the point queries (distance, signed distance, closest
//! point) against Open3D's `RaycastingScene` (scripts/peers/open3d_points.py) on the same
//! sphere and points, side by side in one run: the answers (where the two differ, and which is
//! right by the f64 reference of `tuvcast::lab::point_reference`) and the speed.
//!
//! Scene: a UV sphere of radius 1 with about `--triangles` triangles; points uniform in the
//! cube [−1.5, 1.5]³ from a seeded SplitMix64. tuvcast is timed in-process as one
//! `PointQuery::run` (points uploaded, every dispatch, results read back) and Open3D as one
//! call (its scene already built), each the median of `--repeat` runs after one warm-up.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{bail, Context as _, Result};
use clap::Args;
use glam::Vec3;
use serde_json::{json, Value};
use tuvcast::gpu::context::GpuContext;
use tuvcast::gpu::points::{PointOut, PointQuery, PointScene};
use tuvcast::lab::point_reference::{nearest, winding_number};
use tuvcast::procedural::{uv_sphere_about, SplitMix64};
use tuvcast::{Accel, GpuScene, Method, RayCasterOptions, UploadOptions};

use super::cli::write_glb;
use super::median;

#[derive(Args, Debug)]
pub struct PointsBenchArgs {
    /// Points (K/M suffixes).
    #[arg(long, default_value = "1m", value_parser = crate::cli::limit_args::parse_count)]
    pub points: u64,
    /// Triangles of the sphere, about (K/M suffixes).
    #[arg(long, default_value = "100k", value_parser = crate::cli::limit_args::parse_count)]
    pub triangles: u64,
    /// Timed runs per tool and query (the median is reported), after one warm-up.
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// A python with numpy, trimesh and open3d (e.g. target/peers/bin/python); without it only
    /// tuvcast is timed.
    #[arg(long)]
    pub python: Option<PathBuf>,
    /// Seed of the points.
    #[arg(long, default_value_t = 0x9017)]
    pub seed: u64,
    /// Scratch folder for the scene, the points and Open3D's answers.
    #[arg(long, default_value = "target/bench-points")]
    pub work: PathBuf,
    /// Folder for points.json (with `docs`, from the repository root, docs/query.md's table is
    /// rewritten too).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Disagreements checked against the f64 reference per query (each a brute force over
    /// every triangle).
    #[arg(long, default_value_t = 40)]
    pub judge: usize,
}

fn npy<T: npyz::Deserialize>(p: &Path) -> Result<Vec<T>> {
    let bytes = std::fs::read(p).with_context(|| p.display().to_string())?;
    let f = npyz::NpyFile::new(&bytes[..]).with_context(|| p.display().to_string())?;
    f.into_vec::<T>().with_context(|| p.display().to_string())
}

/// Times `f` `repeat` times after a warm-up: (its last answer, median ms).
fn timed<T>(repeat: usize, mut f: impl FnMut() -> Result<T>) -> Result<(T, f64)> {
    let mut out = f()?;
    let mut ms = Vec::new();
    for _ in 0..repeat.max(1) {
        let t = Instant::now();
        out = f()?;
        ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    Ok((out, median(ms)))
}

/// Where the two distances differ by more than `tol` (of 1 + the distance): how many, and of
/// the first `judge`, how many each got right by the f64 reference (within `tol`).
fn judge_distances(
    g: &tuvcast::Geometry,
    pts: &[[f32; 3]],
    ours: &[f32],
    theirs: &[f32],
    signed: bool,
    judge: usize,
) -> Value {
    let tol = 1e-5;
    let differ: Vec<usize> = (0..pts.len())
        .filter(|&i| (ours[i] - theirs[i]).abs() as f64 > tol * (1.0 + ours[i].abs() as f64))
        .collect();
    let (mut us, mut them, mut neither) = (0, 0, 0);
    for &i in differ.iter().take(judge) {
        let p = Vec3::from_array(pts[i]).as_dvec3();
        let mut want = nearest(g, p).map_or(f64::INFINITY, |r| r.dist);
        if signed && winding_number(g, p).abs() > 0.5 {
            want = -want;
        }
        let ok = |x: f32| (x as f64 - want).abs() <= tol * (1.0 + want.abs());
        match (ok(ours[i]), ok(theirs[i])) {
            (true, false) => us += 1,
            (false, true) => them += 1,
            _ => neither += 1,
        }
    }
    json!({"differ": differ.len(), "judged": differ.len().min(judge),
           "tuvcast_right": us, "open3d_right": them, "other": neither})
}

pub fn run(a: &PointsBenchArgs) -> Result<()> {
    let g = uv_sphere_about(a.triangles as usize);
    std::fs::create_dir_all(&a.work).with_context(|| a.work.display().to_string())?;
    let glb = a.work.join("sphere.glb");
    write_glb(&glb, &g, "sphere")?;
    let mut rng = SplitMix64(a.seed);
    let pts: Vec<[f32; 3]> = (0..a.points)
        .map(|_| [0; 3].map(|_| (rng.next_f32() * 2.0 - 1.0) * 1.5))
        .collect();
    let points_npy = a.work.join("points.npy");
    let flat: Vec<f32> = pts.iter().flatten().copied().collect();
    std::fs::write(
        &points_npy,
        tuvcast::io::encode_npy(&[pts.len(), 3], &flat)?,
    )?;

    let scene = tuvcast::load(&glb, &Default::default())?;
    let ctx = GpuContext::new()?;
    let up = UploadOptions::with_accel(Accel::Bvh);
    let gpu = GpuScene::upload_scene(&ctx.device, &ctx.queue, &scene, &up, Method::default())?;
    let query = |signed: bool| -> Result<(Vec<PointOut>, f64)> {
        let ps = PointScene::new(&ctx.device, &ctx.queue, &scene, &gpu, signed)?;
        let mut q = PointQuery::new(&ctx.device, RayCasterOptions::default())?;
        let r = timed(a.repeat, || {
            Ok(q.run(&ctx.device, &ctx.queue, &gpu, &ps, &pts)?)
        })?;
        Ok(r)
    };
    let (unsigned, d_ms) = query(false)?;
    let (signed, s_ms) = query(true)?;
    eprintln!("bench points: tuvcast distance {d_ms:.0} ms, signed {s_ms:.0} ms");
    let rate = |ms: f64| pts.len() as f64 / ms / 1e3;
    let mut v = json!({
        "adapter": ctx.adapter_name(),
        "points": pts.len(),
        "triangles": scene.triangle_count(),
        "repeat": a.repeat,
        "tuvcast": {"distance_ms": d_ms, "signed_ms": s_ms,
                    "distance_mpts": rate(d_ms), "signed_mpts": rate(s_ms)},
    });
    if let Some(py) = &a.python {
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/peers/open3d_points.py");
        let stem = a.work.join("open3d");
        let status = Command::new(py)
            .arg(&script)
            .arg(&glb)
            .arg(&points_npy)
            .arg("--out")
            .arg(&stem)
            .arg("--repeat")
            .arg(a.repeat.to_string())
            .status()
            .with_context(|| format!("running {}", script.display()))?;
        if !status.success() {
            bail!("{} failed ({status})", script.display());
        }
        let file = |s: &str| PathBuf::from(format!("{}_{s}", stem.display()));
        let t: Value = serde_json::from_str(&std::fs::read_to_string(file("timings.json"))?)?;
        let od: Vec<f32> = npy(&file("distance.npy"))?;
        let os: Vec<f32> = npy(&file("signed.npy"))?;
        let oi: Vec<u32> = npy(&file("ids.npy"))?;
        let geom = scene.geometry();
        let ours_d: Vec<f32> = unsigned.iter().map(|r| r.dist).collect();
        let ours_s: Vec<f32> = signed.iter().map(|r| r.signed_dist).collect();
        let ids_same = (unsigned.iter().zip(&oi))
            .filter(|(r, &i)| r.id == i)
            .count();
        let (od_ms, os_ms) = (
            t["distance_ms"].as_f64().unwrap_or(0.0),
            t["signed_ms"].as_f64().unwrap_or(0.0),
        );
        v["open3d"] = json!({
            "version": t["open3d"], "distance_ms": od_ms, "signed_ms": os_ms,
            "closest_ms": t["closest_ms"],
            "distance_mpts": rate(od_ms), "signed_mpts": rate(os_ms),
        });
        v["ratio"] = json!({"distance": od_ms / d_ms, "signed": os_ms / s_ms});
        v["answers"] = json!({
            "distance": judge_distances(&geom, &pts, &ours_d, &od, false, a.judge),
            "signed": judge_distances(&geom, &pts, &ours_s, &os, true, a.judge),
            "ids_same": ids_same,
        });
    }
    let text = serde_json::to_string_pretty(&v)? + "\n";
    println!("{text}");
    if let Some(out) = &a.out {
        std::fs::create_dir_all(out)?;
        let p = out.join("points.json");
        std::fs::write(&p, &text).with_context(|| p.display().to_string())?;
        super::docs_tables::refresh(&p)?;
    }
    Ok(())
}
