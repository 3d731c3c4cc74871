//! `tuvcast bench rays`: incoherent rays through the whole `tuvcast rays` process, as a user
//! runs it, against a numpy + Embree script that casts the same rays from the same NPY and
//! writes the same files (scripts/peers/embree_rays.py); plus the kernel's own rate from GPU
//! timestamps, sorted and in order ([`super::rays_kernel`]).
//!
//! Rays: origins uniform in the scene's box, directions uniform on the sphere, from a seeded
//! SplitMix64 (the same file every run), written as `(N, 6)` float32 NPY. Each tool is
//! spawned and timed from spawn to exit at two batch sizes; the rate is the extra rays over the
//! extra wall time, so that loading, the BVH build and device start-up cancel out. Medians of
//! `--repeat` runs after one warm-up; the tools alternate run by run, so a load change on the
//! machine hits them all. `tuvcast rays` runs with `--sort auto` (the default) and
//! `--sort off`, and the two must write identical files.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context as _, Result};
use clap::Args;
use serde_json::{json, Value};
use tuvcast::gpu::context::GpuContext;
use tuvcast::procedural::SplitMix64;
use tuvcast::{Accel, Geometry, GpuScene, Method, RayDesc, UploadOptions};

use super::cli::{peer_note, read_json, timed, write_glb};
use super::median;

#[derive(Args, Debug)]
pub struct RaysBenchArgs {
    /// Scenes, as `bench accel` names them (soup-N, sphere-N).
    #[arg(long, value_delimiter = ',', default_value = "soup-1m,sphere-1m")]
    pub scenes: Vec<String>,
    /// The two batch sizes of the whole-process rate (K/M suffixes).
    #[arg(long, value_delimiter = ',', default_value = "500k,2m",
          value_parser = crate::cli::limit_args::parse_count)]
    pub counts: Vec<u64>,
    /// Incoherent batch sizes of the kernel part (GPU timestamps), sorted and in order.
    #[arg(long, value_delimiter = ',', default_value = "32k,500k",
          value_parser = crate::cli::limit_args::parse_count)]
    pub kernel_counts: Vec<u64>,
    /// Timed runs per tool and size (the median is reported), after one warm-up run.
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// A python with numpy, trimesh and embreex, for the peer (e.g. target/peers/bin/python);
    /// without it only tuvcast is timed.
    #[arg(long)]
    pub python: Option<PathBuf>,
    /// Seed of the rays.
    #[arg(long, default_value_t = 0x4A75)]
    pub seed: u64,
    /// Scratch folder for the scenes, the rays and the outputs.
    #[arg(long, default_value = "target/bench-rays")]
    pub work: PathBuf,
    /// Folder for rays.json (with `docs`, from the repository root, docs/rays.md's table is
    /// rewritten too).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `n` rays with origins uniform in `g`'s box and directions uniform on the unit sphere.
pub fn incoherent_rays(g: &Geometry, n: usize, seed: u64) -> Vec<RayDesc> {
    let b = g.bounds();
    let (lo, hi) = (b.min.as_vec3(), b.max.as_vec3());
    let ext = hi - lo;
    let mut rng = SplitMix64(seed);
    (0..n)
        .map(|_| {
            let u = glam::Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
            // Clamped: f32 rounding must not step outside the box.
            let o = (lo + ext * u).clamp(lo, hi);
            let z = 2.0 * rng.next_f32() - 1.0;
            let phi = std::f32::consts::TAU * rng.next_f32();
            let r = (1.0 - z * z).max(0.0).sqrt();
            RayDesc::new(o.to_array(), [r * phi.cos(), r * phi.sin(), z])
        })
        .collect()
}

fn write_rays(path: &Path, rays: &[RayDesc]) -> Result<()> {
    let flat: Vec<f32> = rays
        .iter()
        .flat_map(|r| [r.origin, r.dir].concat())
        .collect();
    let bytes = tuvcast::io::encode_npy(&[rays.len(), 6], &flat)?;
    std::fs::write(path, bytes).with_context(|| path.display().to_string())
}

/// The rate in Mrays/s from two (rays, median ms) points: extra rays over extra time.
pub fn two_count_rate(small: (u64, f64), large: (u64, f64)) -> Option<f64> {
    let dt = large.1 - small.1;
    (dt > 0.0 && large.0 > small.0).then(|| (large.0 - small.0) as f64 / dt / 1e3)
}

