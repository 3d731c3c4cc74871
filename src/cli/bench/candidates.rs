//! `tuvcast bench candidates`: the default method's candidates of issue 10 side by side in one
//! run, on the default path (`Accel::Auto`, so a BVH): `mt97` (the paper), `mt` (the default)
//! and the lab's candidates A, B, C ([`tuvcast::lab::candidates`]). Per entry: kernel speed
//! (GPU timestamps, the entries interleaved round by round, medians and quartiles, and the
//! paired ratio of `mt` to `mt97`), holes at shared edges and vertices (stability suite 1) and
//! on grazing rays (suite 2), real files against `mt-f64` (the `--real-dir` machinery of
//! [`super::real`]) and the scale sweep 2^-40 … 2^40 through the BVH. Writes
//! `methods_candidates.json`, the chart `methods_candidates.{png,svg}` and the Markdown table
//! ([`super::candidates_table`]), which `write_json` puts in its generated region of
//! docs/methods.md ([`super::docs_tables`]).

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use tuvcast::lab::candidates::Candidate;
use tuvcast::lab::count::RayCounter;
use tuvcast::lab::mirror::Tested;
use tuvcast::lab::stability;
use tuvcast::{
    procedural, Camera, Frame, Geometry, GpuContext, GpuScene, Method, RayCaster, RayCasterOptions,
    Renderer, UploadOptions, MISS_ID,
};

use super::methods::{speed_scenes, time_view, SuiteArgs};
use super::real::{self, RealAccuracy};
use super::{candidates_chart, ViewArgs};

#[derive(Args, Clone, Debug)]
pub struct CandidatesArgs {
    /// The timed view; `--repeat` is the number of interleaved rounds (every entry once per
    /// round).
    #[command(flatten)]
    pub view: ViewArgs,
    /// Output folder for the JSON and the chart.
    #[arg(long, default_value = "docs")]
    pub out: PathBuf,
    #[command(flatten)]
    pub suite: SuiteArgs,
}

/// What is compared, in the table's order.
fn entries() -> Vec<Tested> {
    let mut v = vec![Tested::Method(Method::Mt97), Tested::Method(Method::Mt)];
    v.extend(Candidate::ALL.iter().map(|&c| Tested::Candidate(c)));
    v
}

/// The letter and the refusal of an entry, for the table.
fn describe(t: Tested) -> (String, &'static str) {
    match t {
        Tested::Candidate(c) => (c.letter().to_string(), c.refuses()),
        Tested::Method(Method::Mt97) => ("paper".into(), "|det| < 1e-6"),
        Tested::Method(_) => ("chosen".into(), "det == 0"),
    }
}

/// A sample's median, quartiles (nearest rank) and a distribution-free 95 % confidence
/// interval of the median: the order statistics x_(j), x_(k) with j, k = n/2 ∓ 0.98·√n (the
/// binomial's normal approximation), so that "is mt slower than mt97" has an answer that says
/// whether this many rounds resolve it.
#[derive(serde::Serialize, Clone, Copy, Debug, Default)]
pub struct Spread {
    pub median: f64,
    pub p25: f64,
    pub p75: f64,
    pub ci95_lo: f64,
    pub ci95_hi: f64,
    pub samples: usize,
}

