//! `tuvcast bench accel`: the BVH from 1k to 1M+ triangles (UV spheres, random soups,
//! a real model) at 1024×768 primary rays, the plain list on small spheres for the `auto`
//! crossover, and `--export DIR` to hand identical scenes and rays to benches/embree.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Args;
use glam::Vec3;
use tuvcast::accel::{BuildConfig, Bvh, TraversalStats};
use tuvcast::{
    procedural, Accel, BvhKernel, Camera, Geometry, GpuScene, RayCasterOptions, RenderOptions,
    Renderer,
};

use super::{median, object_camera, rayquery, write_json, ViewArgs, ENGINE};

#[derive(Args, Debug)]
pub struct AccelArgs {
    #[command(flatten)]
    pub view: ViewArgs,
    /// Also write the results as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Scenes: sphere-N, soup-N (N with an optional k/m suffix) or a glTF path; "engine" is
    /// the --engine model.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "sphere-1k,sphere-10k,sphere-100k,sphere-1m,soup-100k,soup-1m,engine"
    )]
    pub scenes: Vec<String>,
    /// UV-sphere sizes rendered with both --accel none and bvh, for the crossover (given
    /// with no value: skip).
    #[arg(long, value_delimiter = ',', num_args = 0.., default_value = "16,32,48,64,128,256")]
    pub crossover: Vec<usize>,
    /// Write each scene's positions, triangles, rays and tuvcast's answers (NPY) under DIR.
    #[arg(long, value_name = "DIR")]
    pub export: Option<PathBuf>,
    /// BVH leaf size (max triangles per leaf).
    #[arg(long, default_value_t = 4)]
    pub max_leaf: usize,
    /// SAH bins per axis.
    #[arg(long, default_value_t = 16)]
    pub bins: usize,
    /// BVH kernels to time, side by side (plain, subgroup, quad, packet, wide, wide-quad); answers must agree bit
    /// for bit.
    #[arg(long, value_delimiter = ',', default_value = "wide-quad", value_parser = parse_kernel)]
    pub kernels: Vec<BvhKernel>,
    /// Block side of the `packet` kernel (1, 2 or 4).
    #[arg(long, default_value_t = RayCasterOptions::default().packet_side)]
    pub packet_side: u32,
    /// Also run wgpu's EXPERIMENTAL_RAY_QUERY (the driver's BVH) on each scene and compare
    /// it with tuvcast (src/cli/bench/rayquery.rs).
    #[arg(long)]
    pub ray_query: bool,
    /// Ray-query time budget per scene (build + frames), in seconds.
    #[arg(long, default_value_t = 60.0)]
    pub rq_timeout_s: f64,
    /// The model the scene name "engine" stands for.
    #[arg(long, value_name = "GLB", default_value = ENGINE)]
    pub engine: PathBuf,
}

fn parse_kernel(s: &str) -> Result<BvhKernel, String> {
    BvhKernel::from_name(s).ok_or_else(|| {
        format!("unknown BVH kernel {s:?}: plain, subgroup, quad, packet, wide or wide-quad")
    })
}

/// Median times of a scene's renders (render + readback), in ms.
#[derive(Clone, Copy)]
struct Timing {
    wall: f64,
    gpu: f64,
    /// Process CPU time (all threads).
    cpu: f64,
}

#[derive(serde::Serialize, Clone)]
struct Row {
    scene: String,
    triangles: usize,
    accel: &'static str,
    kernel: &'static str,
    pixels: u64,
    build_ms: f64,
    /// Host time of the collapse into 4-wide nodes (part of the upload; BvhInfo::wide_ms).
    wide_ms: f64,
    nodes: usize,
    depth: u32,
    median_wall_ms: f64,
    median_gpu_ms: f64,
    /// Process CPU time per render (all threads).
    median_cpu_ms: f64,
    mrays_per_s: f64,
    /// Rays per CPU second: robust to other load on the cores.
    mrays_per_cpu_s: f64,
    hit_pixels: usize,
    /// CPU traversal of a sample of the same rays: average work per ray.
    nodes_per_ray: f64,
    triangles_per_ray: f64,
}

