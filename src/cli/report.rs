//! `tuvcast bench --suite methods`: every intersection method on the stability suite and on
//! real scenes, side by side in one run. Writes `methods.csv`, `methods.json`,
//! `methods_far.csv`, and the charts `speed_vs_accuracy.{png,svg}` and
//! `error_vs_distance.{png,svg}` into `--out`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use glam::DVec3;
use indicatif::{ProgressBar, ProgressStyle};
use plotters::prelude::*;
use tuvcast::accuracy::{self, measure, Metrics};
use tuvcast::gpu::pass::{create_targets, RayCaster, RayCasterOptions, RenderOptions, Targets};
use tuvcast::lab::count::{CountOut, RayCounter};
use tuvcast::{procedural, stability, Camera, Geometry, GpuContext, GpuScene, Method};

/// Options of the methods suite.
#[derive(Clone, Debug)]
pub struct MethodsArgs {
    pub out: PathBuf,
    pub width: u32,
    pub height: u32,
    pub repeat: usize,
    pub scene: Option<PathBuf>,
    pub procedural_triangles: usize,
    pub methods: Vec<Method>,
    pub font: Option<PathBuf>,
}

#[derive(serde::Serialize, Clone)]
struct SpeedRow {
    scene: String,
    triangles: usize,
    method: &'static str,
    mrays_per_s: f64,
    kernel_ms: Option<f64>,
    wall_ms: f64,
}

#[derive(serde::Serialize, Clone)]
struct Row {
    method: &'static str,
    adapter: String,
    bytes_per_triangle: u64,
    extra_bytes_per_triangle: usize,
    precomputes: &'static str,
    /// Mrays/s on each real scene, in `scenes` order.
    speed: Vec<SpeedRow>,
    /// Suite 1 (watertight): holes and double hits per reference-hit ray.
    hole_rate: f64,
    double_hit_rate: f64,
    /// Every suite but `surface` pooled (also for the t and uv errors).
    all_hole_rate: f64,
    /// Suite 6: rays whose nearest hit is their start triangle.
    self_hits: usize,
    t_rel: accuracy::Dist,
    t_ulps: accuracy::Dist,
    uv_abs: accuracy::Dist,
    nonfinite: u64,
    gpu_cpu_classification: f64,
    gpu_cpu_bitwise_plain: f64,
    gpu_cpu_bitwise_fused: f64,
    per_suite: Vec<(String, Metrics)>,
    far: Vec<(f64, Metrics)>,
}

/// Kernel time of one view from GPU timestamps (None without TIMESTAMP_QUERY), and wall time.
fn time_view(
    ctx: &GpuContext,
    caster: &mut RayCaster,
    scene: &GpuScene,
    camera: &Camera,
) -> Result<(Option<f64>, f64)> {
    let (device, queue) = (&ctx.device, &ctx.queue);
    let [d, b, i] = create_targets(
        device,
        camera.width,
        camera.height,
        wgpu::TextureUsages::empty(),
    );
    let targets = Targets {
        depth: &d,
        bary: &b,
        ids: &i,
    };
    let plan = caster
        .prepare(
            device,
            queue,
            scene,
            camera,
            &targets,
            &RenderOptions::default(),
        )?
        .clone();
    let ranges = plan.split(tuvcast::gpu::renderer::DEFAULT_TESTS_PER_SUBMIT);
    let ts = device.features().contains(wgpu::Features::TIMESTAMP_QUERY);
    let n = 2 * ranges.len() as u32;
    let qs = ts.then(|| {
        device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("tuvcast bench"),
            ty: wgpu::QueryType::Timestamp,
            count: n,
        })
    });
    let start = Instant::now();
    for (k, r) in ranges.iter().enumerate() {
        let mut enc = device.create_command_encoder(&Default::default());
        let tw = qs.as_ref().map(|q| wgpu::ComputePassTimestampWrites {
            query_set: q,
            beginning_of_pass_write_index: Some(2 * k as u32),
            end_of_pass_write_index: Some(2 * k as u32 + 1),
        });
        caster.encode_range(&mut enc, r.clone(), tw)?;
        queue.submit([enc.finish()]);
        device.poll(wgpu::PollType::wait_indefinitely())?;
    }
    let wall = start.elapsed().as_secs_f64() * 1e3;
    let kernel = match qs {
        None => None,
        Some(q) => {
            let size = 8 * n as u64;
            let resolve = device.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let rb = device.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let mut enc = device.create_command_encoder(&Default::default());
            enc.resolve_query_set(&q, 0..n, &resolve, 0);
            enc.copy_buffer_to_buffer(&resolve, 0, &rb, 0, size);
            queue.submit([enc.finish()]);
            let slice = rb.slice(..);
            slice.map_async(wgpu::MapMode::Read, |_| {});
            device.poll(wgpu::PollType::wait_indefinitely())?;
            let v: Vec<u64> = bytemuck::pod_collect_to_vec(
                &slice
                    .get_mapped_range()
                    .map_err(|e| anyhow::anyhow!("{e:?}"))?,
            );
            let period = queue.get_timestamp_period() as f64;
            Some(
                v.chunks(2)
                    .map(|p| p[1].saturating_sub(p[0]) as f64 * period * 1e-6)
                    .sum(),
            )
        }
    };
    Ok((kernel, wall))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

