//! `tuvcast bench crossover`: where the BVH starts to beat the plain triangle list, measured at
//! every triangle count from `--min` to `--max`, so that `Accel::Auto`'s threshold
//! (`AUTO_BVH_MIN_TRIANGLES`) is a measured number. Kernel time from GPU timestamps; both
//! accelerations cast the same rays over the same triangles, interleaved (list, BVH, BVH,
//! list, ...) so that load on the shared cores falls on both alike; medians per size; two
//! scene families ([`Family`]), the first of which sets the threshold. Writes
//! `crossover.json` and the chart `crossover.{png,svg}` into `--out`; the table in
//! docs/accel.md is rendered from that JSON ([`super::docs_crossover`]).

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use glam::Vec3;
use plotters::prelude::*;
use serde_json::Value;
use tuvcast::gpu::pass::RayCaster;
use tuvcast::{
    procedural, Accel, Geometry, GpuContext, GpuScene, Method, RayCasterOptions, UploadOptions,
};

use super::charts::{self, plot_err, Area};
use super::docs_crossover::{families, str_of, threshold};
use super::{median, methods::time_view, object_camera, write_json, ViewArgs};

#[derive(Args, Debug)]
pub struct CrossoverArgs {
    #[command(flatten)]
    pub view: ViewArgs,
    /// Smallest triangle count.
    #[arg(long, default_value_t = 4)]
    pub min: usize,
    /// Largest triangle count (every count in between is measured).
    #[arg(long, default_value_t = 64)]
    pub max: usize,
    /// Output folder for crossover.json and the chart.
    #[arg(long, default_value = "bench-out")]
    pub out: PathBuf,
    /// Scene families, each measured at every size (the first sets `auto`'s threshold).
    #[arg(long, value_delimiter = ',', default_value = "sheet,soup")]
    pub scenes: Vec<Family>,
    /// TTF font for the chart's text [default: DejaVuSans].
    #[arg(long)]
    pub font: Option<PathBuf>,
}

/// The scene families: each has exactly `n` triangles at every `n` (a UV sphere only comes in
/// steps: 8, 24, 48, ...).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Family {
    /// A sheet facing the camera, a grid of cells of two triangles filled row by row (the last
    /// cell maybe half): depth complexity 1, like the front of a small object.
    Sheet,
    /// `bench accel`'s random soup (triangles of size 30/√n in [−1, 1]³): at these sizes the
    /// triangles are larger than the cube and overlap everywhere, the worst case for a BVH.
    Soup,
}

impl Family {
    fn name(self) -> &'static str {
        match self {
            Family::Sheet => "sheet",
            Family::Soup => "soup",
        }
    }

    fn geometry(self, n: usize) -> Geometry {
        match self {
            Family::Soup => procedural::random_soup(n, 0x5EED, 30.0 / (n.max(1) as f32).sqrt()),
            Family::Sheet => sheet(n),
        }
    }
}

/// `n` triangles on a grid over [−1, 1]², slightly bowed in z so that no box is flat.
fn sheet(n: usize) -> Geometry {
    let cols = ((n as f64 / 2.0).sqrt().ceil() as usize).max(1);
    let rows = n.div_ceil(2 * cols);
    let p = |i: usize, j: usize| {
        let (x, y) = (
            2.0 * i as f32 / cols as f32 - 1.0,
            2.0 * j as f32 / rows as f32 - 1.0,
        );
        Vec3::new(x, y, -0.2 * (x * x + y * y))
    };
    let (mut pos, mut tris) = (Vec::new(), Vec::new());
    'cells: for j in 0..rows {
        for i in 0..cols {
            let k = pos.len() as u32;
            pos.extend([p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)]);
            for t in [[k, k + 1, k + 2], [k, k + 2, k + 3]] {
                if tris.len() == n {
                    break 'cells;
                }
                tris.push(t);
            }
        }
    }
    Geometry::new(pos, tris)
}

