//! `tuvcast bench`: throughput and accuracy measurements, one subcommand per suite, each with
//! its own flags: `kernel` (the default when no suite is named), `methods`, `candidates`,
//! `accel`, `crossover`, `instancing`, `cli` and `rays`; `peer-scene` writes a scene for scripts/peers/; `tables` re-renders every generated table in README.md and docs/
//! from the committed JSON ([`docs_tables`]).
//! `--suite NAME` still works as a hidden alias for the subcommand (see [`suite_alias`]).

pub mod accel;
pub mod candidates;
pub mod candidates_chart;
pub mod candidates_table;
pub mod charts;
pub mod cli;
pub mod cli_table;
pub mod crossover;
pub mod docs_crossover;
pub mod docs_drivers;
pub mod docs_methods;
pub mod docs_perf;
pub mod docs_reference;
pub mod docs_tables;
pub mod hits;
pub mod hits_table;
pub mod instancing;
pub mod instancing_docs;
pub mod instancing_memory;
pub mod instancing_speed;
pub mod instancing_sweep;
pub mod instancing_update;
pub mod kernel;
pub mod methods;
pub mod peer_scene;
pub mod points_suite;
pub mod points_table;
pub mod rayquery;
pub mod rays_kernel;
pub mod rays_suite;
pub mod rays_table;
pub mod real;
pub mod regions;
pub mod tables;
pub mod views;
pub mod views_table;

use std::ffi::OsString;
use std::path::Path;

use anyhow::Result;
use clap::{Args, Subcommand};
use glam::DVec3;

/// assimp's 2CylinderEngine, the benches' real model (`scripts/setup-lavapipe.sh
/// --test-models` installs it).
pub const ENGINE: &str =
    "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";

#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub suite: Option<Suite>,
    /// With no suite named: the kernel suite's flags.
    #[command(flatten)]
    pub kernel: kernel::KernelArgs,
}

#[derive(Subcommand, Debug)]
pub enum Suite {
    /// Brute-force G tests/s of every method on UV spheres (the default suite).
    Kernel(kernel::KernelArgs),
    /// Every intersection method on the stability suite and on real scenes, with tables and
    /// charts (use a small image, e.g. --width 128 --height 96).
    Methods(methods::MethodsArgs),
    /// The default method's candidates (mt97, mt and the lab's A, B, C) through the BVH:
    /// interleaved kernel timings, holes, real files, the scale sweep; writes
    /// docs/methods_candidates.json, its chart and the table in docs/methods.md.
    Candidates(candidates::CandidatesArgs),
    /// The BVH on scenes from 1k to 1M triangles, with the plain list for the crossover (see
    /// docs/accel.md).
    Accel(accel::AccelArgs),
    /// The plain list against the BVH at every triangle count from --min to --max (GPU
    /// timestamps), for `auto`'s threshold (docs/accel.md).
    Crossover(crossover::CrossoverArgs),
    /// Re-render every generated table in README.md and docs/ from the committed JSON
    /// (--check: compare instead, and find tables typed outside a region).
    Tables(docs_tables::TablesArgs),
    /// The whole `tuvcast render` process on a 1M-triangle sphere at 256×192 and 2048×1536,
    /// its phases, against a numpy + Embree script (--python); writes docs/cli.json and the
    /// table in docs/cli.md.
    Cli(cli::CliArgs),
    /// Write an instanced scene of the lab (GLB, node and EXT_mesh_gpu_instancing forms) and its
    /// flattened triangles (NPY) for the peer scripts in scripts/peers/.
    PeerScene(peer_scene::PeerSceneArgs),
    /// Two levels against the flattened BVH (speed side by side, the crossover for `auto`),
    /// the top-level update and memory, for docs/instancing.md (issue 12).
    Instancing(instancing::InstancingArgs),
    /// Incoherent rays through the whole `tuvcast rays` process (sorted and in order) against
    /// a numpy + Embree script (--python), plus the kernel's rate from GPU timestamps; writes
    /// docs/rays.json and the "Speed" tables in docs/rays.md.
    Rays(rays_suite::RaysBenchArgs),
    /// The all-hits queries (any hit, count, list, occupancy) against Open3D's
    /// RaycastingScene (--python, scripts/peers/open3d_hits.py): answers and speed side by
    /// side; writes docs/hits.json and the tables in docs/rays.md.
    Hits(hits::HitsBenchArgs),
    /// Distance and signed distance of points against Open3D's RaycastingScene (--python):
    /// answers and speed side by side; writes docs/points.json and the table in docs/query.md.
    Points(points_suite::PointsBenchArgs),
    /// Many views of one scene: `Renderer::render_many` against N single renders (with and
    /// without an upload each), on a real scene and a 1M-triangle sphere; writes
    /// docs/views.json and the table in docs/views.md.
    Views(views::ViewsArgs),
}

