//! What a diff found: per channel, per file and overall, as a summary for people and as the
//! `diff.json` and heat maps [`write_report`] writes.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::heat::{heat_colour, heat_map_name};
use super::tolerances::Tolerances;
use crate::error::{Error, Result};
use crate::io::{encode_png_rgb8, AtomicSet};

/// Name of the JSON report [`write_report`] writes.
pub const REPORT_JSON: &str = "diff.json";

/// A pixel position: column from the left, row from the top.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Pixel {
    pub col: u32,
    pub row: u32,
}

impl std::fmt::Display for Pixel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({},{})", self.col, self.row)
    }
}

/// How a file's values are compared.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CompareKind {
    /// Float data with `max_abs`/`max_rel`.
    Float,
    /// Integer data (ids, masks), exact.
    Exact,
    /// PNG preview samples with `preview_max_abs`.
    Preview,
}

/// The comparison of one channel of one file.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChannelDiff {
    /// Channel name: `t`, `z`, `u`, `v`, `ids`, `mask` (NPY), `T`, `Z`, `U`, `V` (EXR), `Y`, `R`,
    /// `G`, `B`, `A` (PNG).
    pub channel: String,
    /// Pixels compared.
    pub pixels: usize,
    /// All mismatching pixels: `value_mismatches + nan_pixels + silhouette_mismatches`.
    pub mismatches: usize,
    /// Pixels beyond tolerance (floats, previews) or differing (ids where both sides hit).
    pub value_mismatches: usize,
    /// Pixels where either side is NaN (floats only).
    pub nan_pixels: usize,
    /// Pixels that are a hit on one side and a miss on the other.
    pub silhouette_mismatches: usize,
    /// Mismatches allowed by [`Tolerances::allowance`] (silhouettes only, for floats).
    pub allowance: usize,
    /// Largest `|a−e|` over pixels finite on both sides (normalised samples for previews); `None`
    /// for exact kinds or when no such pixel exists.
    pub max_abs: Option<f64>,
    pub max_abs_at: Option<Pixel>,
    /// Largest `|a−e| / |e|` over pixels finite on both sides with `e ≠ 0` (floats only).
    pub max_rel: Option<f64>,
    pub max_rel_at: Option<Pixel>,
    /// The first mismatching pixel in row-major order.
    pub first_mismatch_at: Option<Pixel>,
    pub pass: bool,
}

/// The comparison of one file (all its channels).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FileDiff {
    /// File name, e.g. `t.npy`; the heat map is named after it.
    pub name: String,
    pub expected: PathBuf,
    pub actual: PathBuf,
    pub kind: CompareKind,
    pub width: u32,
    pub height: u32,
    pub channels: Vec<ChannelDiff>,
    /// Whether every channel passes.
    pub pass: bool,
    /// A preview compared alongside its source data: reported, but it does not decide
    /// [`DiffReport::is_match`] (see [`crate::diff`]).
    pub advisory: bool,
    /// Per pixel, the worst channel's severity: 0 equal, (0, 1] within tolerance, > 1 beyond
    /// (as a multiple of the tolerance), +inf hard mismatch.
    #[serde(skip)]
    pub severity: Vec<f32>,
}

impl FileDiff {
    /// The heat-map file name for this file: `t.npy` → `t_npy-heat.png`.
    pub fn heat_map_name(&self) -> String {
        heat_map_name(&self.name)
    }
    /// The heat map as 8-bit RGB samples (`width * height * 3`), colours as in [`crate::diff`].
    pub fn heat_map(&self) -> Vec<u8> {
        self.severity.iter().flat_map(|&s| heat_colour(s)).collect()
    }
}

/// The result of [`diff_paths`](super::diff_paths) / [`diff_frames`](super::diff_frames).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DiffReport {
    pub expected: PathBuf,
    pub actual: PathBuf,
    pub tolerances: Tolerances,
    pub files: Vec<FileDiff>,
    /// Whether every file passes (also in the JSON, for convenience).
    pub pass: bool,
}