/// The share of rays whose triangle ids agree in two `_ids.npy` files.
fn id_agreement(a: &Path, b: &Path) -> Result<f64> {
    // 1-D, which `tuvcast::io::read_npy` (images) does not take.
    let read = |p: &Path| -> Result<Vec<u32>> {
        let bytes = std::fs::read(p).with_context(|| p.display().to_string())?;
        let npy = npyz::NpyFile::new(&bytes[..]).with_context(|| p.display().to_string())?;
        npy.into_vec::<u32>()
            .with_context(|| p.display().to_string())
    };
    let (x, y) = (read(a)?, read(b)?);
    if x.len() != y.len() {
        bail!("{} and {}: lengths differ", a.display(), b.display());
    }
    let same = x.iter().zip(&y).filter(|(p, q)| p == q).count();
    Ok(same as f64 / x.len().max(1) as f64)
}

/// The tools of the whole-process part: (name in the JSON, how to spawn it on a rays file
/// writing an output).
type Tool<'a> = (&'static str, Box<dyn Fn(&Path, &Path) -> Command + 'a>);

/// One tool at one count: (rays, median ms, every timed run's ms).
type Timing = (u64, f64, Vec<f64>);

/// Every tool at every count, per tool.
fn time_processes(
    tools: &[Tool],
    files: &[(u64, PathBuf)],
    work: &Path,
    repeat: usize,
) -> Result<Vec<Vec<Timing>>> {
    let mut out = vec![Vec::new(); tools.len()];
    for (n, rays) in files {
        let mut runs = vec![Vec::new(); tools.len()];
        for run in 0..=repeat {
            for (k, (name, spawn)) in tools.iter().enumerate() {
                let hits = work.join(format!("{name}_{n}")).join("hits.npy");
                std::fs::create_dir_all(hits.parent().expect("a folder"))?;
                let ms = timed(spawn(rays, &hits))?;
                if run > 0 {
                    runs[k].push(ms);
                }
            }
        }
        for (k, r) in runs.into_iter().enumerate() {
            eprintln!(
                "bench rays: {} rays: {} {:.0} ms",
                n,
                tools[k].0,
                median(r.clone())
            );
            out[k].push((*n, median(r.clone()), r));
        }
    }
    Ok(out)
}

/// One scene: its files, the whole-process timings and the kernel part.
fn scene_case(
    a: &RaysBenchArgs,
    ctx: &GpuContext,
    name: &str,
    note: &Option<String>,
) -> Result<Value> {
    let (g, camera) = super::accel::scene(name, Path::new(super::ENGINE), 1024, 512)?;
    let dir = a.work.join(name);
    std::fs::create_dir_all(&dir).with_context(|| dir.display().to_string())?;
    let glb = dir.join("scene.glb");
    write_glb(&glb, &g, name)?;
    let most = a
        .counts
        .iter()
        .chain(&a.kernel_counts)
        .copied()
        .max()
        .unwrap_or(0);
    let rays = incoherent_rays(&g, most as usize, a.seed);
    let mut files = Vec::new();
    for &n in &a.counts {
        let p = dir.join(format!("rays_{n}.npy"));
        write_rays(&p, &rays[..n as usize])?;
        files.push((n, p));
    }
    let exe = std::env::current_exe()?;
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/peers/embree_rays.py");
    let tuvcast = |sort: &'static str| {
        let (exe, glb) = (exe.clone(), glb.clone());
        move |rays: &Path, hits: &Path| {
            let mut c = Command::new(&exe);
            c.arg("rays").arg(&glb).arg(rays).arg("-o").arg(hits);
            c.args(["--sort", sort]);
            c
        }
    };
    let mut tools: Vec<Tool> = vec![
        ("tuvcast_auto", Box::new(tuvcast("auto"))),
        ("tuvcast_off", Box::new(tuvcast("off"))),
    ];
    let timings = dir.join("embree_timings.json");
    if let (Some(py), None) = (&a.python, note) {
        let (py, script, glb, timings) = (py.clone(), script.clone(), glb.clone(), timings.clone());
        tools.push((
            "embree",
            Box::new(move |rays: &Path, hits: &Path| {
                let mut c = Command::new(&py);
                c.arg(&script).arg(&glb).arg(rays).arg("--out").arg(hits);
                c.arg("--timings").arg(&timings);
                c
            }),
        ));
    }
    let timed = time_processes(&tools, &files, &dir, a.repeat)?;
    let mut processes = serde_json::Map::new();
    let mut rates = serde_json::Map::new();
    for ((tool, _), cases) in tools.iter().zip(&timed) {
        let runs: Vec<Value> = cases
            .iter()
            .map(|(n, ms, all)| json!({ "rays": n, "wall_ms": ms, "runs_wall_ms": all }))
            .collect();
        processes.insert(tool.to_string(), json!(runs));
        let rate = match (cases.first(), cases.last()) {
            (Some(s), Some(l)) => two_count_rate((s.0, s.1), (l.0, l.1)),
            _ => None,
        };
        rates.insert(tool.to_string(), json!(rate));
    }
    let big = a.counts.iter().max().copied().unwrap_or(0);
    let out = |tool: &str| dir.join(format!("{tool}_{big}"));
    let same_files = ["hits.npy", "hits_ids.npy"]
        .iter()
        .try_fold(true, |ok, f| {
            let read = |t: &str| std::fs::read(out(t).join(f));
            Ok::<_, std::io::Error>(ok && read("tuvcast_auto")? == read("tuvcast_off")?)
        })?;
    let agreement = if tools.len() > 2 {
        json!(id_agreement(
            &out("tuvcast_auto").join("hits_ids.npy"),
            &out("embree").join("hits_ids.npy")
        )?)
    } else {
        Value::Null
    };
    let peer_phases = if tools.len() > 2 {
        read_json(&timings)?
    } else {
        Value::Null
    };
    let scene = GpuScene::upload_accel(
        &ctx.device,
        &ctx.queue,
        &g,
        &UploadOptions::with_accel(Accel::Auto),
        Method::default(),
    )?;
    let counts: Vec<usize> = a.kernel_counts.iter().map(|&n| n as usize).collect();
    let kernel = super::rays_kernel::run(ctx, &scene, &rays, &counts, &camera, a.repeat)?;
    let ratio = |k: &str| {
        rates[k]
            .as_f64()
            .zip(rates.get("embree").and_then(Value::as_f64))
            .map(|(x, y)| x / y)
    };
    Ok(json!({
        "scene": name,
        "triangles": g.triangle_count(),
        "processes": processes,
        "rate_mrays_per_s": rates,
        "rate_ratio": { "auto": ratio("tuvcast_auto"), "off": ratio("tuvcast_off") },
        "sorted_files_identical": same_files,
        "id_agreement_with_embree": agreement,
        "embree_last_phases_ms": peer_phases,
        "kernel": kernel,
    }))
}

