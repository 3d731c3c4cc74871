//! The methods suite's charts, each as PNG and SVG: speed against watertightness
//! (`speed_vs_accuracy`), speed against disagreement with mt-f64 on real files
//! (`real_scenes`) and t error against distance from the origin (`error_vs_distance`).
//! Text needs a TTF font found at run time (`--font`, else DejaVuSans).

use std::path::Path;

use anyhow::Result;
use plotters::prelude::*;

use super::methods::Row;

/// Draws both charts into `out`, or says why not when no font is found.
pub fn draw(out: &Path, font_path: Option<&Path>, rows: &[Row], adapter: &str) -> Result<()> {
    match font(font_path) {
        Some(bytes) => {
            let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
            write_both::<SpeedChart>(out, rows, adapter)?;
            if rows.iter().any(|r| !r.real.is_empty()) {
                write_both::<RealChart>(out, rows, adapter)?;
            }
            write_both::<DistanceChart>(out, rows, adapter)
        }
        None => {
            eprintln!("no TTF font found (give --font); charts not drawn");
            Ok(())
        }
    }
}

pub(super) fn font(given: Option<&Path>) -> Option<&'static [u8]> {
    let candidates = [
        given.map(Path::to_path_buf),
        Some("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf".into()),
    ];
    candidates
        .into_iter()
        .flatten()
        .find_map(|p| std::fs::read(p).ok())
        .map(|v| &*Box::leak(v.into_boxed_slice()))
}

pub(super) const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// A chart that draws on any plotters backend, so it can be written as PNG and as SVG.
trait Chart {
    /// The file name without extension.
    const STEM: &'static str;
    fn draw<DB: DrawingBackend>(root: &Area<DB>, rows: &[Row], adapter: &str) -> Result<()>;
}

pub(super) type Area<DB> = DrawingArea<DB, plotters::coord::Shift>;

pub(super) const SIZE: (u32, u32) = (900, 600);

/// Writes chart `C` as `out/STEM.png` and `out/STEM.svg`.
fn write_both<C: Chart>(out: &Path, rows: &[Row], adapter: &str) -> Result<()> {
    let png = out.join(format!("{}.png", C::STEM));
    on_white(BitMapBackend::new(&png, SIZE), |root| {
        C::draw(root, rows, adapter)
    })?;
    let svg = out.join(format!("{}.svg", C::STEM));
    on_white(SVGBackend::new(&svg, SIZE), |root| {
        C::draw(root, rows, adapter)
    })
}

/// Runs `draw` on a white canvas of `backend` and writes the result.
pub(super) fn on_white<DB: DrawingBackend>(
    backend: DB,
    draw: impl FnOnce(&Area<DB>) -> Result<()>,
) -> Result<()> {
    let root = backend.into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    draw(&root)?;
    root.present().map_err(plot_err)
}

/// The legend box both charts draw in their upper left corner.
pub(super) fn legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
) -> Result<()> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(plot_err)
}

/// plotters' errors carry the backend's type; the report only needs the message.
pub(super) fn plot_err(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("{e}")
}

struct SpeedChart;
struct RealChart;
struct DistanceChart;

/// What a speed scatter plots against the speed on the last timed scene: one point per row.
struct Scatter<'a> {
    title: String,
    y_desc: &'static str,
    /// The y value (a percentage) and the legend label of a row.
    y: &'a dyn Fn(&Row) -> f64,
    label: &'a dyn Fn(&Row) -> String,
    /// The least y range drawn.
    y_min_range: f64,
}

impl Scatter<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, rows: &[&Row]) -> Result<()> {
        let speed = |r: &Row| r.speed.last().map_or(0.0, |s| s.mrays_per_s);
        let xmax = rows.iter().map(|r| speed(r)).fold(0.0, f64::max) * 1.25;
        let ymax = rows
            .iter()
            .map(|r| (self.y)(r))
            .fold(0.0, f64::max)
            .max(self.y_min_range)
            * 1.15;
        let scene = rows
            .first()
            .and_then(|r| r.speed.last())
            .map_or(String::new(), |s| s.scene.clone());
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..xmax, -0.02 * ymax..ymax)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc(format!(
                "Mrays/s, default path (BVH), {scene} (GPU timestamps)"
            ))
            .y_desc(self.y_desc)
            .draw()
            .map_err(plot_err)?;
        for (i, r) in rows.iter().enumerate() {
            let c = COLORS[i % COLORS.len()];
            let p = (speed(r), (self.y)(r));
            chart
                .draw_series([Circle::new(p, 6, c.filled())])
                .map_err(plot_err)?
                .label((self.label)(r))
                .legend(move |(x, y)| Circle::new((x + 8, y), 5, c.filled()));
            chart
                .draw_series([Text::new(
                    r.method.to_string(),
                    (p.0, p.1 + 0.03 * ymax),
                    ("sans-serif", 14),
                )])
                .map_err(plot_err)?;
        }
        legend(&mut chart)
    }
}

