//! `tuvcast bench methods`: every intersection method on the stability suite and on real
//! scenes, side by side in one run. Speed is measured on the default path (`Accel::Auto`, so a
//! BVH for both timed scenes); accuracy on real files against `mt-f64` ([`super::real`]).
//! Writes `methods.csv`, `methods.json`, `methods_far.csv` ([`super::tables`]) and the charts
//! `speed_vs_accuracy`, `real_scenes` and `error_vs_distance` (`.png`, `.svg`,
//! [`super::charts`]) into `--out`.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use tuvcast::gpu::pass::{create_targets, RayCaster, RayCasterOptions, RenderOptions, Targets};
use tuvcast::lab::accuracy::{self, Metrics};
use tuvcast::lab::count::RayCounter;
use tuvcast::lab::stability;
use tuvcast::{procedural, Camera, Geometry, GpuContext, GpuScene, Method, UploadOptions};

use super::real::{self, RealAccuracy, RealArgs};
use super::{charts, median, object_camera, tables, ViewArgs, ENGINE};

#[derive(Args, Clone, Debug)]
pub struct MethodsArgs {
    #[command(flatten)]
    pub view: ViewArgs,
    /// Methods to run [default: all].
    #[arg(long = "method", value_delimiter = ',', value_parser = crate::cli::render::parse_method)]
    pub methods: Vec<Method>,
    /// Output folder for the CSV, JSON and charts.
    #[arg(long, default_value = "docs")]
    pub out: PathBuf,
    #[command(flatten)]
    pub suite: SuiteArgs,
}

/// The scenes and chart font of the methods-style suites (`bench methods`, `bench
/// candidates`): the timed real scene and procedural sphere, and the real files.
#[derive(Args, Clone, Debug)]
pub struct SuiteArgs {
    /// The real scene of the speed columns.
    #[arg(long, default_value = ENGINE)]
    pub scene: PathBuf,
    /// The real files of the accuracy columns.
    #[command(flatten)]
    pub real: RealArgs,
    /// Triangles of the procedural mesh of the speed columns.
    #[arg(long, default_value_t = 100_000)]
    pub procedural_triangles: usize,
    /// A TTF font for the charts' text [default: DejaVuSans].
    #[arg(long)]
    pub font: Option<PathBuf>,
}

/// The timed scenes of the speed columns, each with its camera for a `width × height` view:
/// `--scene` (left out, with a message, where it does not load) and the procedural sphere.
pub fn speed_scenes(
    a: &SuiteArgs,
    width: u32,
    height: u32,
) -> Result<Vec<(String, Geometry, Camera)>> {
    let mut scenes = Vec::new();
    match tuvcast::load(&a.scene, &Default::default()) {
        Ok(s) => {
            let cam = Camera::framing(&s.bounds(), width, height)?;
            let name = a.scene.file_stem().unwrap_or_default().to_string_lossy();
            scenes.push((name.into_owned(), s.geometry(), cam));
        }
        Err(e) => eprintln!("{}: {e}; left out", a.scene.display()),
    }
    let g = procedural::uv_sphere_about(a.procedural_triangles);
    let cam = object_camera(width, height)?;
    scenes.push((format!("uv-sphere-{}", g.triangle_count()), g, cam));
    Ok(scenes)
}

#[derive(serde::Serialize, Clone)]
pub struct SpeedRow {
    pub scene: String,
    pub triangles: usize,
    pub method: &'static str,
    /// The acceleration the default path chose for the scene.
    pub accel: &'static str,
    pub mrays_per_s: f64,
    pub kernel_ms: Option<f64>,
    pub wall_ms: f64,
}

/// One method's figures: what the tables and charts show.
#[derive(serde::Serialize, Clone)]
pub struct Row {
    pub method: &'static str,
    pub adapter: String,
    pub bytes_per_triangle: u64,
    pub extra_bytes_per_triangle: usize,
    pub precomputes: &'static str,
    /// Mrays/s on each real scene, in `scenes` order.
    pub speed: Vec<SpeedRow>,
    /// Suite 1 (watertight): holes and double hits per reference-hit ray.
    pub hole_rate: f64,
    pub double_hit_rate: f64,
    /// Every suite but `surface` pooled (also for the t and uv errors).
    pub all_hole_rate: f64,
    /// Suite 6: rays whose nearest hit is their start triangle.
    pub self_hits: usize,
    pub t_rel: accuracy::Dist,
    pub t_ulps: accuracy::Dist,
    pub uv_abs: accuracy::Dist,
    pub nonfinite: u64,
    pub gpu_cpu_classification: f64,
    pub gpu_cpu_bitwise_plain: f64,
    pub gpu_cpu_bitwise_fused: f64,
    pub per_suite: Vec<(String, Metrics)>,
    pub far: Vec<(f64, Metrics)>,
    /// Real files against mt-f64, one per `--real-scale` (empty where mt-f64 is not
    /// available).
    pub real: Vec<RealAccuracy>,
}

