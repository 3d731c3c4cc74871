//! `tuvcast bench hits`: the all-hits queries (any hit, count, list, occupancy) against
//! Open3D's `RaycastingScene` (scripts/peers/open3d_hits.py, Embree inside): the same mesh (a
//! UV sphere of about --triangles triangles, written as a GLB both read), the same rays
//! (incoherent: origins uniform in the sphere's box grown by half, directions uniform) and
//! points (uniform in that box), answers compared ray by ray and point by point, each
//! disagreement settled by the f64 reference (`tuvcast::lab::hits`), and speed side by side in
//! one run (medians; both timed after their scene is built). Writes docs/hits.json and the
//! tables in docs/rays.md.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{bail, Context as _, Result};
use clap::Args;
use glam::{DVec3, Vec3};
use serde_json::{json, Value};
use tuvcast::gpu::rays::hits::{geometry_is_closed, OccupancyMethod};
use tuvcast::lab::hits::{all_hits_f64, winding_number};
use tuvcast::procedural::{uv_sphere_about, SplitMix64};
use tuvcast::{
    occupancy, Accel, HitCaster, Method, Ray, RayCasterOptions, RayDesc, Renderer, UploadOptions,
};

#[derive(Args, Debug)]
pub struct HitsBenchArgs {
    /// Rays for any hit, count and list.
    #[arg(long, default_value_t = 1_000_000)]
    pub rays: usize,
    /// Points for occupancy.
    #[arg(long, default_value_t = 1_000_000)]
    pub points: usize,
    /// About this many triangles in the sphere.
    #[arg(long, default_value_t = 100_000)]
    pub triangles: usize,
    /// Timed runs per query (medians).
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// A python with open3d, numpy and trimesh (e.g. target/peers/bin/python).
    #[arg(long)]
    pub python: Option<PathBuf>,
    /// Disagreements settled by the f64 reference, at most, per query.
    #[arg(long, default_value_t = 50)]
    pub settle: usize,
    /// Where to write hits.json (the docs' tables are re-rendered from it).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The median wall time (ms) of `repeat` runs of `f` after one untimed warm-up (pipelines are
/// made on first use), and its last answer.
fn timed<T>(repeat: usize, mut f: impl FnMut() -> Result<T>) -> Result<(T, f64)> {
    let mut times = Vec::new();
    let mut out = Some(f()?);
    for _ in 0..repeat.max(1) {
        let t0 = Instant::now();
        out = Some(f()?);
        times.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    Ok((out.unwrap(), super::median(times)))
}

fn inputs(g: &tuvcast::Geometry, rays: usize, points: usize) -> (Vec<RayDesc>, Vec<[f32; 3]>) {
    let b = g.bounds();
    let (lo, hi) = (b.min.as_vec3(), b.max.as_vec3());
    let (c, h) = ((lo + hi) * 0.5, (hi - lo) * 0.75);
    let mut rng = SplitMix64(14);
    let mut f = move || rng.next_f32() * 2.0 - 1.0;
    let mut point = || c + h * Vec3::new(f(), f(), f());
    let pts: Vec<[f32; 3]> = (0..points).map(|_| point().to_array()).collect();
    let rays = (0..rays)
        .map(|_| {
            let o = point();
            let d = (point() - c).normalize_or(Vec3::Z);
            RayDesc::new(o.to_array(), d.to_array())
        })
        .collect();
    (rays, pts)
}

/// Rays from outside the sphere through each of its vertices and the midpoint of each
/// triangle's first edge toward the centre (origin twice the point, direction minus that),
/// up to `n` of them: exactly 2 crossings each on a closed convex mesh, where a method that is
/// not watertight, or double-counts ties, goes wrong.
fn edge_rays(g: &tuvcast::Geometry, n: usize) -> Vec<RayDesc> {
    let verts = g.positions.iter().copied();
    let mids = (g.triangles.iter())
        .map(|t| (g.positions[t[0] as usize] + g.positions[t[1] as usize]) * 0.5);
    let all: Vec<Vec3> = verts.chain(mids).collect();
    let step = (all.len() / n.max(1)).max(1);
    (all.iter().step_by(step))
        .map(|p| RayDesc::new((*p * 2.0).to_array(), (*p * -2.0).to_array()))
        .collect()
}

fn npy<T: npyz::Deserialize>(p: &Path) -> Result<Vec<T>> {
    let bytes = std::fs::read(p).with_context(|| p.display().to_string())?;
    Ok(npyz::NpyFile::new(&bytes[..])?.into_vec::<T>()?)
}

pub fn run(a: &HitsBenchArgs) -> Result<()> {
    let g = uv_sphere_about(a.triangles);
    let closed = geometry_is_closed(&g);
    let (rays, pts) = inputs(&g, a.rays, a.points);
    let m = Method::Watertight;
    let opts = RayCasterOptions::default().with_method(m);
    let renderer = Renderer::new(opts)?.with_upload_options(UploadOptions::with_accel(Accel::Bvh));
    let gpu = renderer.upload(&g)?;
    let (d, q) = (renderer.device(), renderer.queue());
    let mut hc = HitCaster::new(opts)?;
    let (any, t_any) = timed(a.repeat, || Ok(hc.any(d, q, &gpu, &rays)?))?;
    let (counts, t_count) = timed(a.repeat, || Ok(hc.count(d, q, &gpu, &rays)?))?;
    let (list, t_list) = timed(a.repeat, || Ok(hc.list(d, q, &gpu, &rays)?))?;
    let edges = edge_rays(&g, 20_000);
    let edge_counts = hc.count(d, q, &gpu, &edges)?;
    let nsamples = 1;
    let (occ, t_occ) = timed(a.repeat, || {
        Ok(occupancy(&mut hc, d, q, &gpu, closed, &pts, nsamples)?)
    })?;
    let method = match occ.method {
        OccupancyMethod::Parity => "parity".to_string(),
        OccupancyMethod::Vote { nsamples } => format!("vote of {nsamples}"),
    };
    let tuvcast = json!({
        "any_ms": t_any, "count_ms": t_count, "list_ms": t_list, "occupancy_ms": t_occ,
        "crossings": list.t.len(), "occupancy_method": method,
    });
    let peer = match &a.python {
        Some(py) => Some(run_peer(py, &g, [&rays, &edges], &pts, a.repeat)?),
        None => None,
    };
    let mut v = json!({
        "command": super::command_line(),
        "adapter": renderer.adapter_name(),
        "method": m.name(),
        "triangles": g.triangle_count(),
        "closed": closed,
        "rays": rays.len(),
        "points": pts.len(),
        "repeat": a.repeat,
        "tuvcast": tuvcast,
    });
    if let Some((dir, timings)) = &peer {
        let o_any: Vec<u8> = npy(&dir.join("occluded.npy"))?;
        let o_counts: Vec<u32> = npy(&dir.join("counts.npy"))?;
        let o_occ: Vec<u8> = npy(&dir.join("occupancy.npy"))?;
        let o_edge: Vec<u32> = npy(&dir.join("edge_counts.npy"))?;
        let o_total = *npy::<u32>(&dir.join("list_offsets.npy"))?
            .last()
            .unwrap_or(&0);
        let ours_any: Vec<u32> = any.iter().map(|&x| u32::from(x)).collect();
        let peer_any: Vec<u32> = o_any.iter().map(|&x| x as u32).collect();
        let count_ref =
            |i: usize| all_hits_f64(&g, &ray64(&rays[i]), 0.0, f64::INFINITY).len() as u32;
        let any_ref = |i: usize| u32::from(count_ref(i) > 0);
        let occ_ref = |i: usize| u32::from(winding_number(&g, p64(pts[i])) > 0.5);
        let ours_occ: Vec<u32> = occ.inside.iter().map(|&x| x as u32).collect();
        let peer_occ: Vec<u32> = o_occ.iter().map(|&x| x as u32).collect();
        v["open3d"] = timings.clone();
        v["agreement"] = json!({
            "any": settle(&ours_any, &peer_any, any_ref, a.settle),
            "count": settle(&counts, &o_counts, count_ref, a.settle),
            "occupancy": settle(&ours_occ, &peer_occ, occ_ref, a.settle),
            "edge": {
                "rays": edges.len(),
                "tuvcast_not_2": edge_counts.iter().filter(|&&c| c != 2).count(),
                "open3d_not_2": o_edge.iter().filter(|&&c| c != 2).count(),
                "open3d_counts": histogram(&o_edge),
            },
            "list_total": { "tuvcast": list.t.len(), "open3d": o_total },
        });
    } else {
        v["open3d"] = json!({ "note": "no --python given: Open3D not run" });
    }
    let table = super::hits_table::markdown(&v);
    super::emit(&v, &table, a.out.as_deref(), "hits.json")
}

/// How many of `v` are 0, 1, 2, ... (up to the largest).
fn histogram(v: &[u32]) -> Vec<usize> {
    let mut h = vec![0; v.iter().max().map_or(0, |&m| m as usize + 1)];
    for &x in v {
        h[x as usize] += 1;
    }
    h
}

fn ray64(r: &RayDesc) -> Ray {
    Ray {
        origin: Vec3::from(r.origin).as_dvec3(),
        dir: Vec3::from(r.dir).as_dvec3(),
    }
}

fn p64(p: [f32; 3]) -> DVec3 {
    Vec3::from(p).as_dvec3()
}

/// Where two answers differ, and of up to `most` of those (the first ones) which tool the f64
/// reference `truth` sides with.
fn settle(ours: &[u32], peer: &[u32], truth: impl Fn(usize) -> u32, most: usize) -> Value {
    let differ: Vec<usize> = (0..ours.len().min(peer.len()))
        .filter(|&i| ours[i] != peer[i])
        .collect();
    let (mut tuvcast_right, mut open3d_right, mut neither) = (0, 0, 0);
    for &i in differ.iter().take(most) {
        let t = truth(i);
        if ours[i] == t {
            tuvcast_right += 1;
        } else if peer[i] == t {
            open3d_right += 1;
        } else {
            neither += 1;
        }
    }
    json!({
        "compared": ours.len().min(peer.len()),
        "differ": differ.len(),
        "settled": differ.len().min(most),
        "tuvcast_right": tuvcast_right,
        "open3d_right": open3d_right,
        "neither_right": neither,
    })
}

/// Writes the GLB, rays and points into a temporary folder and runs the peer script there;
/// the folder and its timings.
fn run_peer(
    py: &Path,
    g: &tuvcast::Geometry,
    [rays, edges]: [&[RayDesc]; 2],
    pts: &[[f32; 3]],
    repeat: usize,
) -> Result<(PathBuf, Value)> {
    let dir = std::env::temp_dir().join(format!("tuvcast_bench_hits_{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let glb = dir.join("sphere.glb");
    super::cli::write_glb(&glb, g, "sphere")?;
    for (name, rays) in [("rays.npy", rays), ("edge_rays.npy", edges)] {
        let r: Vec<f32> = (rays.iter())
            .flat_map(|r| r.origin.into_iter().chain(r.dir))
            .collect();
        std::fs::write(
            dir.join(name),
            tuvcast::io::encode_npy(&[rays.len(), 6], &r)?,
        )?;
    }
    let p: Vec<f32> = pts.iter().flatten().copied().collect();
    std::fs::write(
        dir.join("points.npy"),
        tuvcast::io::encode_npy(&[pts.len(), 3], &p)?,
    )?;
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/peers/open3d_hits.py");
    let status = Command::new(py)
        .arg(&script)
        .args([&glb, &dir.join("rays.npy"), &dir.join("points.npy"), &dir])
        .args(["--repeat", &repeat.to_string()])
        .arg("--edge-rays")
        .arg(dir.join("edge_rays.npy"))
        .status()
        .with_context(|| format!("running {}", script.display()))?;
    if !status.success() {
        bail!("{} failed ({status})", script.display());
    }
    let t = std::fs::read_to_string(dir.join("timings.json"))?;
    Ok((dir, serde_json::from_str(&t)?))
}