impl DiffReport {
    /// The report of `files` compared between `expected` and `actual` under `tol`.
    pub(super) fn new(
        expected: &Path,
        actual: &Path,
        tol: &Tolerances,
        files: Vec<FileDiff>,
    ) -> DiffReport {
        let mut r = DiffReport {
            expected: expected.to_path_buf(),
            actual: actual.to_path_buf(),
            tolerances: tol.clone(),
            files,
            pass: false,
        };
        r.pass = r.is_match();
        r
    }

    /// Whether every compared file passes (advisory files aside).
    pub fn is_match(&self) -> bool {
        self.failures().next().is_none()
    }

    /// The files that do not pass and decide the result (not [`FileDiff::advisory`]).
    pub fn failures(&self) -> impl Iterator<Item = &FileDiff> {
        self.files.iter().filter(|f| !f.pass && !f.advisory)
    }

    /// A human-readable summary, one line per channel.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        let failed = self.failures().count();
        if failed == 0 {
            let _ = writeln!(s, "MATCH: {} file(s) compared", self.files.len());
        } else {
            let _ = writeln!(
                s,
                "MISMATCH: {failed} of {} file(s) differ",
                self.files.len()
            );
        }
        let _ = writeln!(s, "  expected: {}", self.expected.display());
        let _ = writeln!(s, "  actual:   {}", self.actual.display());
        let t = &self.tolerances;
        let _ = writeln!(
            s,
            "  tolerances: abs {:e}, rel {:e}, preview {:e}, mismatched pixels {} or {}",
            t.max_abs,
            t.max_rel,
            t.preview_max_abs,
            t.max_mismatched_ids,
            t.max_mismatched_fraction
        );
        for f in &self.files {
            for c in &f.channels {
                let mark = match (c.pass, f.advisory) {
                    (true, _) => "ok  ",
                    (false, false) => "FAIL",
                    (false, true) => "warn",
                };
                let _ = write!(
                    s,
                    "  {mark} {} [{}] {}×{}: ",
                    f.name, c.channel, f.width, f.height
                );
                match f.kind {
                    CompareKind::Float => {
                        let _ = write!(
                            s,
                            "{} beyond tolerance, {} NaN, {} silhouette (allowed {})",
                            c.value_mismatches, c.nan_pixels, c.silhouette_mismatches, c.allowance
                        );
                    }
                    CompareKind::Exact | CompareKind::Preview => {
                        let _ = write!(
                            s,
                            "{} of {} pixels differ ({} silhouette; allowed {})",
                            c.mismatches, c.pixels, c.silhouette_mismatches, c.allowance
                        );
                    }
                }
                if let (Some(m), Some(at)) = (c.max_abs, c.max_abs_at) {
                    let _ = write!(s, "; max abs {m:.3e} at {at}");
                }
                if let (Some(m), Some(at)) = (c.max_rel, c.max_rel_at) {
                    let _ = write!(s, ", max rel {m:.3e} at {at}");
                }
                if !c.pass {
                    if let Some(at) = c.first_mismatch_at {
                        let _ = write!(s, "; first mismatch at {at}");
                    }
                    if f.advisory {
                        s.push_str(" (advisory preview: its data files decide)");
                    }
                }
                s.push('\n');
            }
        }
        s
    }
}

/// Writes `diff.json` and one `<name>-heat.png` per compared file into `out_dir` (created if
/// needed), all or none. Returns the paths written, `diff.json` first.
pub fn write_report(report: &DiffReport, out_dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out_dir)
        .map_err(|e| Error::output(out_dir, format!("cannot create folder: {e}")))?;
    let mut json = serde_json::to_vec_pretty(report)
        .map_err(|e| Error::output(out_dir.join(REPORT_JSON), e))?;
    json.push(b'\n');
    let mut set = AtomicSet::new();
    set.add_bytes(out_dir.join(REPORT_JSON), &json)?;
    for f in &report.files {
        if f.width == 0 || f.height == 0 {
            continue;
        }
        let png = encode_png_rgb8(f.width, f.height, &f.heat_map())?;
        set.add_bytes(out_dir.join(f.heat_map_name()), &png)?;
    }
    set.commit()
}