fn parse_count(s: &str) -> Result<usize> {
    let (num, mul) = match s.chars().last() {
        Some('k') | Some('K') => (&s[..s.len() - 1], 1_000),
        Some('m') | Some('M') => (&s[..s.len() - 1], 1_000_000),
        _ => (s, 1),
    };
    Ok(num
        .parse::<usize>()
        .with_context(|| format!("scene size {s:?}"))?
        * mul)
}

/// The scene's geometry and the camera it is viewed with ("engine" is `engine`).
pub(super) fn scene(name: &str, engine: &Path, w: u32, h: u32) -> Result<(Geometry, Camera)> {
    // As `bench kernel`: the object fills most of the view.
    let view = |g: Geometry| -> Result<(Geometry, Camera)> { Ok((g, object_camera(w, h)?)) };
    if let Some(n) = name.strip_prefix("sphere-") {
        return view(procedural::uv_sphere_about(parse_count(n)?));
    }
    if let Some(n) = name.strip_prefix("soup-") {
        let n = parse_count(n)?;
        // Triangles shrink as 1/sqrt(n), so every soup has the same depth complexity.
        let size = 30.0 / (n.max(1) as f32).sqrt();
        return view(procedural::random_soup(n, 0x5EED, size));
    }
    let path = if name == "engine" {
        engine
    } else {
        Path::new(name)
    };
    if !path.exists() {
        bail!(
            "{} missing (scripts/setup-lavapipe.sh --test-models)",
            path.display()
        );
    }
    let g = tuvcast::load(path, &Default::default())?.geometry();
    let camera = Camera::framing(&g.bounds(), w, h)?;
    Ok((g, camera))
}

/// The label of scene `name` in the output: a glTF file's stem ("engine": the engine's).
fn short_name(name: &str, engine: &Path) -> String {
    let path = if name == "engine" {
        engine
    } else {
        Path::new(name)
    };
    path.file_stem()
        .map_or(name.into(), |s| s.to_string_lossy().into_owned())
}

/// The primary rays exactly as the shader forms them (f32, `RayGen`).
fn rays(camera: &Camera) -> (Vec<Vec3>, Vec<Vec3>) {
    let g = camera.ray_gen();
    let (mut o, mut d) = (Vec::new(), Vec::new());
    for row in 0..camera.height() {
        for col in 0..camera.width() {
            let (fx, fy) = (col as f32, row as f32);
            o.push(g.o0 + fx * g.o_dx + fy * g.o_dy);
            d.push((g.d0 + fx * g.d_dx + fy * g.d_dy).normalize());
        }
    }
    (o, d)
}

/// CPU traversal work per ray on every 61st ray (the default method, `mt`, in f32).
fn work(bvh: &Bvh, g: &Geometry, o: &[Vec3], d: &[Vec3]) -> (f64, f64) {
    let mut s = TraversalStats::default();
    let mut n = 0u64;
    for i in (0..o.len()).step_by(61) {
        let test =
            |t: &[Vec3; 3], o: Vec3, d: Vec3| tuvcast::lab::mirror::mt_f32(o, d, t[0], t[1], t[2]);
        bvh.intersect_counted(&g.positions, o[i], d[i], 0.0, f32::INFINITY, test, &mut s);
        n += 1;
    }
    (
        s.nodes_visited as f64 / n as f64,
        s.triangles_tested as f64 / n as f64,
    )
}

