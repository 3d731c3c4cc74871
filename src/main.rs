//! The `tuvcast` command line. A thin layer over the library: argument parsing, camera
//! selection and reporting. Exit codes: 0 success, 1 a `diff` mismatch, 2 any error.

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// GPU ray caster: Möller–Trumbore in a WGSL compute shader over glTF triangles. Writes depth,
/// barycentric and triangle-id images. Runs headless (Mesa lavapipe works: set
/// WGPU_ADAPTER_NAME=llvmpipe).
#[derive(Parser, Debug)]
#[command(name = "tuvcast", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a glTF scene to depth / barycentric / id images (EXR, NPY, PNG, render.json).
    Render(cli::render::RenderArgs),
    /// Print what a glTF scene holds: triangles, vertices, bounds, cameras, GPU bytes.
    Info(cli::info::InfoArgs),
    /// Measure throughput and accuracy on this adapter: `kernel` (the default), `methods` or
    /// `accel`.
    Bench(cli::bench::BenchArgs),
    /// Compare two renders (directories or files) with tolerances; exit 0 on a match, 1 on a
    /// mismatch, 2 on an error.
    Diff(cli::diff::DiffArgs),
    /// Cast a batch of rays from an .npy file; write t, uv, normals and triangle ids as .npy.
    Rays(cli::rays::RaysArgs),
    /// Per-point queries from an .npy file: distance, signed distance, closest point (docs/query.md).
    Query(cli::query::QueryArgs),
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn"))
        .format_timestamp(None)
        .init();
    let cli = Cli::parse_from(cli::bench::suite_alias(std::env::args_os()));
    let result = match &cli.command {
        Command::Render(a) => cli::render::run(a).map(|_| 0),
        Command::Info(a) => cli::info::run(a).map(|_| 0),
        Command::Bench(a) => cli::bench::run(a).map(|_| 0),
        Command::Diff(a) => cli::diff::run(a),
        Command::Rays(a) => cli::rays::run(a).map(|_| 0),
        Command::Query(a) => cli::query::run(a).map(|_| 0),
    };
    match result {
        Ok(code) => ExitCode::from(code as u8),
        Err(e) => {
            // Each cause once (see `tuvcast::error::report`), not anyhow's `{:#}`, which
            // repeats a cause that an error both prints and returns.
            eprintln!("tuvcast: error: {}", tuvcast::error::report(e.as_ref()));
            ExitCode::from(2)
        }
    }
}