pub fn run(a: &MethodsArgs) -> Result<()> {
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let ctx = GpuContext::new()?;
    let adapter = ctx.adapter_name();
    let methods: Vec<Method> = if a.methods.is_empty() {
        Method::ALL.to_vec()
    } else {
        a.methods.clone()
    };
    let methods: Vec<Method> = methods
        .into_iter()
        .filter(|m| {
            let ok = m.available(&ctx.device);
            if !ok {
                eprintln!(
                    "{}: not available on {adapter} (needs SHADER_F64), left out",
                    m.name()
                );
            }
            ok
        })
        .collect();

    // Real scenes.
    let mut scenes: Vec<(String, Geometry, Camera)> = Vec::new();
    let engine = a.scene.clone().unwrap_or_else(|| {
        "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb".into()
    });
    match tuvcast::load(&engine, &Default::default()) {
        Ok(s) => {
            let cam = Camera::framing(&s.bounds(), a.width, a.height)?;
            scenes.push((
                engine
                    .file_stem()
                    .unwrap_or_default()
                    .to_string_lossy()
                    .into_owned(),
                s.geometry(),
                cam,
            ));
        }
        Err(e) => eprintln!("{}: {e}; left out", engine.display()),
    }
    let g = procedural::uv_sphere_about(a.procedural_triangles);
    let c2w = tuvcast::look_at(DVec3::new(0.0, 0.3, 2.6), DVec3::ZERO, DVec3::Y)?;
    scenes.push((
        format!("uv-sphere-{}", g.triangle_count()),
        g,
        Camera::perspective_vfov(a.width, a.height, 50.0, c2w)?,
    ));

    let cases = stability::all();
    eprintln!(
        "computing the exact reference for {} cases ...",
        cases.len()
    );
    let refs: Vec<_> = cases.iter().map(stability::reference).collect();

    let steps =
        methods.len() as u64 * (scenes.len() as u64 * (a.repeat as u64 + 1) + cases.len() as u64);
    let bar = ProgressBar::new(steps).with_style(ProgressStyle::with_template(
        "{bar:40} {pos}/{len} {msg} [{elapsed}]",
    )?);
    let mut rows = Vec::new();
    for &m in &methods {
        bar.set_message(m.name());
        let mut speed = Vec::new();
        for (name, g, cam) in &scenes {
            let mut caster = RayCaster::new(
                &ctx.device,
                RayCasterOptions {
                    method: m,
                    ..Default::default()
                },
            )?;
            let s = GpuScene::upload_for(&ctx.device, &ctx.queue, g, m)?;
            time_view(&ctx, &mut caster, &s, cam)?; // warm-up
            bar.inc(1);
            let (mut k, mut w) = (Vec::new(), Vec::new());
            for _ in 0..a.repeat.max(1) {
                let (kt, wt) = time_view(&ctx, &mut caster, &s, cam)?;
                k.extend(kt);
                w.push(wt);
                bar.inc(1);
            }
            let kernel_ms = (!k.is_empty()).then(|| median(k));
            let wall_ms = median(w);
            let px = (cam.width * cam.height) as f64;
            speed.push(SpeedRow {
                scene: name.clone(),
                triangles: g.triangle_count(),
                method: m.name(),
                mrays_per_s: px / (kernel_ms.unwrap_or(wall_ms) * 1e-3) / 1e6,
                kernel_ms,
                wall_ms,
            });
        }
        let counter = RayCounter::new(&ctx.device, m)?;
        let mut pooled: Vec<(String, Vec<CountOut>, Vec<Vec<accuracy::ExactHit>>)> = Vec::new();
        let (mut agree, mut plain_bits, mut fused_bits, mut total) =
            (0usize, 0usize, 0usize, 0usize);
        let mut far = Vec::new();
        let mut self_hits = 0;
        for (case, ex) in cases.iter().zip(&refs) {
            let r = stability::run_case(&ctx.device, &ctx.queue, &counter, case, ex)?;
            agree += r.gpu_vs_cpu_plain.classification;
            plain_bits += r.gpu_vs_cpu_plain.bitwise;
            fused_bits += r.gpu_vs_cpu_fused.bitwise;
            total += r.gpu_vs_cpu_plain.rays;
            self_hits += r.self_hits;
            if case.suite == "far" {
                far.push((case.param, r.gpu.clone()));
            }
            let s = GpuScene::upload_for(&ctx.device, &ctx.queue, &case.geometry, m)?;
            let out = counter.run(
                &ctx.device,
                &ctx.queue,
                &s,
                &case.rays,
                case.t_min,
                f32::INFINITY,
            )?;
            match pooled.iter_mut().find(|p| p.0 == case.suite) {
                Some(p) => {
                    p.1.extend(out);
                    p.2.extend(ex.iter().cloned());
                }
                None => pooled.push((case.suite.to_string(), out, ex.clone())),
            }
            bar.inc(1);
        }
        let cull = m == Method::Mt97Cull;
        let per_suite: Vec<(String, Metrics)> = pooled
            .iter()
            .map(|(s, o, e)| (s.clone(), measure(o, e, cull)))
            .collect();
        // Pooled over every suite but `surface`, whose self-intersections are counted apart.
        let kept = || pooled.iter().filter(|p| p.0 != "surface");
        let all_out: Vec<CountOut> = kept().flat_map(|p| p.1.iter().copied()).collect();
        let all_ex: Vec<Vec<accuracy::ExactHit>> =
            kept().flat_map(|p| p.2.iter().cloned()).collect();
        let all = measure(&all_out, &all_ex, cull);
        let wt = &per_suite.iter().find(|p| p.0 == "watertight").unwrap().1;
        rows.push(Row {
            method: m.name(),
            adapter: adapter.clone(),
            bytes_per_triangle: tuvcast::gpu::scene::TRIANGLE_BYTES
                + m.extra_bytes_per_triangle() as u64,
            extra_bytes_per_triangle: m.extra_bytes_per_triangle(),
            precomputes: m.precomputes(),
            speed,
            hole_rate: wt.hole_rate(),
            double_hit_rate: wt.double_hit_rate(),
            all_hole_rate: all.hole_rate(),
            self_hits,
            t_rel: all.t_rel,
            t_ulps: all.t_ulps,
            uv_abs: all.uv_abs,
            nonfinite: all.nonfinite,
            gpu_cpu_classification: agree as f64 / total.max(1) as f64,
            gpu_cpu_bitwise_plain: plain_bits as f64 / total.max(1) as f64,
            gpu_cpu_bitwise_fused: fused_bits as f64 / total.max(1) as f64,
            per_suite,
            far,
        });
    }
    bar.finish_and_clear();
    let fma = accuracy::probe_fma(&ctx.device, &ctx.queue)?;
    write_tables(a, &rows, &adapter, &fma)?;
    match font(a.font.as_deref()) {
        Some(bytes) => {
            let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
            charts(&a.out, &rows, &adapter)?;
        }
        None => eprintln!("no TTF font found (give --font); charts not drawn"),
    }
    Ok(())
}