impl Chart for SpeedChart {
    const STEM: &'static str = "speed_vs_accuracy";
    fn draw<DB: DrawingBackend>(root: &Area<DB>, rows: &[Row], adapter: &str) -> Result<()> {
        Scatter {
            title: format!("Speed vs watertightness ({})", short(adapter)),
            y_desc: "holes, % of rays at shared edges/vertices",
            y: &|r| 100.0 * r.hole_rate,
            label: &|r| {
                format!(
                    "{} ({} B/tri, t p99 {:.1e})",
                    r.method, r.bytes_per_triangle, r.t_rel.p99
                )
            },
            y_min_range: 1.0,
        }
        .draw(root, &rows.iter().collect::<Vec<_>>())
    }
}

impl Chart for RealChart {
    const STEM: &'static str = "real_scenes";
    fn draw<DB: DrawingBackend>(root: &Area<DB>, rows: &[Row], adapter: &str) -> Result<()> {
        let rows: Vec<&Row> = rows.iter().filter(|r| !r.real.is_empty()).collect();
        let first = rows.first().map_or(&[][..], |r| &r.real[..]);
        let files = first.first().map_or(0, |x| x.files);
        let scales: Vec<String> = first.iter().map(|x| format!("2^{}", x.scale_exp)).collect();
        // Pooled over the scales: lost or invented pixels per pixel the reference hits.
        let diff = |r: &Row| {
            let (d, n) = r
                .real
                .iter()
                .fold((0, 0), |(d, n), x| (d + x.mask_diff, n + x.reference_hits));
            100.0 * d as f64 / n.max(1) as f64
        };
        let per_scale = |r: &Row| -> String {
            r.real
                .iter()
                .map(|x| format!("{:.2}%", 100.0 * x.mask_rate()))
                .collect::<Vec<_>>()
                .join(" / ")
        };
        Scatter {
            title: format!(
                "Speed vs agreement with mt-f64: {files} real files at {} ({})",
                scales.join(", "),
                short(adapter)
            ),
            y_desc: "hit mask differs from mt-f64, % of its hit pixels",
            y: &diff,
            label: &|r| format!("{} ({})", r.method, per_scale(r)),
            y_min_range: 0.1,
        }
        .draw(root, &rows)
    }
}

impl Chart for DistanceChart {
    const STEM: &'static str = "error_vs_distance";
    fn draw<DB: DrawingBackend>(root: &Area<DB>, rows: &[Row], adapter: &str) -> Result<()> {
        let pts = |r: &Row| -> Vec<(f64, f64)> {
            r.far
                .iter()
                .map(|(off, m)| (off.max(1.0), m.t_rel.p99.max(1e-9)))
                .collect()
        };
        let ymax = rows.iter().flat_map(pts).map(|p| p.1).fold(1e-6, f64::max) * 3.0;
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!("t error vs distance from the origin ({})", short(adapter)),
                ("sans-serif", 22),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d((1.0..2e7).log_scale(), (1e-9..ymax).log_scale())
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("scene and camera offset from the origin (unit icosphere, viewed from 3 units)")
            .y_desc("t relative error, p99")
            .x_label_formatter(&|x| format!("{x:.0e}"))
            .y_label_formatter(&|y| format!("{y:.0e}"))
            .draw()
            .map_err(plot_err)?;
        for (i, r) in rows.iter().enumerate() {
            let c = COLORS[i % COLORS.len()];
            chart
                .draw_series(LineSeries::new(pts(r), c.stroke_width(2)))
                .map_err(plot_err)?
                .label(r.method)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2))
                });
            chart
                .draw_series(pts(r).into_iter().map(|p| Circle::new(p, 3, c.filled())))
                .map_err(plot_err)?;
        }
        legend(&mut chart)
    }
}

pub(super) fn short(adapter: &str) -> String {
    adapter
        .split(" (")
        .next()
        .unwrap_or(adapter)
        .chars()
        .take(40)
        .collect()
}
