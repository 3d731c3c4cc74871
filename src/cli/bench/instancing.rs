//! `tuvcast bench instancing`: issue 12's figures for two-level acceleration, in one run.
//!
//! 1. Speed ([`super::instancing_speed`]): two levels against the flattened BVH, side by side,
//!    interleaved, on 2CylinderEngine and on the 1,000-instance field, and the 10,000 × 82k
//!    field in two levels only (its flattened form is refused; the refusal is recorded).
//! 2. The crossover for `Accel::Auto` ([`super::instancing_sweep`]): instance count × mesh
//!    size, the drawn/held ratio from which two levels are no slower.
//! 3. The top-level update ([`super::instancing_update`]) of the 10,000 instances.
//! 4. Memory ([`super::instancing_memory`]): the 10,000-instance scene's GPU bytes by part,
//!    its flattened form's, and the peak RSS of a `tuvcast render` of it.
//!
//! Writes `instancing.json` into `--out`; the tables in docs/instancing.md are rendered from
//! it ([`super::instancing_docs`], registered in [`super::docs_tables`]).

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use tuvcast::lab::instanced::{bench_10k, bench_1k, InstancedLayout};
use tuvcast::{GpuContext, LoadOptions};

use super::instancing_speed::pair;
use super::instancing_sweep::{self, SweepSpec};
use super::{instancing_memory, instancing_update, ViewArgs, ENGINE};

/// Two levels' goal against flat where flat fits (issue 12).
pub const GOAL_RATIO: f64 = 1.3;

#[derive(Args, Debug, Clone)]
pub struct InstancingArgs {
    /// The timed view of the speed figures; `--repeat` is the number of interleaved rounds
    /// (each acceleration once per round) of every timed case.
    #[command(flatten)]
    pub view: ViewArgs,
    /// Output folder for instancing.json.
    #[arg(long, default_value = "bench-out")]
    pub out: PathBuf,
    /// The real scene timed flat and in two levels.
    #[arg(long, default_value = ENGINE)]
    pub engine: PathBuf,
    /// Mesh sizes of the crossover sweep (about this many triangles per sphere).
    #[arg(long, value_delimiter = ',', default_value = "80,1000,20000")]
    pub sweep_meshes: Vec<usize>,
    /// The sweep's largest instance count (it runs 1, 2, 4, … up to this): by default far
    /// enough that the smallest mesh's flattened form reaches about `--sweep-max-flat-drawn`.
    #[arg(long, default_value_t = 32_768)]
    pub sweep_max_instances: usize,
    /// The sweep times flat only up to this many drawn triangles (its host build is the slow
    /// part of a sweep).
    #[arg(long, default_value_t = 3_000_000)]
    pub sweep_max_flat_drawn: usize,
    /// The sweep's image (smaller than the speed figures' so that it stays short).
    #[arg(long, default_value_t = 512)]
    pub sweep_width: u32,
    #[arg(long, default_value_t = 384)]
    pub sweep_height: u32,
    /// Rounds of the top-level update (each: two updates and a frame).
    #[arg(long, default_value_t = 9)]
    pub update_repeat: usize,
    /// Where the memory figure's GLB and render go [default: a folder in the system's temp
    /// directory].
    #[arg(long)]
    pub work: Option<PathBuf>,
}

#[derive(serde::Serialize)]
struct Report {
    adapter: String,
    command: String,
    goal_ratio: f64,
    speed: Vec<super::instancing_speed::Pair>,
    sweep: instancing_sweep::Sweep,
    update: instancing_update::Update,
    memory: instancing_memory::Memory,
}

/// The grid's spacing over the sphere's radius in the lab's fields: the update moves each
/// instance by at most a tenth of it.
const FIELD_SPACING: f64 = 3.0;

pub fn run(a: &InstancingArgs) -> Result<()> {
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let ctx = GpuContext::new()?;
    let (w, h, rounds) = (a.view.width, a.view.height, a.view.repeat.max(1));
    let mut speed = Vec::new();
    match tuvcast::load(&a.engine, &LoadOptions::default()) {
        Ok(s) => {
            let cam = tuvcast::Camera::framing(&s.bounds(), w, h)?;
            let name = a.engine.file_stem().unwrap_or_default().to_string_lossy();
            speed.push(pair(&ctx, &name, &s, &cam, rounds, Ok(()), true)?.0);
        }
        Err(e) => eprintln!("{}: {e}; left out", a.engine.display()),
    }
    let field = |name: &str, l: &InstancedLayout| -> Result<_> {
        pair(
            &ctx,
            name,
            &l.scene()?,
            &l.camera(w, h)?,
            rounds,
            Ok(()),
            true,
        )
    };
    speed.push(field("bench_1k", &bench_1k())?.0);
    let big = bench_10k();
    let (p, mut two) = field("bench_10k", &big)?;
    speed.push(p);

    let worlds: Vec<glam::DMat4> = big.worlds().map(|(_, m)| m).collect();
    let cam = big.camera(w, h)?;
    let step = FIELD_SPACING / 10.0;
    let update = instancing_update::run(&ctx, &mut two, &worlds, step, &cam, a.update_repeat)?;
    let work = a
        .work
        .clone()
        .unwrap_or_else(|| std::env::temp_dir().join("tuvcast-bench-instancing"));
    let scratch = update.pass_scratch_bytes;
    let memory = instancing_memory::run("bench_10k", &big, &two, scratch, &work, w, h)?;
    drop(two);

    let spec = SweepSpec {
        meshes: a.sweep_meshes.clone(),
        max_instances: a.sweep_max_instances,
        max_flat_drawn: a.sweep_max_flat_drawn,
        width: a.sweep_width,
        height: a.sweep_height,
        rounds,
    };
    let sweep = instancing_sweep::run(&ctx, &spec)?;
    let report = Report {
        adapter: ctx.adapter_name(),
        command: super::command_line(),
        goal_ratio: GOAL_RATIO,
        speed,
        sweep,
        update,
        memory,
    };
    let path = a.out.join("instancing.json");
    super::write_json(&path, &serde_json::to_value(&report)?)?;
    eprintln!("wrote {}", path.display());
    Ok(())
}