fn font(given: Option<&Path>) -> Option<&'static [u8]> {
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

fn write_tables(
    a: &MethodsArgs,
    rows: &[Row],
    adapter: &str,
    fma: &accuracy::FmaReport,
) -> Result<()> {
    let mut csv = String::from("method,scene,triangles,mrays_per_s,kernel_ms,wall_ms,hole_rate,double_hit_rate,all_suites_hole_rate,t_rel_p50,t_rel_p99,t_rel_max,t_ulps_p50,t_ulps_p99,t_ulps_max,uv_abs_p50,uv_abs_p99,uv_abs_max,nonfinite,bytes_per_triangle,gpu_cpu_classification,gpu_cpu_bitwise,adapter\n");
    for r in rows {
        for s in &r.speed {
            csv += &format!(
                "{},{},{},{:.6},{},{:.2},{:.6},{:.6},{:.6},{:.3e},{:.3e},{:.3e},{:.2},{:.2},{:.2},{:.3e},{:.3e},{:.3e},{},{},{:.6},{:.6},\"{}\"\n",
                r.method, s.scene, s.triangles, s.mrays_per_s, s.kernel_ms.map_or("".into(), |k| format!("{k:.2}")), s.wall_ms, r.hole_rate, r.double_hit_rate, r.all_hole_rate,
                r.t_rel.p50, r.t_rel.p99, r.t_rel.max, r.t_ulps.p50, r.t_ulps.p99, r.t_ulps.max, r.uv_abs.p50, r.uv_abs.p99, r.uv_abs.max, r.nonfinite, r.bytes_per_triangle,
                r.gpu_cpu_classification, r.gpu_cpu_bitwise_plain, adapter
            );
        }
    }
    std::fs::write(a.out.join("methods.csv"), csv)?;
    let mut far =
        String::from("method,offset,t_rel_p50,t_rel_p99,t_rel_max,hole_rate,other_triangle\n");
    for r in rows {
        for (off, m) in &r.far {
            far += &format!(
                "{},{:e},{:.3e},{:.3e},{:.3e},{:.6},{}\n",
                r.method,
                off,
                m.t_rel.p50,
                m.t_rel.p99,
                m.t_rel.max,
                m.hole_rate(),
                m.other_triangle
            );
        }
    }
    std::fs::write(a.out.join("methods_far.csv"), far)?;
    let v = serde_json::json!({
        "adapter": adapter,
        "image": [a.width, a.height],
        "repeat": a.repeat,
        "fma": fma,
        "command": std::env::args().collect::<Vec<_>>().join(" "),
        "rows": rows,
    });
    std::fs::write(
        a.out.join("methods.json"),
        serde_json::to_string_pretty(&v)?,
    )?;
    println!(
        "{:<17} {:>10} {:>10} {:>9} {:>9} {:>10} {:>10} {:>10} {:>5} {:>5}",
        "method",
        "Mrays/s[0]",
        "Mrays/s[1]",
        "holes",
        "doubles",
        "t p50",
        "t p99",
        "t max",
        "B/tri",
        "self"
    );
    for r in rows {
        let sp: Vec<String> = r
            .speed
            .iter()
            .map(|s| format!("{:.5}", s.mrays_per_s))
            .collect();
        println!(
            "{:<17} {:>10} {:>10} {:>8.3}% {:>8.3}% {:>10.2e} {:>10.2e} {:>10.2e} {:>5} {:>5}",
            r.method,
            sp.first().cloned().unwrap_or_default(),
            sp.get(1).cloned().unwrap_or_default(),
            100.0 * r.hole_rate,
            100.0 * r.double_hit_rate,
            r.t_rel.p50,
            r.t_rel.p99,
            r.t_rel.max,
            r.bytes_per_triangle,
            r.self_hits
        );
    }
    println!(
        "adapter: {adapter}; fma: {fma:?}; wrote {}",
        a.out.display()
    );
    Ok(())
}