/// The view every suite renders, and how often.
#[derive(Args, Debug, Clone)]
pub struct ViewArgs {
    /// Image width.
    #[arg(long, default_value_t = 1024)]
    pub width: u32,
    /// Image height.
    #[arg(long, default_value_t = 768)]
    pub height: u32,
    /// Timed renders per case (the median is reported), after one warm-up render.
    #[arg(long, default_value_t = 5)]
    pub repeat: usize,
}

pub fn run(a: &BenchArgs) -> Result<()> {
    match &a.suite {
        None => kernel::run(&a.kernel),
        Some(Suite::Kernel(k)) => kernel::run(k),
        Some(Suite::Methods(m)) => methods::run(m),
        Some(Suite::Accel(x)) => accel::run(x),
        Some(Suite::Candidates(c)) => candidates::run(c),
        Some(Suite::Crossover(x)) => crossover::run(x),
        Some(Suite::Tables(x)) => docs_tables::run(x),
        Some(Suite::PeerScene(x)) => peer_scene::run(x),
        Some(Suite::Instancing(x)) => instancing::run(x),
        Some(Suite::Cli(x)) => cli::run(x),
        Some(Suite::Rays(x)) => rays_suite::run(x),
        Some(Suite::Hits(x)) => hits::run(x),
        Some(Suite::Points(x)) => points_suite::run(x),
        Some(Suite::Views(x)) => views::run(x),
    }
}

/// The benches' view of a procedural object centred at the origin: it fills most of the
/// image, as a model in a viewer would.
pub fn object_camera(width: u32, height: u32) -> Result<tuvcast::Camera> {
    let c2w = tuvcast::look_at(DVec3::new(0.0, 0.3, 2.6), DVec3::ZERO, DVec3::Y)?;
    Ok(tuvcast::Camera::perspective_vfov(width, height, 50.0, c2w)?)
}

/// The median of a sample (the upper one of an even count).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Rewrites `tuvcast bench ... --suite NAME ...` (or `--suite=NAME`) into `tuvcast bench NAME
/// ...`, so that the command lines of before the suites became subcommands keep working.
/// Anything else passes through unchanged.
pub fn suite_alias(args: impl IntoIterator<Item = OsString>) -> Vec<OsString> {
    let mut args: Vec<OsString> = args.into_iter().collect();
    if args.get(1).is_none_or(|a| a != "bench") {
        return args;
    }
    let mut suite = None;
    let mut i = 2;
    while i < args.len() {
        let a = args[i].to_string_lossy().into_owned();
        if a == "--suite" && i + 1 < args.len() {
            suite = Some(args.remove(i + 1));
            args.remove(i);
        } else if let Some(name) = a.strip_prefix("--suite=") {
            suite = Some(name.into());
            args.remove(i);
        } else {
            i += 1;
        }
    }
    if let Some(s) = suite {
        args.insert(2, s);
    }
    args
}

/// The command this process runs, as a user types it (the binary's name, not its path), for
/// the benches' JSON.
pub fn command_line() -> String {
    std::iter::once("tuvcast".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Prints a suite's `table`, and with `out` writes `v` to `out/file` ([`write_json`]).
pub fn emit(v: &serde_json::Value, table: &str, out: Option<&Path>, file: &str) -> Result<()> {
    println!("{table}");
    if let Some(out) = out {
        std::fs::create_dir_all(out)?;
        write_json(&out.join(file), v)?;
        println!("wrote {}", out.join(file).display());
    }
    Ok(())
}

/// Writes `v` as pretty JSON to `path`, then re-renders the generated regions in the docs
/// that read it, where `path` is one of their committed sources ([`docs_tables::refresh`]).
pub fn write_json(path: &Path, v: &serde_json::Value) -> Result<()> {
    std::fs::write(path, serde_json::to_string_pretty(v)?)?;
    docs_tables::refresh(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rewrite(line: &str) -> String {
        let v = suite_alias(line.split(' ').map(OsString::from));
        v.iter()
            .map(|a| a.to_string_lossy())
            .collect::<Vec<_>>()
            .join(" ")
    }

    #[test]
    fn suite_flag_becomes_the_subcommand() {
        assert_eq!(
            rewrite("tuvcast bench --suite accel --kernels quad"),
            "tuvcast bench accel --kernels quad"
        );
        assert_eq!(
            rewrite("tuvcast bench --width 128 --suite=methods --out docs"),
            "tuvcast bench methods --width 128 --out docs"
        );
        assert_eq!(
            rewrite("tuvcast bench --method mt97"),
            "tuvcast bench --method mt97"
        );
        assert_eq!(
            rewrite("tuvcast render --suite x"),
            "tuvcast render --suite x"
        );
    }
}