pub fn run(a: &CrossoverArgs) -> Result<()> {
    if a.min == 0 || a.max < a.min {
        bail!("--min must be at least 1 and --max at least --min");
    }
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let ctx = GpuContext::new()?;
    if !ctx
        .device
        .features()
        .contains(wgpu::Features::TIMESTAMP_QUERY)
    {
        bail!(
            "{}: no TIMESTAMP_QUERY, so no kernel times",
            ctx.adapter_name()
        );
    }
    let method = Method::default();
    let mut caster = RayCaster::new(&ctx.device, RayCasterOptions::default().with_method(method))?;
    let camera = object_camera(a.view.width, a.view.height)?;
    // Every (family, size), each uploaded as the plain list and as a BVH.
    let mut cases = Vec::new();
    for &fam in &a.scenes {
        for n in a.min..=a.max {
            let g = fam.geometry(n);
            assert_eq!(g.triangle_count(), n, "{} of {n}", fam.name());
            let up = |accel| {
                GpuScene::upload_accel(
                    &ctx.device,
                    &ctx.queue,
                    &g,
                    &UploadOptions::with_accel(accel),
                    method,
                )
            };
            cases.push((fam, n, [up(Accel::None)?, up(Accel::Bvh)?]));
        }
    }
    let kernel_ms = |caster: &mut RayCaster, s: &GpuScene| -> Result<f64> {
        let (k, _wall) = time_view(&ctx, caster, s, &camera)?;
        k.context("no timestamps were resolved")
    };
    // One warm-up of every pipeline and scene.
    for (_, _, pair) in &cases {
        for s in pair {
            kernel_ms(&mut caster, s)?;
        }
    }
    let mut samples = vec![[Vec::new(), Vec::new()]; cases.len()];
    for rep in 0..a.view.repeat.max(1) {
        for (i, (_, _, pair)) in cases.iter().enumerate() {
            // Alternate which goes first, so neither always runs on a warmer cache.
            let order = if (rep + i) % 2 == 0 { [0, 1] } else { [1, 0] };
            for k in order {
                samples[i][k].push(kernel_ms(&mut caster, &pair[k])?);
            }
        }
    }
    let mut families = Vec::new();
    for &fam in &a.scenes {
        let rows: Vec<Value> = cases
            .iter()
            .zip(&samples)
            .filter(|((f, _, _), _)| *f == fam)
            .map(|((_, n, _), [none, bvh])| {
                let (mn, mb) = (median(none.clone()), median(bvh.clone()));
                println!(
                    "{} {n:>4} triangles: list {mn:>8.3} ms, BVH {mb:>8.3} ms (kernel, median of {}), BVH/list {:.3}",
                    fam.name(),
                    none.len(),
                    mb / mn
                );
                serde_json::json!({
                    "triangles": n,
                    "none_kernel_ms": mn,
                    "bvh_kernel_ms": mb,
                    "bvh_over_none": mb / mn,
                    "none_samples_ms": none,
                    "bvh_samples_ms": bvh,
                })
            })
            .collect();
        let from = crossover(&rows);
        match from {
            Some(n) => println!(
                "{}: the BVH is faster at every size from {n} triangles",
                fam.name()
            ),
            None => println!("{}: the BVH is not faster at the largest size", fam.name()),
        }
        families.push(serde_json::json!({
            "scene": fam.name(), "crossover": from, "rows": rows,
        }));
    }
    let v = serde_json::json!({
        "command": std::env::args().collect::<Vec<_>>().join(" "),
        "adapter": ctx.adapter_name(),
        "width": a.view.width,
        "height": a.view.height,
        "repeat": a.view.repeat,
        "method": method.name(),
        "bvh_kernel": RayCasterOptions::default().bvh_kernel.name(),
        "timing": "kernel time from GPU timestamps (compute pass start to end), median",
        "families": families,
    });
    let json = a.out.join("crossover.json");
    write_json(&json, &v)?;
    let now = tuvcast::accel::AUTO_BVH_MIN_TRIANGLES;
    if threshold(&v) != Some(now as u64) {
        println!(
            "AUTO_BVH_MIN_TRIANGLES (src/accel/policy.rs) is {now}; this run measured {}",
            threshold(&v).map_or("no crossover".into(), |n| n.to_string())
        );
    }
    match charts::font(a.font.as_deref()) {
        Some(bytes) => {
            let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
            draw(&a.out, &v)?;
        }
        None => eprintln!("no TTF font found (give --font); chart not drawn"),
    }
    println!("wrote {}", a.out.display());
    Ok(())
}