/// Kernel time of one view from GPU timestamps (None without TIMESTAMP_QUERY), and wall time.
pub(super) fn time_view(
    ctx: &GpuContext,
    caster: &mut RayCaster,
    scene: &GpuScene,
    camera: &Camera,
) -> Result<(Option<f64>, f64)> {
    let (device, queue) = (&ctx.device, &ctx.queue);
    let [d, b, i] = create_targets(
        device,
        camera.width(),
        camera.height(),
        wgpu::TextureUsages::empty(),
    );
    let targets = Targets::new(&d, &b, &i);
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
        Some(q) => Some(timestamp_ms(device, queue, &q, n)?),
    };
    Ok((kernel, wall))
}

/// The summed kernel time in ms of the `n / 2` (begin, end) timestamp pairs in `q`.
pub(super) fn timestamp_ms(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    q: &wgpu::QuerySet,
    n: u32,
) -> Result<f64> {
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
    enc.resolve_query_set(q, 0..n, &resolve, 0);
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
    Ok(v.chunks(2)
        .map(|p| p[1].saturating_sub(p[0]) as f64 * period * 1e-6)
        .sum())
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
    let scenes = speed_scenes(&a.suite, a.view.width, a.view.height)?;

    let cases = stability::all();
    eprintln!(
        "computing the exact reference for {} cases ...",
        cases.len()
    );
    let refs: Vec<_> = cases.iter().map(stability::reference).collect();
    let real_set = real::load_args(&a.suite.real)?;
    eprintln!(
        "real scenes: {} renders of files with geometry ({} invalid, {} refused, {} without triangles left out)",
        real_set.scenes.len(),
        real_set.invalid,
        real_set.refused,
        real_set.empty
    );
    let real_ref = if Method::MtF64.available(&ctx.device) && !real_set.scenes.is_empty() {
        Some(real::render_all(Method::MtF64, &real_set.scenes)?)
    } else {
        None
    };

    let steps = methods.len() as u64
        * (scenes.len() as u64 * (a.view.repeat as u64 + 1) + cases.len() as u64);
    let bar = ProgressBar::new(steps).with_style(ProgressStyle::with_template(
        "{bar:40} {pos}/{len} {msg} [{elapsed}]",
    )?);
    let mut rows = Vec::new();
    for &m in &methods {
        bar.set_message(m.name());
        let mut speed = Vec::new();
        for (name, g, cam) in &scenes {
            let mut caster =
                RayCaster::new(&ctx.device, RayCasterOptions::default().with_method(m))?;
            // The default path: what `tuvcast render` does with this scene.
            let s =
                GpuScene::upload_accel(&ctx.device, &ctx.queue, g, &UploadOptions::default(), m)?;
            time_view(&ctx, &mut caster, &s, cam)?; // warm-up
            bar.inc(1);
            let (mut k, mut w) = (Vec::new(), Vec::new());
            for _ in 0..a.view.repeat.max(1) {
                let (kt, wt) = time_view(&ctx, &mut caster, &s, cam)?;
                k.extend(kt);
                w.push(wt);
                bar.inc(1);
            }
            let kernel_ms = (!k.is_empty()).then(|| median(k));
            let wall_ms = median(w);
            let px = (cam.width() * cam.height()) as f64;
            speed.push(SpeedRow {
                scene: name.clone(),
                triangles: g.triangle_count(),
                method: m.name(),
                accel: s.accel().name(),
                mrays_per_s: px / (kernel_ms.unwrap_or(wall_ms) * 1e-3) / 1e6,
                kernel_ms,
                wall_ms,
            });
        }
        let counter = RayCounter::new(&ctx.device, m)?;
        let mut pool = stability::Pool::default();
        for (case, ex) in cases.iter().zip(&refs) {
            let r = stability::run_case(&ctx.device, &ctx.queue, &counter, case, ex)?;
            pool.add(case, ex, r);
            bar.inc(1);
        }
        let real = match &real_ref {
            Some(e) => {
                let frames = real::render_all(m, &real_set.scenes)?;
                real::compare(&real_set.scenes, &a.suite.real.real_scales, &frames, e)
            }
            None => Vec::new(),
        };
        let sum = pool.summary(m == Method::Mt97Cull);
        let (all, wt) = (&sum.all, sum.suite("watertight").unwrap());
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
            self_hits: sum.self_hits,
            t_rel: all.t_rel,
            t_ulps: all.t_ulps,
            uv_abs: all.uv_abs,
            nonfinite: all.nonfinite,
            gpu_cpu_classification: sum.classification,
            gpu_cpu_bitwise_plain: sum.bitwise_plain,
            gpu_cpu_bitwise_fused: sum.bitwise_fused,
            per_suite: sum.per_suite.clone(),
            far: sum.far.clone(),
            real,
        });
    }
    bar.finish_and_clear();
    let fma = accuracy::probe_fma(&ctx.device, &ctx.queue)?;
    tables::write(a, &rows, &adapter, &fma)?;
    charts::draw(&a.out, a.suite.font.as_deref(), &rows, &adapter)
}
