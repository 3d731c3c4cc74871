//! `tuvcast bench`: kernel throughput on this adapter, measured side by side in one run.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use glam::DVec3;
use tuvcast::{procedural, Camera, Method, RayCasterOptions, RenderOptions, Renderer};

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Image width.
    #[arg(long, default_value_t = 1024)]
    pub width: u32,
    /// Image height.
    #[arg(long, default_value_t = 768)]
    pub height: u32,
    /// Scene sizes (UV spheres of about this many triangles), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1000,10000")]
    pub triangles: Vec<usize>,
    /// Timed renders per case (the median is reported), after one warm-up render.
    #[arg(long, default_value_t = 5)]
    pub repeat: usize,
    /// Methods to run [default: all].
    #[arg(long, value_delimiter = ',', value_parser = super::render::parse_method)]
    pub method: Vec<Method>,
    /// Also write the results as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// `kernel` (default): brute-force G tests/s on UV spheres (--triangles). `methods`: every
    /// intersection method on the stability suite and on real scenes, with tables and charts
    /// (see src/cli/report.rs; use a small image, e.g. --width 128 --height 96). `accel`: the
    /// BVH on scenes from 1k to 1M triangles, with the plain list for the crossover (see
    /// docs/accel.md).
    #[arg(long, default_value = "kernel", value_parser = ["kernel", "methods", "accel"])]
    pub suite: String,
    /// `--suite methods`: output folder for the CSV, JSON and charts.
    #[arg(long, default_value = "docs")]
    pub out: PathBuf,
    /// `--suite methods`: the real scene [default: assimp's 2CylinderEngine.glb].
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// `--suite methods`: triangles of the procedural mesh.
    #[arg(long, default_value_t = 100_000)]
    pub procedural_triangles: usize,
    /// `--suite methods`: a TTF font for the charts' text [default: DejaVuSans].
    #[arg(long)]
    pub font: Option<PathBuf>,
    #[command(flatten)]
    pub accel: super::bench_accel::AccelBenchArgs,
}

#[derive(serde::Serialize)]
struct Row {
    scene: String,
    triangles: usize,
    method: &'static str,
    pixels: u64,
    median_gpu_ms: f64,
    median_wall_ms: f64,
    g_tests_per_s: f64,
    mrays_per_s: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

pub fn run(a: &BenchArgs) -> Result<()> {
    match a.suite.as_str() {
        "kernel" => {}
        "accel" => return super::bench_accel::run(a),
        "methods" => {
            return super::report::run(&super::report::MethodsArgs {
                out: a.out.clone(),
                width: a.width,
                height: a.height,
                repeat: a.repeat,
                scene: a.scene.clone(),
                procedural_triangles: a.procedural_triangles,
                methods: a.method.clone(),
                font: a.font.clone(),
            })
        }
        s => anyhow::bail!("unknown suite {s:?}: kernel, methods or accel"),
    }
    let methods = if a.method.is_empty() {
        Method::ALL.to_vec()
    } else {
        a.method.clone()
    };
    let mut rows = Vec::new();
    let mut adapter = String::new();
    for &n in &a.triangles {
        let g = procedural::uv_sphere_about(n);
        // The sphere fills most of the view, as a model in a viewer would.
        let c2w = tuvcast::look_at(DVec3::new(0.0, 0.3, 2.6), DVec3::ZERO, DVec3::Y)?;
        let camera = Camera::perspective_vfov(a.width, a.height, 50.0, c2w)?;
        for &m in &methods {
            let mut r = Renderer::new(RayCasterOptions {
                method: m,
                ..Default::default()
            })?
            .with_upload_options(tuvcast::UploadOptions::with_accel(tuvcast::Accel::None));
            adapter = r.adapter_name();
            let s = r.upload(&g)?;
            r.render(&s, &camera, &RenderOptions::default())?;
            let (mut gpu, mut wall) = (Vec::new(), Vec::new());
            for _ in 0..a.repeat.max(1) {
                r.render(&s, &camera, &RenderOptions::default())?;
                gpu.push(r.last_stats().gpu_wall_ms);
                wall.push(r.last_stats().wall_ms);
            }
            let tests = r.last_stats().tests as f64;
            let pixels = a.width as u64 * a.height as u64;
            let gms = median(gpu);
            let row = Row {
                scene: format!("uv-sphere-{}", g.triangle_count()),
                triangles: g.triangle_count(),
                method: m.name(),
                pixels,
                median_gpu_ms: gms,
                median_wall_ms: median(wall),
                g_tests_per_s: tests / (gms * 1e-3) / 1e9,
                mrays_per_s: pixels as f64 / (gms * 1e-3) / 1e6,
            };
            println!(
                "{:<18} {:<10} {:>9.1} ms gpu {:>9.1} ms wall {:>7.3} G tests/s {:>8.2} Mrays/s",
                row.scene,
                row.method,
                row.median_gpu_ms,
                row.median_wall_ms,
                row.g_tests_per_s,
                row.mrays_per_s
            );
            rows.push(row);
        }
    }
    println!(
        "adapter: {adapter}; {}x{}, median of {}",
        a.width, a.height, a.repeat
    );
    if let Some(p) = &a.json {
        let v = serde_json::json!({ "adapter": adapter, "width": a.width, "height": a.height, "repeat": a.repeat, "rows": rows });
        std::fs::write(p, serde_json::to_string_pretty(&v)?)?;
    }
    Ok(())
}
