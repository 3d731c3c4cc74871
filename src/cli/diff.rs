//! `tuvcast diff EXPECTED ACTUAL`: compare two renders (output folders) or two files headlessly,
//! for CI. Prints a summary; exits 0 when they match, 1 when they do not, and 2 on an error (a
//! missing file, a size or dtype mismatch, an unreadable file: the caller maps any error to 2).
//!
//! The rules are those of [`tuvcast::diff`]; the flags set [`tuvcast::diff::Tolerances`].

use std::path::PathBuf;

use anyhow::Context as _;
use tuvcast::diff::{self, Tolerances};

/// Compare an expected render with an actual one: two output folders (every standard file in
/// EXPECTED is compared with its namesake in ACTUAL) or two .npy/.exr/.png files.
///
/// Exit status: 0 match, 1 mismatch, 2 error (missing file, size/dtype mismatch, unreadable).
#[derive(clap::Args, Debug, Clone)]
pub struct DiffArgs {
    /// The reference: an output folder, or a single .npy/.exr/.png file.
    pub expected: PathBuf,
    /// The render to check: a folder or a file of the same kind as EXPECTED.
    pub actual: PathBuf,
    /// Write diff.json and a heat map per compared file (<name>-heat.png) into this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Absolute tolerance on float values: a pixel matches if |a−e| ≤ this ...
    #[arg(long, value_name = "X", default_value_t = Tolerances::default().max_abs)]
    pub max_abs: f64,
    /// ... or if |a−e| ≤ this × |e| (relative tolerance).
    #[arg(long, value_name = "X", default_value_t = Tolerances::default().max_rel)]
    pub max_rel: f64,
    /// Pixels allowed to differ in ids/mask/preview files, and silhouette (hit vs miss) pixels
    /// allowed in float files, as a count.
    #[arg(long, value_name = "N", default_value_t = Tolerances::default().max_mismatched_ids)]
    pub max_mismatched_ids: usize,
    /// The same allowance as a fraction (0..1) of an image's pixels; the larger of the two applies.
    #[arg(long, value_name = "F", default_value_t = Tolerances::default().max_mismatched_fraction)]
    pub max_mismatched_fraction: f64,
    /// Tolerance on PNG preview samples, normalised to 0..1 (default: one 8-bit step).
    #[arg(long, value_name = "X", default_value_t = Tolerances::default().preview_max_abs)]
    pub max_preview_abs: f64,
}

impl DiffArgs {
    /// The tolerances these flags ask for.
    pub fn tolerances(&self) -> Tolerances {
        Tolerances::default()
            .with_max_abs(self.max_abs)
            .with_max_rel(self.max_rel)
            .with_max_mismatched_ids(self.max_mismatched_ids)
            .with_max_mismatched_fraction(self.max_mismatched_fraction)
            .with_preview_max_abs(self.max_preview_abs)
    }
}

/// Runs the comparison: prints the summary to stdout, writes the report to `--out` if given,
/// and returns the exit status, 0 (match) or 1 (mismatch). Errors are returned (exit 2).
pub fn run(args: &DiffArgs) -> anyhow::Result<i32> {
    let report = diff::diff_paths(&args.expected, &args.actual, &args.tolerances())?;
    print!("{}", report.summary());
    if let Some(out) = &args.out {
        let written = diff::write_report(&report, out)
            .with_context(|| format!("writing the diff report into {}", out.display()))?;
        println!("report: {} file(s) in {}", written.len(), out.display());
    }
    Ok(if report.is_match() { 0 } else { 1 })
}