/// CPU time of this process so far (all threads, lavapipe's included), in ms. Throughput per
/// CPU second is robust to other processes sharing the cores, which wall time is not. Read in
/// nanoseconds from each live thread's `/proc/self/task/*/schedstat` (time on a CPU), since
/// `/proc/self/stat`'s 10 ms ticks are too coarse for frames of 50–100 ms; the ticks are the
/// fallback where schedstat is missing. Threads that exited between two readings drop out of
/// the sum, which lavapipe's long-lived worker threads do not.
pub fn process_cpu_ms() -> f64 {
    schedstat_ms().unwrap_or_else(stat_ticks_ms)
}

/// Which clock [`process_cpu_ms`] reads here, for the JSON.
fn cpu_clock() -> &'static str {
    if schedstat_ms().is_some() {
        "schedstat_ns"
    } else {
        "stat_ticks_10ms"
    }
}

fn schedstat_ms() -> Option<f64> {
    let mut ns = 0u64;
    for e in std::fs::read_dir("/proc/self/task").ok()? {
        let text = std::fs::read_to_string(e.ok()?.path().join("schedstat")).ok()?;
        ns += text.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(ns as f64 * 1e-6)
}

fn stat_ticks_ms() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) * 10.0
}

impl Row {
    /// A row with the timing columns from `t` over `pixels` rays; the BVH and work columns
    /// zero, for the caller to fill.
    fn timed(
        scene: String,
        triangles: usize,
        (accel, kernel): (&'static str, &'static str),
        pixels: u64,
        t: Timing,
    ) -> Row {
        Row {
            scene,
            triangles,
            accel,
            kernel,
            pixels,
            build_ms: 0.0,
            wide_ms: 0.0,
            nodes: 0,
            depth: 0,
            median_wall_ms: t.wall,
            median_gpu_ms: t.gpu,
            median_cpu_ms: t.cpu,
            mrays_per_s: pixels as f64 / (t.wall * 1e-3) / 1e6,
            mrays_per_cpu_s: pixels as f64 / (t.cpu.max(1.0) * 1e-3) / 1e6,
            hit_pixels: 0,
            nodes_per_ray: 0.0,
            triangles_per_ray: 0.0,
        }
    }
}

fn time_renders(
    r: &mut Renderer,
    s: &GpuScene,
    camera: &Camera,
    repeat: usize,
) -> Result<(Timing, tuvcast::Frame)> {
    let opts = RenderOptions::default();
    let mut frame = r.render(s, camera, &opts)?;
    let (mut wall, mut gpu, mut cpu) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..repeat.max(1) {
        let c0 = process_cpu_ms();
        frame = r.render(s, camera, &opts)?;
        cpu.push(process_cpu_ms() - c0);
        wall.push(r.last_stats().wall_ms);
        gpu.push(r.last_stats().gpu_wall_ms);
    }
    let t = Timing {
        wall: median(wall),
        gpu: median(gpu),
        cpu: median(cpu),
    };
    Ok((t, frame))
}

fn write_npy<T: tuvcast::io::NpyElement>(path: PathBuf, shape: &[usize], data: &[T]) -> Result<()> {
    let f = std::io::BufWriter::new(
        std::fs::File::create(&path).with_context(|| path.display().to_string())?,
    );
    tuvcast::io::write_npy(f, shape, data)?;
    Ok(())
}

/// `--export`: the scene's positions and triangles, the rays, and tuvcast's t and ids (NPY),
/// under `dir`, for benches/embree.
fn export(
    dir: &Path,
    g: &Geometry,
    (o, d): (&[Vec3], &[Vec3]),
    frame: &tuvcast::Frame,
) -> Result<()> {
    std::fs::create_dir_all(dir)?;
    let (w, h) = (frame.width as usize, frame.height as usize);
    let flat = |v: &[Vec3]| -> Vec<f32> { v.iter().flat_map(|p| p.to_array()).collect() };
    let tris: Vec<u32> = g.triangles.iter().flatten().copied().collect();
    write_npy(
        dir.join("positions.npy"),
        &[g.positions.len(), 3],
        &flat(&g.positions),
    )?;
    write_npy(dir.join("triangles.npy"), &[g.triangles.len(), 3], &tris)?;
    write_npy(dir.join("origins.npy"), &[o.len(), 3], &flat(o))?;
    write_npy(dir.join("dirs.npy"), &[d.len(), 3], &flat(d))?;
    write_npy(dir.join("t.npy"), &[h, w], &frame.t)?;
    write_npy(dir.join("ids.npy"), &[h, w], &frame.ids)?;
    Ok(())
}