pub fn run(a: &RaysBenchArgs) -> Result<()> {
    if a.repeat == 0 || a.counts.len() != 2 || a.counts[0] >= a.counts[1] {
        bail!("--repeat must be at least 1 and --counts two increasing batch sizes");
    }
    std::fs::create_dir_all(&a.work).with_context(|| a.work.display().to_string())?;
    let note = peer_note(a.python.as_deref());
    if let Some(n) = &note {
        eprintln!("bench rays: {n}");
    }
    let ctx = GpuContext::new()?;
    let mut scenes = Vec::new();
    for name in &a.scenes {
        scenes.push(scene_case(a, &ctx, name, &note)?);
    }
    let list = |v: &[u64]| v.iter().map(u64::to_string).collect::<Vec<_>>().join(",");
    let v = json!({
        "command": format!(
            "tuvcast bench rays --scenes {} --counts {} --kernel-counts {} --repeat {}{} --out docs",
            a.scenes.join(","),
            list(&a.counts),
            list(&a.kernel_counts),
            a.repeat,
            if a.python.is_some() { " --python target/peers/bin/python" } else { "" }
        ),
        "adapter": ctx.adapter_name(),
        "repeat": a.repeat,
        "counts": a.counts,
        "seed": a.seed,
        "scenes": scenes,
        "embree_note": note,
    });
    // The table from the JSON, as `bench tables` renders it from docs/rays.json.
    super::emit(
        &v,
        &super::rays_table::markdown(&v),
        a.out.as_deref(),
        "rays.json",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rays_start_in_the_box_with_unit_directions_and_repeat() {
        let g = tuvcast::procedural::random_soup(100, 1, 0.1);
        let b = g.bounds();
        let rays = incoherent_rays(&g, 1000, 9);
        assert_eq!(rays, incoherent_rays(&g, 1000, 9), "seeded");
        for r in &rays {
            let o = glam::Vec3::from(r.origin).as_dvec3();
            assert!(o.cmpge(b.min).all() && o.cmple(b.max).all(), "{o}");
            let d = glam::Vec3::from(r.dir);
            assert!((d.length() - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn a_two_count_rate_cancels_the_fixed_cost() {
        let r = two_count_rate((500_000, 3000.0), (2_000_000, 6000.0)).unwrap();
        assert!((r - 1.5e6 / 3000.0 / 1e3).abs() < 1e-12);
        assert_eq!(two_count_rate((1, 10.0), (2, 10.0)), None);
    }
}
