//! The chart of `tuvcast bench candidates` (`methods_candidates.{png,svg}`, next to the
//! methods charts of [`super::charts`]): per candidate, its kernel time relative to mt97
//! (paired per round, median with the quartiles as a bar) against the holes on rays at shared
//! edges and vertices plus grazing rays, labelled with the real-file and scale-sweep results.
//! The bar is the 95 % interval of the median ratio (see `candidates::Spread`).

use std::path::Path;

use anyhow::Result;
use plotters::prelude::*;
use serde_json::Value;

use super::charts::{font, legend, on_white, plot_err, short, Area, COLORS, SIZE};

/// Draws the chart into `out` from the bench's JSON, or says why not when no font is found.
pub fn draw(out: &Path, font_path: Option<&Path>, json: &Value) -> Result<()> {
    let Some(bytes) = font(font_path) else {
        eprintln!("no TTF font found (give --font); chart not drawn");
        return Ok(());
    };
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    let png = out.join("methods_candidates.png");
    on_white(BitMapBackend::new(&png, SIZE), |root| chart(root, json))?;
    let svg = out.join("methods_candidates.svg");
    on_white(SVGBackend::new(&svg, SIZE), |root| chart(root, json))
}

/// One point: (ratio median, interval low, high), holes (suite 1 + grazing), label.
fn points(json: &Value) -> Vec<((f64, f64, f64), f64, String)> {
    let entries = json["entries"].as_array().cloned().unwrap_or_default();
    entries
        .iter()
        .map(|e| {
            let r = &e["speed"][0]["ratio_to_mt97"];
            let g = |v: &Value, k: &str| v[k].as_f64().unwrap_or(f64::NAN);
            let holes = |s: &str| e[s]["holes"].as_u64().unwrap_or(0);
            let real: u64 = e["real"]
                .as_array()
                .into_iter()
                .flatten()
                .map(|x| x["mask_diff"].as_u64().unwrap_or(0) + x["id_diff"].as_u64().unwrap_or(0))
                .sum();
            let sweep_ok = e["sweep"].as_array().into_iter().flatten().all(|x| {
                ["id_diff", "t_diff", "uv_diff"]
                    .iter()
                    .all(|k| x[*k].as_u64() == Some(0))
            });
            let label = format!(
                "{} {}: {} + {} holes, real px off {real}, sweep {}",
                e["letter"].as_str().unwrap_or(""),
                e["name"].as_str().unwrap_or("?"),
                holes("watertight"),
                holes("grazing"),
                if sweep_ok { "holds" } else { "fails" }
            );
            (
                (g(r, "median"), g(r, "ci95_lo"), g(r, "ci95_hi")),
                (holes("watertight") + holes("grazing")) as f64,
                label,
            )
        })
        .collect()
}

fn chart<DB: DrawingBackend>(root: &Area<DB>, json: &Value) -> Result<()> {
    let pts = points(json);
    let xs = pts
        .iter()
        .flat_map(|p| [p.0 .1, p.0 .2])
        .filter(|x| x.is_finite());
    let (lo, hi) = xs.fold((1.0f64, 1.0f64), |(a, b), x| (a.min(x), b.max(x)));
    let pad = (hi - lo).max(0.05) * 0.2;
    // Head room for the legend above the highest point.
    let ymax = pts.iter().map(|p| p.1).fold(1.0, f64::max) * 1.6;
    let scene = json["entries"][0]["speed"][0]["scene"]
        .as_str()
        .unwrap_or("?");
    let adapter = json["adapter"].as_str().unwrap_or("?");
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!(
                "Default-method candidates: speed vs holes ({})",
                short(adapter)
            ),
            ("sans-serif", 22),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d((lo - pad)..(hi + pad), -0.02 * ymax..ymax)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc(format!(
            "kernel time / mt97's, paired per round, BVH, {scene} (median, bar: its 95 % interval)"
        ))
        .y_desc("holes: suite 1 (edges/vertices) + grazing")
        .draw()
        .map_err(plot_err)?;
    for (i, ((m, p25, p75), y, label)) in pts.into_iter().enumerate() {
        let c = COLORS[i % COLORS.len()];
        chart
            .draw_series([PathElement::new(
                vec![(p25, y), (p75, y)],
                c.stroke_width(2),
            )])
            .map_err(plot_err)?;
        chart
            .draw_series([Circle::new((m, y), 6, c.filled())])
            .map_err(plot_err)?
            .label(label.clone())
            .legend(move |(x, y)| Circle::new((x + 8, y), 5, c.filled()));
        // The name under the point, staggered: points with equal holes share a row.
        let name = label.split(':').next().unwrap_or("").to_string();
        let dy = (0.04 + 0.035 * (i % 2) as f64) * ymax;
        chart
            .draw_series([Text::new(name, (m, y - dy), ("sans-serif", 14))])
            .map_err(plot_err)?;
    }
    legend(&mut chart)
}