pub fn run(x: &AccelArgs) -> Result<()> {
    let ViewArgs {
        width: w,
        height: h,
        repeat,
    } = x.view;
    let pixels = w as u64 * h as u64;
    let config = BuildConfig::default()
        .with_max_leaf(x.max_leaf)
        .with_bins(x.bins);
    let mut kernels: Vec<(BvhKernel, Renderer)> = Vec::new();
    for &k in &x.kernels {
        let opts = RayCasterOptions::default()
            .with_bvh_kernel(k)
            .with_packet_side(x.packet_side);
        let r = Renderer::new(opts)?.with_upload_options(
            tuvcast::UploadOptions::with_accel(Accel::Bvh).with_bvh_build(config),
        );
        kernels.push((k, r));
    }
    if kernels.is_empty() {
        bail!("--kernels is empty");
    }
    let first_kernel = kernels[0].0.name();
    let adapter = kernels[0].1.adapter_name();
    let mut rows: Vec<Row> = Vec::new();
    let threads = rayon::current_num_threads();
    let mut rq = if x.ray_query {
        rayquery::RayQueryBench::new(x.rq_timeout_s)?
    } else {
        None
    };
    let mut rq_rows = Vec::new();

    // Crossover: the plain list against the BVH on small spheres.
    let mut plain_r = Renderer::new(RayCasterOptions::default())?
        .with_upload_options(tuvcast::UploadOptions::with_accel(Accel::None));
    let r = &mut kernels[0].1;
    for &n in &x.crossover {
        let (g, camera) = scene(&format!("sphere-{n}"), &x.engine, w, h)?;
        let sp = plain_r.upload(&g)?;
        let (plain_t, _) = time_renders(&mut plain_r, &sp, &camera, repeat)?;
        let bvh = Bvh::build(&g, &config)?;
        let sb =
            GpuScene::upload_bvh_for(r.device(), r.queue(), &g, &bvh, tuvcast::Method::default())?;
        let (bvh_t, _) = time_renders(r, &sb, &camera, repeat)?;
        for (accel, t) in [("none", plain_t), ("bvh", bvh_t)] {
            let is_bvh = accel == "bvh";
            let kernel = if is_bvh { first_kernel } else { "-" };
            let scene = format!("crossover-sphere-{}", g.triangle_count());
            let row = Row {
                build_ms: if is_bvh {
                    bvh.stats().build_time.as_secs_f64() * 1e3
                } else {
                    0.0
                },
                nodes: if is_bvh { bvh.nodes().len() } else { 0 },
                depth: bvh.depth(),
                ..Row::timed(scene, g.triangle_count(), (accel, kernel), pixels, t)
            };
            println!(
                "crossover sphere-{:<8} {:<5} {:>8.1} ms wall {:>8.1} ms cpu {:>8.2} Mrays/s {:>8.2} Mrays/cpu-s",
                g.triangle_count(),
                accel,
                t.wall,
                t.cpu,
                row.mrays_per_s,
                row.mrays_per_cpu_s
            );
            rows.push(row);
        }
    }

    for name in &x.scenes {
        let (g, camera) = scene(name, &x.engine, w, h)?;
        let label = short_name(name, &x.engine);
        let bvh = Bvh::build(&g, &config)?;
        let build_ms = bvh.stats().build_time.as_secs_f64() * 1e3;
        let (o, d) = rays(&camera);
        let (npr, tpr) = work(&bvh, &g, &o, &d);
        let mut first: Option<tuvcast::Frame> = None;
        for (kernel, r) in kernels.iter_mut() {
            let t0 = Instant::now();
            let s = GpuScene::upload_bvh_for(
                r.device(),
                r.queue(),
                &g,
                &bvh,
                tuvcast::Method::default(),
            )?;
            let upload_ms = t0.elapsed().as_secs_f64() * 1e3;
            let wide_ms = s.bvh_info().map_or(0.0, |b| b.wide_ms);
            let (t, frame) = time_renders(r, &s, &camera, repeat)?;
            drop(s);
            if let Some(f) = &first {
                let same_t =
                    f.t.iter()
                        .zip(&frame.t)
                        .all(|(a, b)| a.to_bits() == b.to_bits());
                if f.ids != frame.ids || !same_t {
                    bail!("{label}: the BVH kernels disagree");
                }
            }
            let row = Row {
                build_ms,
                wide_ms,
                nodes: bvh.nodes().len(),
                depth: bvh.depth(),
                hit_pixels: frame.hit_count(),
                nodes_per_ray: npr,
                triangles_per_ray: tpr,
                ..Row::timed(
                    label.clone(),
                    g.triangle_count(),
                    ("bvh", kernel.name()),
                    pixels,
                    t,
                )
            };
            println!(
                "{:<16} {:>9} tris {:<8} build {:>7.1} ms ({threads} thr, upload {:.0} ms, collapse {:.0} ms) {:>7.1} ms wall {:>7.1} ms cpu {:>6.2} Mrays/s {:>6.2} Mrays/cpu-s {:.1} nodes {:.1} tris/ray",
                row.scene, row.triangles, row.kernel, build_ms, upload_ms, wide_ms, t.wall, t.cpu, row.mrays_per_s, row.mrays_per_cpu_s, npr, tpr
            );
            rows.push(row);
            first.get_or_insert(frame);
        }
        let frame = first.unwrap();
        if let Some(q) = rq.as_mut() {
            let row = q.scene(&label, &g, &camera, &frame)?;
            rayquery::print_row(&row);
            rq_rows.push(row);
        }
        if let Some(dir) = &x.export {
            export(&dir.join(&label), &g, (&o, &d), &frame)?;
        }
    }

    // Growth: time at ~1M over time at ~10k (spheres).
    let time_of = |n: usize| {
        rows.iter()
            .filter(|r| r.scene.starts_with("sphere") && r.accel == "bvh")
            .find(|r| r.triangles.abs_diff(n) * 5 < n)
            .map(|r| r.median_wall_ms)
    };
    let growth = match (time_of(10_000), time_of(1_000_000)) {
        (Some(a_t), Some(b_t)) => Some(b_t / a_t),
        _ => None,
    };
    if let Some(g) = growth {
        println!("growth: time at ~1M / time at ~10k triangles (spheres) = {g:.2}");
    }
    println!("adapter: {adapter}; {w}x{h} primary rays, median of {repeat} (render + readback); build on {threads} threads");
    let v = serde_json::json!({
        "adapter": adapter, "width": w, "height": h, "repeat": repeat, "build_threads": threads,
        "max_leaf": x.max_leaf, "bins": x.bins, "growth_1m_over_10k": growth, "rows": rows,
        "cpu_clock": cpu_clock(),
        "ray_query": rq.as_ref().map(|q| serde_json::json!({
            "adapter": q.adapter_name(), "timeout_s": x.rq_timeout_s, "rows": rq_rows,
        })),
    });
    if let Some(p) = &x.json {
        write_json(p, &v)?;
    }
    if let Some(dir) = &x.export {
        write_json(&dir.join("tuvcast.json"), &v)?;
    }
    // A timed-out ray query may still run on the device; dropping it would wait for it.
    if let Some(q) = rq.filter(|q| q.is_stopped()) {
        std::mem::forget(q);
    }
    Ok(())
}
