//! `tuvcast bench crossover`: where the BVH starts to beat the plain triangle list, measured at
//! every triangle count from `--min` to `--max`, so that `Accel::Auto`'s threshold
//! (`AUTO_BVH_MIN_TRIANGLES`) is a measured number. Kernel time from GPU timestamps; both
//! accelerations cast the same rays over the same triangles, interleaved (list, BVH, BVH,
//! list, ...) so that load on the shared cores falls on both alike; medians per size. Writes
//! `crossover.json` and the chart `crossover.{png,svg}` into `--out`; the table in
//! docs/accel.md is rendered from that JSON ([`markdown`], `tuvcast bench tables`).

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use plotters::prelude::*;
use serde_json::Value;
use tuvcast::gpu::pass::RayCaster;
use tuvcast::{procedural, Accel, GpuContext, GpuScene, Method, RayCasterOptions, UploadOptions};

use super::charts::{self, plot_err, Area};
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
    /// TTF font for the chart's text [default: DejaVuSans].
    #[arg(long)]
    pub font: Option<PathBuf>,
}

/// The scene of `n` triangles: `bench accel`'s random soup (triangles of size 30/√n in
/// [−1, 1]³, so every size has about the same depth complexity), which has exactly `n`
/// triangles at every `n`, where a UV sphere only comes in steps.
fn soup(n: usize) -> tuvcast::Geometry {
    procedural::random_soup(n, 0x5EED, 30.0 / (n.max(1) as f32).sqrt())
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
    let mut caster = RayCaster::new(
        &ctx.device,
        RayCasterOptions {
            method,
            ..Default::default()
        },
    )?;
    let camera = object_camera(a.view.width, a.view.height)?;
    let sizes: Vec<usize> = (a.min..=a.max).collect();
    let mut scenes = Vec::new();
    for &n in &sizes {
        let g = soup(n);
        let up = |accel| {
            GpuScene::upload_accel(
                &ctx.device,
                &ctx.queue,
                &g,
                &UploadOptions::with_accel(accel),
                method,
            )
        };
        scenes.push([up(Accel::None)?, up(Accel::Bvh)?]);
    }
    let kernel_ms = |caster: &mut RayCaster, s: &GpuScene| -> Result<f64> {
        let (k, _wall) = time_view(&ctx, caster, s, &camera)?;
        k.context("no timestamps were resolved")
    };
    // One warm-up of every pipeline and scene.
    for pair in &scenes {
        for s in pair {
            kernel_ms(&mut caster, s)?;
        }
    }
    let mut samples = vec![[Vec::new(), Vec::new()]; sizes.len()];
    for rep in 0..a.view.repeat.max(1) {
        for (i, pair) in scenes.iter().enumerate() {
            // Alternate which goes first, so neither always runs on a warmer cache.
            let order = if (rep + i) % 2 == 0 { [0, 1] } else { [1, 0] };
            for k in order {
                samples[i][k].push(kernel_ms(&mut caster, &pair[k])?);
            }
        }
    }
    let rows: Vec<Value> = sizes
        .iter()
        .zip(&samples)
        .map(|(&n, [none, bvh])| {
            let (mn, mb) = (median(none.clone()), median(bvh.clone()));
            println!(
                "{n:>4} triangles: list {mn:>8.3} ms, BVH {mb:>8.3} ms (kernel, median of {}), BVH/list {:.3}",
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
    let crossover = crossover(&rows);
    match crossover {
        Some(n) => println!("crossover: the BVH is faster at every size from {n} triangles"),
        None => println!("crossover: the BVH is not faster at the largest size"),
    }
    let v = serde_json::json!({
        "command": std::env::args().collect::<Vec<_>>().join(" "),
        "adapter": ctx.adapter_name(),
        "width": a.view.width,
        "height": a.view.height,
        "repeat": a.view.repeat,
        "method": method.name(),
        "scene": "procedural::random_soup(n, 0x5EED, 30/sqrt(n)), bench accel's soup",
        "timing": "kernel time from GPU timestamps (compute pass start to end), median",
        "crossover": crossover,
        "rows": rows,
    });
    let json = a.out.join("crossover.json");
    write_json(&json, &v)?;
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

/// The table of `crossover.json`: one line per size.
pub fn markdown(v: &Value) -> Result<String> {
    let mut out = String::from(
        "| triangles | list kernel ms | BVH kernel ms | BVH / list | faster |\n|---:|---:|---:|---:|---|\n",
    );
    for r in v["rows"].as_array().context("rows")? {
        let (n, b) = (num(r, "none_kernel_ms")?, num(r, "bvh_kernel_ms")?);
        out += &format!(
            "| {} | {n:.3} | {b:.3} | {:.2} | {} |\n",
            r["triangles"],
            b / n,
            if b < n { "BVH" } else { "list" }
        );
    }
    let from = match v["crossover"].as_u64() {
        Some(n) => format!("the BVH is faster at every size from **{n}** triangles"),
        None => "the BVH is not faster at the largest size".into(),
    };
    out += &format!(
        "\n{}×{} primary rays, `{}`, {} of {} per size, list and BVH interleaved; {} ({}).\n",
        v["width"],
        v["height"],
        str_of(v, "method"),
        str_of(v, "timing"),
        v["repeat"],
        from,
        str_of(v, "adapter"),
    );
    Ok(out)
}

fn num(r: &Value, k: &str) -> Result<f64> {
    r[k].as_f64()
        .with_context(|| format!("{k} is not a number"))
}

fn str_of<'a>(v: &'a Value, k: &str) -> &'a str {
    v[k].as_str().unwrap_or("?")
}

/// `crossover.{png,svg}`: both kernel times against the triangle count.
fn draw(out: &Path, v: &Value) -> Result<()> {
    let png = out.join("crossover.png");
    charts::on_white(BitMapBackend::new(&png, charts::SIZE), |root| plot(root, v))?;
    let svg = out.join("crossover.svg");
    charts::on_white(SVGBackend::new(&svg, charts::SIZE), |root| plot(root, v))
}

fn plot<DB: DrawingBackend>(root: &Area<DB>, v: &Value) -> Result<()> {
    let rows = v["rows"].as_array().context("rows")?;
    let series = |k: &str| -> Vec<(f64, f64)> {
        rows.iter()
            .filter_map(|r| Some((r["triangles"].as_f64()?, r[k].as_f64()?)))
            .collect()
    };
    let (none, bvh) = (series("none_kernel_ms"), series("bvh_kernel_ms"));
    let xmax = none.iter().map(|p| p.0).fold(1.0, f64::max) + 1.0;
    let ymax = none.iter().chain(&bvh).map(|p| p.1).fold(0.0, f64::max) * 1.15;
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
        .x_desc("triangles (random soup)")
        .y_desc(format!(
            "ms per {}x{} frame, median (GPU timestamps)",
            v["width"], v["height"]
        ))
        .draw()
        .map_err(plot_err)?;
    for (i, (label, pts)) in [
        ("plain list (--accel none)", none),
        ("BVH (--accel bvh)", bvh),
    ]
    .into_iter()
    .enumerate()
    {
        let c = charts::COLORS[i];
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