const COLORS: [RGBColor; 7] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];

fn charts(out: &Path, rows: &[Row], adapter: &str) -> Result<()> {
    let png = out.join("speed_vs_accuracy.png");
    speed_chart(
        BitMapBackend::new(&png, (900, 600)).into_drawing_area(),
        rows,
        adapter,
    )?;
    let svg = out.join("speed_vs_accuracy.svg");
    speed_chart(
        SVGBackend::new(&svg, (900, 600)).into_drawing_area(),
        rows,
        adapter,
    )?;
    let png = out.join("error_vs_distance.png");
    distance_chart(
        BitMapBackend::new(&png, (900, 600)).into_drawing_area(),
        rows,
        adapter,
    )?;
    let svg = out.join("error_vs_distance.svg");
    distance_chart(
        SVGBackend::new(&svg, (900, 600)).into_drawing_area(),
        rows,
        adapter,
    )?;
    Ok(())
}

fn speed_chart<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    rows: &[Row],
    adapter: &str,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e}"))?;
    let speed = |r: &Row| r.speed.last().map_or(0.0, |s| s.mrays_per_s);
    let xmax = rows.iter().map(speed).fold(0.0, f64::max) * 1.25;
    let ymax = rows
        .iter()
        .map(|r| 100.0 * r.hole_rate)
        .fold(0.0, f64::max)
        .max(1.0)
        * 1.15;
    let scene = rows
        .first()
        .and_then(|r| r.speed.last())
        .map_or(String::new(), |s| s.scene.clone());
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("Speed vs watertightness ({})", short(adapter)),
            ("sans-serif", 22),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..xmax, -0.02 * ymax..ymax)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    chart
        .configure_mesh()
        .x_desc(format!("Mrays/s, brute force, {scene} (GPU timestamps)"))
        .y_desc("holes, % of rays at shared edges/vertices")
        .draw()
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    for (i, r) in rows.iter().enumerate() {
        let c = COLORS[i % COLORS.len()];
        let p = (speed(r), 100.0 * r.hole_rate);
        chart
            .draw_series([Circle::new(p, 6, c.filled())])
            .map_err(|e| anyhow::anyhow!("{e}"))?
            .label(format!(
                "{} ({} B/tri, t p99 {:.1e})",
                r.method, r.bytes_per_triangle, r.t_rel.p99
            ))
            .legend(move |(x, y)| Circle::new((x + 8, y), 5, c.filled()));
        chart
            .draw_series([Text::new(
                r.method.to_string(),
                (p.0, p.1 + 0.03 * ymax),
                ("sans-serif", 14),
            )])
            .map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    root.present().map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(())
}

