//! `tuvcast bench kernel` (also plain `tuvcast bench`): brute-force kernel throughput of every
//! method on this adapter, measured side by side in one run.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use tuvcast::{procedural, Method, RayCasterOptions, RenderOptions, Renderer};

use super::{median, object_camera, write_json, ViewArgs};

#[derive(Args, Debug, Clone)]
pub struct KernelArgs {
    #[command(flatten)]
    pub view: ViewArgs,
    /// Scene sizes (UV spheres of about this many triangles), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1000,10000")]
    pub triangles: Vec<usize>,
    /// Methods to run [default: all].
    #[arg(long, value_delimiter = ',', value_parser = crate::cli::render::parse_method)]
    pub method: Vec<Method>,
    /// Also write the results as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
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

pub fn run(a: &KernelArgs) -> Result<()> {
    let ViewArgs {
        width,
        height,
        repeat,
    } = a.view;
    let methods = if a.method.is_empty() {
        Method::ALL.to_vec()
    } else {
        a.method.clone()
    };
    let mut rows = Vec::new();
    let mut adapter = String::new();
    for &n in &a.triangles {
        let g = procedural::uv_sphere_about(n);
        let camera = object_camera(width, height)?;
        for &m in &methods {
            let mut r = Renderer::new(RayCasterOptions::default().with_method(m))?
                .with_upload_options(tuvcast::UploadOptions::with_accel(tuvcast::Accel::None));
            adapter = r.adapter_name();
            let s = r.upload(&g)?;
            r.render(&s, &camera, &RenderOptions::default())?;
            let (mut gpu, mut wall) = (Vec::new(), Vec::new());
            for _ in 0..repeat.max(1) {
                r.render(&s, &camera, &RenderOptions::default())?;
                gpu.push(r.last_stats().gpu_wall_ms);
                wall.push(r.last_stats().wall_ms);
            }
            let tests = r.last_stats().tests as f64;
            let pixels = width as u64 * height as u64;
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
        width, height, repeat
    );
    if let Some(p) = &a.json {
        let v = serde_json::json!({ "adapter": adapter, "width": width, "height": height, "repeat": repeat, "rows": rows });
        write_json(p, &v)?;
    }
    Ok(())
}
