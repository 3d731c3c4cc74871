//! `tuvcast bench views`: many views of one scene (issue 14, item 5). Per scene (a real model
//! and a UV sphere of about 1M triangles) and view count N (1, 4, 16 by default), three ways
//! to get N images of one size, timed side by side in one run, interleaved, medians:
//!
//! * `render_many`: one upload (and BVH build) and one [`Renderer::render_many`];
//! * `singles`: N times an upload and a [`Renderer::render`], as a user calling a one-view API
//!   N times pays;
//! * `reuse`: one upload and N [`Renderer::render`] calls on it.
//!
//! Each time is the whole call, readback included (what the caller waits for), on one
//! renderer (the pipelines are built once, before the timing). Writes `views.json` (with
//! `--out`) for docs/views.md's table ([`super::views_table`]).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use clap::Args;
use glam::DVec3;
use serde_json::{json, Value};
use tuvcast::{
    Accel, Bounds, Camera, GpuScene, Projection, RayCasterOptions, RenderOptions, Renderer,
    UploadOptions,
};

use super::median;

#[derive(Args, Debug)]
pub struct ViewsArgs {
    /// The real scene [default: assimp's 2CylinderEngine, else the bundled scene].
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// About this many triangles in the sphere (K/M suffixes).
    #[arg(long, default_value = "1M", value_parser = crate::cli::limit_args::parse_count)]
    pub sphere: u64,
    /// The view counts, comma-separated.
    #[arg(long, default_value = "1,4,16", value_delimiter = ',')]
    pub views: Vec<u32>,
    #[arg(long, default_value_t = 320)]
    pub width: u32,
    #[arg(long, default_value_t = 240)]
    pub height: u32,
    /// Timed runs of each way (the median is reported), after one warm-up run.
    #[arg(long, default_value_t = 5)]
    pub repeat: usize,
    /// Write views.json here (docs/ re-renders docs/views.md's table).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `n` cameras on a ring around `bounds`, each looking at its centre from a little above.
pub fn ring(bounds: &Bounds, n: u32, w: u32, h: u32) -> Result<Vec<Camera>> {
    let c = bounds.center();
    let r = (bounds.max - bounds.min).length().max(1e-6) * 0.9;
    (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            let eye = c + DVec3::new(a.cos() * r, 0.35 * r, a.sin() * r);
            let pose = tuvcast::look_at(eye, c, DVec3::Y)?;
            let p = Projection::from_vfov(w, h, 50f64.to_radians());
            Ok(Camera::new(w, h, p, pose)?)
        })
        .collect()
}

/// How a case uploads its scene (the upload is part of what the three ways time).
type Upload = Box<dyn Fn(&Renderer) -> tuvcast::Result<GpuScene>>;

/// A scene the three ways upload.
struct Case {
    name: String,
    triangles: usize,
    upload: Upload,
    bounds: Bounds,
}

fn cases(a: &ViewsArgs) -> Result<Vec<Case>> {
    let path = a.scene.clone().or_else(|| {
        let engine = PathBuf::from(super::ENGINE);
        engine.exists().then_some(engine)
    });
    let (scene, name) = crate::cli::load_scene(path.as_deref(), None)?;
    let sphere = tuvcast::procedural::uv_sphere_about(a.sphere as usize);
    let label = name
        .file_name()
        .map_or("scene".into(), |n| n.to_string_lossy().into_owned());
    Ok(vec![
        Case {
            name: label,
            triangles: scene.triangle_count(),
            bounds: scene.bounds(),
            upload: Box::new(move |r| r.upload_scene(&scene)),
        },
        Case {
            name: "UV sphere".into(),
            triangles: sphere.triangles.len(),
            bounds: sphere.bounds(),
            upload: Box::new(move |r| r.upload(&sphere)),
        },
    ])
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

pub fn run(a: &ViewsArgs) -> Result<()> {
    let mut r = Renderer::new(RayCasterOptions::default())?
        .with_upload_options(UploadOptions::with_accel(Accel::Auto));
    let opts = RenderOptions::default();
    let mut scenes = Vec::new();
    for case in cases(a)? {
        let mut rows = Vec::new();
        let mut accel = String::new();
        for &n in &a.views {
            let cams = ring(&case.bounds, n, a.width, a.height)?;
            let (mut many, mut singles, mut reuse, mut upload) = (vec![], vec![], vec![], vec![]);
            let mut hits = (0, 0);
            for i in 0..=a.repeat {
                let t = Instant::now();
                let gpu = (case.upload)(&r)?;
                let up = ms(t);
                let stack = r.render_many(&gpu, &cams, &opts)?;
                let m = ms(t);
                accel = gpu.accel().name().to_string();
                drop(gpu);

                let t = Instant::now();
                let mut single_hits = 0;
                for c in &cams {
                    let gpu = (case.upload)(&r)?;
                    single_hits += r.render(&gpu, c, &opts)?.hit_count();
                }
                let s = ms(t);

                let t = Instant::now();
                let gpu = (case.upload)(&r)?;
                for c in &cams {
                    r.render(&gpu, c, &opts)?;
                }
                let u = ms(t);
                if i > 0 {
                    many.push(m);
                    singles.push(s);
                    reuse.push(u);
                    upload.push(up);
                }
                hits = (stack.all.hit_count(), single_hits);
            }
            // The same pixels hit both ways (the tests check every bit; this guards the bench).
            anyhow::ensure!(
                hits.0 == hits.1,
                "{}: render_many hit {} pixels, the singles {}",
                case.name,
                hits.0,
                hits.1
            );
            let (m, s, u) = (median(many), median(singles), median(reuse));
            eprintln!(
                "{} x{n}: render_many {m:.1} ms, singles {s:.1} ms ({:.2}x), reuse {u:.1} ms ({:.2}x)",
                case.name,
                s / m,
                u / m
            );
            rows.push(json!({
                "views": n,
                "render_many_ms": m,
                "singles_ms": s,
                "reuse_ms": u,
                "upload_ms": median(upload),
                "hit_pixels": hits.0,
            }));
        }
        scenes.push(json!({
            "scene": case.name,
            "triangles": case.triangles,
            "accel": accel,
            "cases": rows,
        }));
    }
    let v: Value = json!({
        "command": super::command_line(),
        "adapter": r.adapter_name(),
        "width": a.width,
        "height": a.height,
        "repeat": a.repeat,
        "scenes": scenes,
    });
    super::emit(
        &v,
        &super::views_table::markdown(&v),
        a.out.as_deref(),
        "views.json",
    )
}