fn distance_chart<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    rows: &[Row],
    adapter: &str,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e}"))?;
    let pts = |r: &Row| -> Vec<(f64, f64)> {
        r.far
            .iter()
            .map(|(off, m)| (off.max(1.0), m.t_rel.p99.max(1e-9)))
            .collect()
    };
    let ymax = rows.iter().flat_map(pts).map(|p| p.1).fold(1e-6, f64::max) * 3.0;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("t error vs distance from the origin ({})", short(adapter)),
            ("sans-serif", 22),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d((1.0..2e7).log_scale(), (1e-9..ymax).log_scale())
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    chart
        .configure_mesh()
        .x_desc("scene and camera offset from the origin (unit icosphere, viewed from 3 units)")
        .y_desc("t relative error, p99")
        .x_label_formatter(&|x| format!("{x:.0e}"))
        .y_label_formatter(&|y| format!("{y:.0e}"))
        .draw()
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    for (i, r) in rows.iter().enumerate() {
        let c = COLORS[i % COLORS.len()];
        chart
            .draw_series(LineSeries::new(pts(r), c.stroke_width(2)))
            .map_err(|e| anyhow::anyhow!("{e}"))?
            .label(r.method)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2)));
        chart
            .draw_series(pts(r).into_iter().map(|p| Circle::new(p, 3, c.filled())))
            .map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    root.present().map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(())
}

fn short(adapter: &str) -> String {
    adapter
        .split(" (")
        .next()
        .unwrap_or(adapter)
        .chars()
        .take(40)
        .collect()
}