impl Spread {
    pub fn of(mut v: Vec<f64>) -> Spread {
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let q = |f: f64| v[((n - 1) as f64 * f).round() as usize];
        let half = 0.98 * (n as f64).sqrt();
        let j = ((n as f64 / 2.0 - half).floor().max(1.0) as usize).min(n) - 1;
        let k = ((n as f64 / 2.0 + 1.0 + half).ceil() as usize).clamp(1, n) - 1;
        Spread {
            median: q(0.5),
            p25: q(0.25),
            p75: q(0.75),
            ci95_lo: v[j],
            ci95_hi: v[k],
            samples: n,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Spread;

    #[test]
    fn spread_brackets_the_median_with_its_interval() {
        let s = Spread::of((1..=101).map(f64::from).collect());
        assert_eq!((s.median, s.p25, s.p75), (51.0, 26.0, 76.0));
        // n = 101: j = floor(50.5 - 9.85) = 40, k = ceil(51.5 + 9.85) = 62 (1-based).
        assert_eq!((s.ci95_lo, s.ci95_hi), (40.0, 62.0));
        let one = Spread::of(vec![3.0]);
        assert_eq!((one.ci95_lo, one.median, one.ci95_hi), (3.0, 3.0, 3.0));
    }
}

#[derive(serde::Serialize, Clone, Debug)]
pub struct SpeedCell {
    pub scene: String,
    pub triangles: usize,
    pub accel: &'static str,
    /// Kernel milliseconds per render (GPU timestamps; wall time where the device has none).
    pub kernel_ms: Spread,
    pub timestamps: bool,
    pub mrays_per_s: f64,
    /// Per round, this entry's kernel time over mt97's of the same round.
    pub ratio_to_mt97: Spread,
}

#[derive(serde::Serialize, Clone, Debug)]
pub struct Holes {
    pub rays: usize,
    pub ref_hit_rays: usize,
    pub holes: usize,
    pub double_hits: usize,
    pub other_triangle: usize,
}

#[derive(serde::Serialize, Clone, Debug)]
pub struct SweepStep {
    pub k: i32,
    /// Pixels whose id (or hit mask) differs from k = 0.
    pub id_diff: usize,
    /// Hit pixels whose t is not t_0·2^k bit for bit.
    pub t_diff: usize,
    pub uv_diff: usize,
}

#[derive(serde::Serialize, Clone, Debug)]
pub struct Entry {
    pub name: &'static str,
    pub letter: String,
    pub refuses: &'static str,
    pub speed: Vec<SpeedCell>,
    pub watertight: Holes,
    pub grazing: Holes,
    pub real: Vec<RealAccuracy>,
    pub sweep: Vec<SweepStep>,
}

#[derive(serde::Serialize)]
struct Report<'a> {
    adapter: String,
    command: String,
    width: u32,
    height: u32,
    rounds: usize,
    real_files: usize,
    entries: &'a [Entry],
}

/// A caster (and so a renderer) whose `intersect()` is `t`'s.
fn caster(device: &wgpu::Device, t: Tested) -> Result<RayCaster> {
    let opts = RayCasterOptions::default().with_method(t.data_method());
    Ok(RayCaster::with_intersector(device, opts, t.intersector())?)
}

fn renderer(t: Tested) -> Result<Renderer> {
    let ctx = GpuContext::new()?;
    let c = caster(&ctx.device, t)?;
    Ok(Renderer::with_caster(ctx, c))
}

pub fn run(a: &CandidatesArgs) -> Result<()> {
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let ctx = GpuContext::new()?;
    let adapter = ctx.adapter_name();
    let list = entries();
    let speed = speed(a, &ctx, &list)?;
    let real_set = real::load_args(&a.suite.real)?;
    let reference = if Method::MtF64.available(&ctx.device) && !real_set.scenes.is_empty() {
        Some(real::render_all(Method::MtF64, &real_set.scenes)?)
    } else {
        eprintln!("mt-f64 unavailable or no real files: no real-file columns");
        None
    };
    let suites: Vec<_> = [stability::watertight(), stability::grazing()].concat();
    let refs: Vec<_> = suites.iter().map(stability::reference).collect();
    let mut out = Vec::new();
    for (i, &t) in list.iter().enumerate() {
        eprintln!("{}: suites, real files, sweep ...", t.name());
        let counter = RayCounter::new(&ctx.device, t)?;
        let mut pool = stability::Pool::default();
        for (case, ex) in suites.iter().zip(&refs) {
            let r = stability::run_case(&ctx.device, &ctx.queue, &counter, case, ex)?;
            pool.add(case, ex, r);
        }
        let sum = pool.summary(false);
        let holes = |s: &str| {
            let m = sum.suite(s).expect("suite was run");
            Holes {
                rays: m.rays,
                ref_hit_rays: m.ref_hit_rays,
                holes: m.holes,
                double_hits: m.double_hits,
                other_triangle: m.other_triangle,
            }
        };
        let real = match &reference {
            Some(e) => {
                let frames = real::render_with(&mut renderer(t)?, &real_set.scenes)?;
                real::compare(&real_set.scenes, &a.suite.real.real_scales, &frames, e)
            }
            None => Vec::new(),
        };
        let (letter, refuses) = describe(t);
        out.push(Entry {
            name: t.name(),
            letter,
            refuses,
            speed: speed.iter().map(|s| s[i].clone()).collect(),
            watertight: holes("watertight"),
            grazing: holes("grazing"),
            real,
            sweep: sweep(t)?,
        });
    }
    let report = Report {
        adapter: adapter.clone(),
        command: super::command_line(),
        width: a.view.width,
        height: a.view.height,
        rounds: a.view.repeat.max(1),
        real_files: real_set.scenes.len() / a.suite.real.real_scales.len().max(1),
        entries: &out,
    };
    let json = serde_json::to_value(&report)?;
    let path = a.out.join("methods_candidates.json");
    super::write_json(&path, &json)?;
    candidates_chart::draw(&a.out, a.suite.font.as_deref(), &json)?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

/// Speed per scene, then per entry: every entry once per round, the order reversed every other
/// round (so neither order nor drift favours one), after one warm-up each.
fn speed(a: &CandidatesArgs, ctx: &GpuContext, list: &[Tested]) -> Result<Vec<Vec<SpeedCell>>> {
    let scenes = speed_scenes(&a.suite, a.view.width, a.view.height)?;
    let ts = ctx
        .device
        .features()
        .contains(wgpu::Features::TIMESTAMP_QUERY);
    let rounds = a.view.repeat.max(1);
    let mut cells = Vec::new();
    for (name, g, cam) in &scenes {
        eprintln!(
            "{name}: {rounds} interleaved rounds of {} entries",
            list.len()
        );
        let mut casters: Vec<RayCaster> = list
            .iter()
            .map(|&t| caster(&ctx.device, t))
            .collect::<Result<_>>()?;
        // One upload serves all: none of them reads per-triangle data (checked by prepare).
        let opts = UploadOptions::default();
        let s = GpuScene::upload_accel(&ctx.device, &ctx.queue, g, &opts, Method::Mt)?;
        for c in casters.iter_mut() {
            time_view(ctx, c, &s, cam)?;
        }
        let mut ms = vec![Vec::new(); list.len()];
        for r in 0..rounds {
            let order: Vec<usize> = if r % 2 == 0 {
                (0..list.len()).collect()
            } else {
                (0..list.len()).rev().collect()
            };
            for i in order {
                let (k, w) = time_view(ctx, &mut casters[i], &s, cam)?;
                ms[i].push(k.unwrap_or(w));
            }
        }
        let px = (cam.width() * cam.height()) as f64;
        cells.push(
            ms.iter()
                .map(|v| {
                    let ratios = v.iter().zip(&ms[0]).map(|(x, y)| x / y).collect();
                    let kernel_ms = Spread::of(v.clone());
                    SpeedCell {
                        scene: name.clone(),
                        triangles: g.triangle_count(),
                        accel: s.accel().name(),
                        mrays_per_s: px / (kernel_ms.median * 1e-3) / 1e6,
                        kernel_ms,
                        timestamps: ts,
                        ratio_to_mt97: Spread::of(ratios),
                    }
                })
                .collect(),
        );
    }
    Ok(cells)
}

/// The scale sweep of tests/gpu/scale_sweep.rs for `t` through `Accel::Auto` (a BVH): the
/// icosphere and its framing camera scaled by 2^k, compared with k = 0.
fn sweep(t: Tested) -> Result<Vec<SweepStep>> {
    const W: u32 = 96;
    const H: u32 = 72;
    let base = procedural::icosphere(3);
    let mut r = renderer(t)?;
    let mut render = |k: i32| -> Result<Frame> {
        let s = 2f32.powi(k);
        let g = Geometry::new(
            base.positions.iter().map(|p| *p * s).collect(),
            base.triangles.clone(),
        );
        let cam = Camera::framing(&g.bounds(), W, H)?;
        let up = r.upload(&g)?;
        Ok(r.render(&up, &cam, &Default::default())?)
    };
    let f0 = render(0)?;
    let ks = (-40..=40).step_by(8).chain([-10, -1, 1, 10]);
    ks.map(|k| {
        let f = render(k)?;
        let s = 2f32.powi(k);
        let mut step = SweepStep {
            k,
            id_diff: 0,
            t_diff: 0,
            uv_diff: 0,
        };
        for i in 0..f0.pixel_count() {
            if f.ids[i] != f0.ids[i] {
                step.id_diff += 1;
            } else if f0.ids[i] != MISS_ID {
                step.t_diff += usize::from(f.t[i].to_bits() != (f0.t[i] * s).to_bits());
                let bits = |uv: [f32; 2]| uv.map(f32::to_bits);
                step.uv_diff += usize::from(bits(f.uv[i]) != bits(f0.uv[i]));
            }
        }
        Ok(step)
    })
    .collect()
}