/// The smallest size from which the BVH's median is below the list's at every larger size
/// measured (`None` where it is not at the largest).
fn crossover(rows: &[Value]) -> Option<usize> {
    let mut from = None;
    for r in rows.iter().rev() {
        if r["bvh_kernel_ms"].as_f64()? < r["none_kernel_ms"].as_f64()? {
            from = r["triangles"].as_u64().map(|n| n as usize);
        } else {
            break;
        }
    }
    from
}

/// `crossover.{png,svg}`: both kernel times against the triangle count, per family.
fn draw(out: &Path, v: &Value) -> Result<()> {
    let png = out.join("crossover.png");
    charts::on_white(BitMapBackend::new(&png, charts::SIZE), |root| plot(root, v))?;
    let svg = out.join("crossover.svg");
    charts::on_white(SVGBackend::new(&svg, charts::SIZE), |root| plot(root, v))
}

fn plot<DB: DrawingBackend>(root: &Area<DB>, v: &Value) -> Result<()> {
    let mut lines = Vec::new();
    for f in families(v)? {
        let rows = f["rows"].as_array().context("rows")?;
        for (k, label) in [("none_kernel_ms", "plain list"), ("bvh_kernel_ms", "BVH")] {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter_map(|r| Some((r["triangles"].as_f64()?, r[k].as_f64()?)))
                .collect();
            lines.push((format!("{}, {label}", str_of(f, "scene")), pts));
        }
    }
    let xmax = lines
        .iter()
        .flat_map(|l| &l.1)
        .map(|p| p.0)
        .fold(1.0, f64::max)
        + 1.0;
    let ymax = lines
        .iter()
        .flat_map(|l| &l.1)
        .map(|p| p.1)
        .fold(0.0, f64::max)
        * 1.15;
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!(
                "Plain list vs BVH, kernel time ({})",
                charts::short(str_of(v, "adapter"))
            ),
            ("sans-serif", 22),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..xmax, 0.0..ymax.max(1e-3))
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc("triangles")
        .y_desc(format!(
            "ms per {}x{} frame, median (GPU timestamps)",
            v["width"], v["height"]
        ))
        .draw()
        .map_err(plot_err)?;
    for (i, (label, pts)) in lines.into_iter().enumerate() {
        let c = charts::COLORS[i % charts::COLORS.len()];
        chart
            .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
            .map_err(plot_err)?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2)));
        chart
            .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, c.filled())))
            .map_err(plot_err)?;
    }
    charts::legend(&mut chart)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(n: usize, none: f64, bvh: f64) -> Value {
        serde_json::json!({"triangles": n, "none_kernel_ms": none, "bvh_kernel_ms": bvh})
    }

    #[test]
    fn every_sheet_has_exactly_n_triangles() {
        for n in 1..=70 {
            let g = sheet(n);
            assert_eq!(g.triangle_count(), n);
            assert!(g
                .triangles
                .iter()
                .flatten()
                .all(|&i| (i as usize) < g.positions.len()));
        }
    }

    #[test]
    fn crossover_is_where_the_bvh_stays_faster() {
        let rows = [
            row(4, 1.0, 2.0),
            row(5, 2.0, 1.0),
            row(6, 2.0, 3.0),
            row(7, 3.0, 2.0),
        ];
        assert_eq!(crossover(&rows), Some(7));
        assert_eq!(crossover(&rows[..3]), None);
        assert_eq!(crossover(&rows[1..2]), Some(5));
    }
}
