//! Headless image diffing for CI: compare an expected render with an actual one.
//!
//! [`diff_paths`] compares either two output folders (as written by
//! [`crate::output::write_frame`]) or two single files of the same kind (`.npy`, `.exr` or
//! `.png`). [`diff_frames`] compares two in-memory [`Frame`]s the same way. The result is a
//! [`DiffReport`]: one [`FileDiff`] per compared file, one [`ChannelDiff`] per channel.
//!
//! # What is compared
//!
//! In folder mode, every file of [`DIFF_FILES`] present in the **expected** folder is compared
//! with the file of the same name in the actual folder (`t.npy`, `z.npy`, `uv.npy`, `ids.npy`,
//! `mask.npy`, `depth.exr`, `bary.exr`, `depth.png`, `bary.png`, `ids.png`). Other files
//! (`render.json` included) are ignored. A file missing on the actual side, a size, dtype or
//! channel mismatch are errors ([`Error::Incomparable`], naming both files), not mismatches.
//!
//! # Rules and tolerances ([`Tolerances`])
//!
//! * **Float data** (`float32` NPY, EXR channels): a pixel matches if `|a−e| ≤ max_abs` **or**
//!   `|a−e| ≤ max_rel·|e|` (defaults: `1e-5` each). `+inf` matches `+inf` (and `-inf` `-inf`).
//!   NaN on either side never matches and is counted separately. Where one side is a miss and
//!   the other a hit (one value infinite and the other finite, or, for barycentrics, where the
//!   hit masks of the two renders differ) the pixel is a **silhouette** mismatch. A float channel
//!   passes if it has no value mismatch and no NaN, and at most *allowance* silhouette
//!   mismatches.
//! * **Integer data** (`uint32` ids, `uint8` masks): exact. A channel passes if at most
//!   *allowance* pixels differ.
//! * **PNG previews**: a sample matches if `|a−e| / max ≤ preview_max_abs` (samples normalised
//!   to `[0, 1]`; default `1/256`, one 8-bit step, so that tiny float changes that shift the
//!   preview quantisation do not fail a build: the npy/EXR files are the data). A channel passes
//!   if at most *allowance* pixels differ.
//! * *allowance* = `max(max_mismatched_ids, floor(max_mismatched_fraction · pixels))`: a count or
//!   a fraction of the image, whichever is larger. The defaults are `0` and `0.0`: exact
//!   silhouettes and ids.
//! * **Previews are advisory next to their data.** In folder mode a PNG preview whose source
//!   data is compared too (`depth.png` ← `t.npy` or `depth.exr`; `bary.png` ← `uv.npy` or
//!   `bary.exr`; `ids.png` ← `ids.npy`) is still compared, reported and heat-mapped, but marked
//!   [`FileDiff::advisory`] and does not decide [`DiffReport::is_match`]. The reason:
//!   `depth.png` is normalised over the frame's hit range, so a single silhouette pixel or a
//!   change of the nearest/farthest hit shifts every pixel of it, while the data files say
//!   exactly what changed. A preview compared without its data (single-file mode, or a folder
//!   holding only PNGs) decides as any other file.
//!
//! The relative error reported (`max_rel`) is `|a−e| / |e|` over the pixels where both values
//! are finite and `e ≠ 0`. Pixel positions are `(col, row)`, rows top-down.
//!
//! In folder mode (and in [`diff_frames`]) the hit masks of the two renders are taken from
//! `ids.npy` (else `mask.npy`, else `t.npy`), so that at a silhouette pixel the barycentrics
//! (`uv.npy`, `bary.exr`) and the previews count as silhouette mismatches, not value errors.
//! Comparing two single `uv.npy` files, there is no mask: a miss's `(0, 0)` is compared as a
//! value.
//!
//! # Reports
//!
//! [`write_report`] writes `diff.json` (the [`DiffReport`] as JSON) and one heat map per compared
//! file, `<name>-heat.png` with the dot of the file name replaced by `_` (`t_npy-heat.png`,
//! `depth_exr-heat.png`, ...), all at once ([`crate::output::AtomicSet`]). Heat-map colours, per
//! pixel, from the worst channel:
//!
//! * black: equal;
//! * dark blue → light blue: differs, but within tolerance (brighter = closer to the tolerance);
//! * green → yellow → red: beyond tolerance, on a log scale from 1× (green) through ~30× (yellow)
//!   to ≥ 1000× the tolerance (red);
//! * magenta: a hard mismatch: NaN, silhouette (hit vs miss), or differing id/mask.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::error::{Error, Result};
use crate::frame::{Frame, MISS_ID};
use crate::output::{self, NpyData};

/// The files compared in folder mode, when present in the expected folder.
pub const DIFF_FILES: [&str; 10] = [
    output::T_NPY,
    output::Z_NPY,
    output::UV_NPY,
    output::IDS_NPY,
    output::MASK_NPY,
    output::DEPTH_EXR,
    output::BARY_EXR,
    output::DEPTH_PNG,
    output::BARY_PNG,
    output::IDS_PNG,
];

/// Name of the JSON report [`write_report`] writes.
pub const REPORT_JSON: &str = "diff.json";

/// How far apart two renders may be and still match. See the [module docs](self).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Tolerances {
    /// Absolute tolerance on float values. Default `1e-5`.
    pub max_abs: f64,
    /// Relative tolerance on float values (of the expected value). Default `1e-5`.
    pub max_rel: f64,
    /// Pixels allowed to differ in id/mask/preview files, and silhouette pixels allowed in float
    /// files, as a count. Default `0`.
    pub max_mismatched_ids: usize,
    /// The same allowance as a fraction of the image's pixels; the larger of the two applies.
    /// Default `0.0`.
    pub max_mismatched_fraction: f64,
    /// Tolerance on PNG preview samples, normalised to `[0, 1]`. Default `1/256`.
    pub preview_max_abs: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            max_abs: 1e-5,
            max_rel: 1e-5,
            max_mismatched_ids: 0,
            max_mismatched_fraction: 0.0,
            preview_max_abs: 1.0 / 256.0,
        }
    }
}

impl Tolerances {
    /// Exact comparison: every tolerance and allowance zero.
    pub fn exact() -> Self {
        Tolerances {
            max_abs: 0.0,
            max_rel: 0.0,
            max_mismatched_ids: 0,
            max_mismatched_fraction: 0.0,
            preview_max_abs: 0.0,
        }
    }

    /// Mismatching pixels allowed in an image of `pixels` pixels:
    /// `max(max_mismatched_ids, floor(max_mismatched_fraction · pixels))`.
    pub fn allowance(&self, pixels: usize) -> usize {
        let f = if self.max_mismatched_fraction.is_finite() {
            self.max_mismatched_fraction.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let by_fraction = (f * pixels as f64).floor() as usize;
        self.max_mismatched_ids.max(by_fraction)
    }

    /// Checks that every tolerance is finite and not negative.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("max_abs", self.max_abs),
            ("max_rel", self.max_rel),
            ("max_mismatched_fraction", self.max_mismatched_fraction),
            ("preview_max_abs", self.preview_max_abs),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::InvalidArgument(format!(
                    "tolerance {name} must be finite and ≥ 0, got {v}"
                )));
            }
        }
        if self.max_mismatched_fraction > 1.0 {
            return Err(Error::InvalidArgument(format!(
                "max_mismatched_fraction must be at most 1, got {}",
                self.max_mismatched_fraction
            )));
        }
        Ok(())
    }
}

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
    /// [`DiffReport::is_match`] (see the module docs).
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
    /// The heat map as 8-bit RGB samples (`width * height * 3`), colours as in the module docs.
    pub fn heat_map(&self) -> Vec<u8> {
        self.severity.iter().flat_map(|&s| heat_colour(s)).collect()
    }
}

/// `t.npy` → `t_npy-heat.png`.
pub fn heat_map_name(file_name: &str) -> String {
    format!("{}-heat.png", file_name.replace('.', "_"))
}

/// The result of [`diff_paths`] / [`diff_frames`].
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

// ---------------------------------------------------------------------------------------------
// Loading
// ---------------------------------------------------------------------------------------------

enum Samples {
    Float(Vec<f32>),
    /// Integers with the value that means "miss" (silhouette classification).
    Exact(Vec<u32>, u32),
    /// Samples with the full-scale value.
    Preview(Vec<u16>, u16),
}

struct Loaded {
    width: usize,
    height: usize,
    /// Element type / layout, compared for equality.
    dtype: String,
    kind: CompareKind,
    channels: Vec<(String, Samples)>,
}

fn file_kind(path: &Path) -> Option<&'static str> {
    let ext = path.extension()?.to_str()?.to_ascii_lowercase();
    match ext.as_str() {
        "npy" => Some("npy"),
        "exr" => Some("exr"),
        "png" => Some("png"),
        _ => None,
    }
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn deinterleave<T: Copy>(data: &[T], c: usize) -> Vec<Vec<T>> {
    (0..c)
        .map(|k| data.iter().skip(k).step_by(c).copied().collect())
        .collect()
}

fn load(path: &Path) -> Result<Loaded> {
    match file_kind(path) {
        Some("npy") => load_npy(path),
        Some("exr") => load_exr(path),
        Some("png") => load_png(path),
        _ => Err(Error::InvalidFile {
            path: path.to_path_buf(),
            reason: "unknown file kind (expected .npy, .exr or .png)".into(),
        }),
    }
}

fn load_npy(path: &Path) -> Result<Loaded> {
    let arr = output::read_npy(path)?;
    let name = stem(path);
    let (height, width) = (arr.shape[0], arr.shape[1]);
    let c = arr.shape.get(2).copied().unwrap_or(1);
    let names: Vec<String> = if arr.shape.len() == 2 {
        vec![name.clone()]
    } else if name == "uv" && c == 2 {
        vec!["u".into(), "v".into()]
    } else {
        (0..c).map(|k| format!("{name}[{k}]")).collect()
    };
    let dtype = format!(
        "{} shape {}",
        arr.data.dtype_name(),
        shape_text(&arr.shape[2..])
    );
    let (kind, planes): (CompareKind, Vec<Samples>) = match arr.data {
        NpyData::F32(v) => (
            CompareKind::Float,
            deinterleave(&v, c)
                .into_iter()
                .map(Samples::Float)
                .collect(),
        ),
        NpyData::U32(v) => (
            CompareKind::Exact,
            deinterleave(&v, c)
                .into_iter()
                .map(|p| Samples::Exact(p, MISS_ID))
                .collect(),
        ),
        NpyData::U8(v) => (
            CompareKind::Exact,
            deinterleave(&v, c)
                .into_iter()
                .map(|p| Samples::Exact(p.into_iter().map(u32::from).collect(), 0))
                .collect(),
        ),
    };
    Ok(Loaded {
        width,
        height,
        dtype,
        kind,
        channels: names.into_iter().zip(planes).collect(),
    })
}

fn shape_text(rest: &[usize]) -> String {
    let mut s = String::from("(H, W");
    for r in rest {
        let _ = write!(s, ", {r}");
    }
    s.push(')');
    s
}

fn load_exr(path: &Path) -> Result<Loaded> {
    let img = output::read_exr(path)?;
    if img.channels.is_empty() {
        return Err(Error::InvalidFile {
            path: path.to_path_buf(),
            reason: "the EXR file has no float channel".into(),
        });
    }
    Ok(Loaded {
        width: img.width,
        height: img.height,
        dtype: format!("EXR float channels {}", img.channel_names().join(",")),
        kind: CompareKind::Float,
        channels: img
            .channels
            .into_iter()
            .map(|(n, v)| (n, Samples::Float(v)))
            .collect(),
    })
}

fn load_png(path: &Path) -> Result<Loaded> {
    let img = output::read_png(path)?;
    let names = img.channel_names();
    let max = img.max_value();
    Ok(Loaded {
        width: img.width as usize,
        height: img.height as usize,
        dtype: format!("{}-bit PNG {}", img.bit_depth, names.concat()),
        kind: CompareKind::Preview,
        channels: names
            .iter()
            .zip(deinterleave(&img.data, img.channels as usize))
            .map(|(n, p)| (n.to_string(), Samples::Preview(p, max)))
            .collect(),
    })
}

/// Per-pixel hit flags of a render folder: from `ids.npy`, else `mask.npy`, else `t.npy`.
fn hit_mask_of_dir(dir: &Path) -> Option<Vec<bool>> {
    if let Ok(a) = output::read_npy(&dir.join(output::IDS_NPY)) {
        if let (2, NpyData::U32(v)) = (a.shape.len(), &a.data) {
            return Some(v.iter().map(|&i| i != MISS_ID).collect());
        }
    }
    if let Ok(a) = output::read_npy(&dir.join(output::MASK_NPY)) {
        if let (2, NpyData::U8(v)) = (a.shape.len(), &a.data) {
            return Some(v.iter().map(|&m| m != 0).collect());
        }
    }
    if let Ok(a) = output::read_npy(&dir.join(output::T_NPY)) {
        if let (2, NpyData::F32(v)) = (a.shape.len(), &a.data) {
            return Some(v.iter().map(|t| t.is_finite()).collect());
        }
    }
    None
}

// ---------------------------------------------------------------------------------------------
// Comparing
// ---------------------------------------------------------------------------------------------

/// Severity of a hard mismatch in [`FileDiff::severity`].
const HARD: f32 = f32::INFINITY;
/// Severity of a difference where the tolerance is zero.
const BEYOND_ZERO_TOL: f32 = 1e30;

fn ratio(d: f64, threshold: f64) -> f32 {
    if d == 0.0 {
        0.0
    } else if threshold > 0.0 {
        ((d / threshold) as f32).min(BEYOND_ZERO_TOL)
    } else {
        BEYOND_ZERO_TOL
    }
}

#[derive(Default)]
struct Acc {
    value: usize,
    nan: usize,
    silhouette: usize,
    max_abs: Option<(f64, usize)>,
    max_rel: Option<(f64, usize)>,
    first: Option<usize>,
}

impl Acc {
    fn mismatch(&mut self, i: usize) {
        if self.first.is_none() {
            self.first = Some(i);
        }
    }
    fn abs(&mut self, d: f64, i: usize) {
        if self.max_abs.is_none_or(|(m, _)| d > m) {
            self.max_abs = Some((d, i));
        }
    }
    fn rel(&mut self, r: f64, i: usize) {
        if self.max_rel.is_none_or(|(m, _)| r > m) {
            self.max_rel = Some((r, i));
        }
    }
}

type Hits<'a> = Option<(&'a [bool], &'a [bool])>;

fn silhouette_at(hits: Hits<'_>, i: usize) -> bool {
    hits.is_some_and(|(e, a)| e[i] != a[i])
}

fn compare_float(e: &[f32], a: &[f32], hits: Hits<'_>, tol: &Tolerances, sev: &mut [f32]) -> Acc {
    let mut acc = Acc::default();
    for i in 0..e.len() {
        let (ev, av) = (f64::from(e[i]), f64::from(a[i]));
        let s = if ev.is_nan() || av.is_nan() {
            acc.nan += 1;
            acc.mismatch(i);
            HARD
        } else if ev.is_infinite() || av.is_infinite() {
            if ev == av {
                0.0
            } else {
                // One side a miss, the other a hit (or +inf against -inf).
                if ev.is_infinite() != av.is_infinite() {
                    acc.silhouette += 1;
                } else {
                    acc.value += 1;
                }
                acc.mismatch(i);
                HARD
            }
        } else if silhouette_at(hits, i) {
            acc.silhouette += 1;
            acc.mismatch(i);
            HARD
        } else {
            let d = (av - ev).abs();
            acc.abs(d, i);
            if ev != 0.0 {
                acc.rel(d / ev.abs(), i);
            }
            let threshold = tol.max_abs.max(tol.max_rel * ev.abs());
            if d > threshold {
                acc.value += 1;
                acc.mismatch(i);
            }
            ratio(d, threshold)
        };
        sev[i] = sev[i].max(s);
    }
    acc
}

fn compare_exact(e: &[u32], a: &[u32], miss: u32, sev: &mut [f32]) -> Acc {
    let mut acc = Acc::default();
    for i in 0..e.len() {
        if e[i] != a[i] {
            if (e[i] == miss) != (a[i] == miss) {
                acc.silhouette += 1;
            } else {
                acc.value += 1;
            }
            acc.mismatch(i);
            sev[i] = HARD;
        }
    }
    acc
}

fn compare_preview(
    e: &[u16],
    a: &[u16],
    max: u16,
    hits: Hits<'_>,
    tol: &Tolerances,
    sev: &mut [f32],
) -> Acc {
    let mut acc = Acc::default();
    let full = f64::from(max.max(1));
    for i in 0..e.len() {
        let d = (f64::from(a[i]) - f64::from(e[i])).abs() / full;
        acc.abs(d, i);
        let s = if d == 0.0 {
            0.0
        } else if silhouette_at(hits, i) {
            acc.silhouette += 1;
            acc.mismatch(i);
            HARD
        } else {
            if d > tol.preview_max_abs {
                acc.value += 1;
                acc.mismatch(i);
            }
            ratio(d, tol.preview_max_abs)
        };
        sev[i] = sev[i].max(s);
    }
    acc
}

fn incomparable(expected: &Path, actual: &Path, reason: impl Into<String>) -> Error {
    Error::Incomparable {
        expected: expected.to_path_buf(),
        actual: actual.to_path_buf(),
        reason: reason.into(),
    }
}

fn compare_loaded(
    name: &str,
    (ep, e): (&Path, Loaded),
    (ap, a): (&Path, Loaded),
    hits: Hits<'_>,
    tol: &Tolerances,
) -> Result<FileDiff> {
    if (e.width, e.height) != (a.width, a.height) {
        return Err(incomparable(
            ep,
            ap,
            format!(
                "image size differs: expected {}×{}, actual {}×{}",
                e.width, e.height, a.width, a.height
            ),
        ));
    }
    if e.dtype != a.dtype {
        return Err(incomparable(
            ep,
            ap,
            format!(
                "data type or channels differ: expected {}, actual {}",
                e.dtype, a.dtype
            ),
        ));
    }
    let n = e.width * e.height;
    let hits = hits.filter(|(he, ha)| he.len() == n && ha.len() == n);
    let allowance = tol.allowance(n);
    let mut severity = vec![0f32; n];
    let mut channels = Vec::with_capacity(e.channels.len());
    for ((cname, es), (_, as_)) in e.channels.iter().zip(&a.channels) {
        let acc = match (es, as_) {
            (Samples::Float(x), Samples::Float(y)) => compare_float(x, y, hits, tol, &mut severity),
            (Samples::Exact(x, miss), Samples::Exact(y, _)) => {
                compare_exact(x, y, *miss, &mut severity)
            }
            (Samples::Preview(x, max), Samples::Preview(y, _)) => {
                compare_preview(x, y, *max, hits, tol, &mut severity)
            }
            _ => unreachable!("same dtype implies the same sample kind"),
        };
        let mismatches = acc.value + acc.nan + acc.silhouette;
        let pass = match e.kind {
            CompareKind::Float => acc.value + acc.nan == 0 && acc.silhouette <= allowance,
            CompareKind::Exact | CompareKind::Preview => mismatches <= allowance,
        };
        let px = |i: usize| Pixel {
            col: (i % e.width) as u32,
            row: (i / e.width) as u32,
        };
        let (max_abs, max_abs_at) = match (e.kind, acc.max_abs) {
            (CompareKind::Exact, _) | (_, None) => (None, None),
            (_, Some((m, i))) => (Some(m), Some(px(i))),
        };
        let (max_rel, max_rel_at) = match acc.max_rel {
            Some((m, i)) => (Some(m), Some(px(i))),
            None => (None, None),
        };
        channels.push(ChannelDiff {
            channel: cname.clone(),
            pixels: n,
            mismatches,
            value_mismatches: acc.value,
            nan_pixels: acc.nan,
            silhouette_mismatches: acc.silhouette,
            allowance,
            max_abs,
            max_abs_at,
            max_rel,
            max_rel_at,
            first_mismatch_at: acc.first.map(px),
            pass,
        });
    }
    Ok(FileDiff {
        name: name.to_string(),
        expected: ep.to_path_buf(),
        actual: ap.to_path_buf(),
        kind: e.kind,
        width: e.width as u32,
        height: e.height as u32,
        pass: channels.iter().all(|c| c.pass),
        advisory: false,
        channels,
        severity,
    })
}

/// Whether a file's comparison uses the renders' hit masks for silhouettes (barycentrics and
/// previews; the depth and id files carry their own misses).
fn uses_hit_mask(name: &str) -> bool {
    matches!(
        name,
        output::UV_NPY | output::BARY_EXR | output::DEPTH_PNG | output::BARY_PNG | output::IDS_PNG
    )
}

/// The data files a preview is made from.
fn preview_sources(name: &str) -> &'static [&'static str] {
    match name {
        output::DEPTH_PNG => &[output::T_NPY, output::DEPTH_EXR],
        output::BARY_PNG => &[output::UV_NPY, output::BARY_EXR],
        output::IDS_PNG => &[output::IDS_NPY],
        _ => &[],
    }
}

fn report(expected: &Path, actual: &Path, tol: &Tolerances, files: Vec<FileDiff>) -> DiffReport {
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

/// Marks the previews whose source data is compared too as advisory (folder mode).
fn mark_advisory(files: &mut [FileDiff]) {
    let names: Vec<String> = files.iter().map(|f| f.name.clone()).collect();
    for f in files {
        f.advisory = preview_sources(&f.name)
            .iter()
            .any(|src| names.iter().any(|n| n == src));
    }
}

/// Compares an expected render with an actual one: two output folders, or two files of the same
/// kind (`.npy`, `.exr`, `.png`). See the [module docs](self) for the rules.
///
/// Errors: the expected path is missing ([`Error::Io`]); a file is unreadable
/// ([`Error::Io`], [`Error::InvalidFile`]); a file is missing on the actual side, the two sides
/// differ in kind, size, dtype or channels, or the expected folder holds no file to compare
/// ([`Error::Incomparable`], naming both sides); bad tolerances ([`Error::InvalidArgument`]).
pub fn diff_paths(expected: &Path, actual: &Path, tol: &Tolerances) -> Result<DiffReport> {
    tol.validate()?;
    let emeta = std::fs::metadata(expected).map_err(|e| Error::io(expected, e))?;
    let ameta = match std::fs::metadata(actual) {
        Ok(m) => m,
        Err(e) => {
            return Err(incomparable(
                expected,
                actual,
                format!("the actual side is missing: {e}"),
            ))
        }
    };
    if emeta.is_dir() != ameta.is_dir() {
        let what = |d: bool| if d { "a folder" } else { "a file" };
        return Err(incomparable(
            expected,
            actual,
            format!(
                "expected is {}, actual is {}",
                what(emeta.is_dir()),
                what(ameta.is_dir())
            ),
        ));
    }
    if !emeta.is_dir() {
        let (ek, ak) = (file_kind(expected), file_kind(actual));
        if ek.is_none() || ek != ak {
            return Err(incomparable(
                expected,
                actual,
                "the files must both be .npy, both .exr or both .png",
            ));
        }
        let name = expected
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let fd = compare_loaded(
            &name,
            (expected, load(expected)?),
            (actual, load(actual)?),
            None,
            tol,
        )?;
        return Ok(report(expected, actual, tol, vec![fd]));
    }

    let names: Vec<&str> = DIFF_FILES
        .iter()
        .copied()
        .filter(|n| expected.join(n).is_file())
        .collect();
    if names.is_empty() {
        return Err(incomparable(
            expected,
            actual,
            format!(
                "the expected folder holds none of the files to compare ({})",
                DIFF_FILES.join(", ")
            ),
        ));
    }
    let mut pairs = Vec::with_capacity(names.len());
    for name in &names {
        let (ep, ap) = (expected.join(name), actual.join(name));
        if !ap.is_file() {
            return Err(incomparable(
                &ep,
                &ap,
                "the file is missing on the actual side",
            ));
        }
        pairs.push((*name, ep, ap));
    }
    let masks = if names.iter().any(|n| uses_hit_mask(n)) {
        hit_mask_of_dir(expected).zip(hit_mask_of_dir(actual))
    } else {
        None
    };
    let mut files = Vec::with_capacity(pairs.len());
    for (name, ep, ap) in &pairs {
        let hits = masks
            .as_ref()
            .filter(|_| uses_hit_mask(name))
            .map(|(e, a)| (e.as_slice(), a.as_slice()));
        files.push(compare_loaded(
            name,
            (ep, load(ep)?),
            (ap, load(ap)?),
            hits,
            tol,
        )?);
    }
    mark_advisory(&mut files);
    Ok(report(expected, actual, tol, files))
}

/// Compares two frames in memory, as [`diff_paths`] compares their `t.npy`, `z.npy`, `uv.npy`
/// and `ids.npy`. The report's paths are `expected` and `actual`.
pub fn diff_frames(expected: &Frame, actual: &Frame, tol: &Tolerances) -> Result<DiffReport> {
    tol.validate()?;
    let (ep, ap) = (Path::new("expected"), Path::new("actual"));
    for (f, p) in [(expected, ep), (actual, ap)] {
        let n = f.pixel_count();
        if [f.t.len(), f.z.len(), f.uv.len(), f.ids.len()]
            .iter()
            .any(|&l| l != n)
        {
            return Err(Error::InvalidArgument(format!(
                "{} frame: arrays do not match its {}×{} size",
                p.display(),
                f.width,
                f.height
            )));
        }
    }
    let as_loaded = |f: &Frame, name: &str| -> Loaded {
        let (dtype, kind, channels) = match name {
            output::T_NPY => (
                "float32 shape (H, W)",
                CompareKind::Float,
                vec![("t".to_string(), Samples::Float(f.t.clone()))],
            ),
            output::Z_NPY => (
                "float32 shape (H, W)",
                CompareKind::Float,
                vec![("z".to_string(), Samples::Float(f.z.clone()))],
            ),
            output::UV_NPY => (
                "float32 shape (H, W, 2)",
                CompareKind::Float,
                vec![
                    (
                        "u".to_string(),
                        Samples::Float(f.uv.iter().map(|p| p[0]).collect()),
                    ),
                    (
                        "v".to_string(),
                        Samples::Float(f.uv.iter().map(|p| p[1]).collect()),
                    ),
                ],
            ),
            _ => (
                "uint32 shape (H, W)",
                CompareKind::Exact,
                vec![("ids".to_string(), Samples::Exact(f.ids.clone(), MISS_ID))],
            ),
        };
        Loaded {
            width: f.width as usize,
            height: f.height as usize,
            dtype: dtype.to_string(),
            kind,
            channels,
        }
    };
    let he: Vec<bool> = expected.ids.iter().map(|&i| i != MISS_ID).collect();
    let ha: Vec<bool> = actual.ids.iter().map(|&i| i != MISS_ID).collect();
    let mut files = Vec::new();
    for name in [
        output::T_NPY,
        output::Z_NPY,
        output::UV_NPY,
        output::IDS_NPY,
    ] {
        let hits = uses_hit_mask(name).then_some((he.as_slice(), ha.as_slice()));
        files.push(compare_loaded(
            name,
            (ep, as_loaded(expected, name)),
            (ap, as_loaded(actual, name)),
            hits,
            tol,
        )?);
    }
    Ok(report(ep, ap, tol, files))
}

/// The heat-map colour of a severity (see the module docs).
pub fn heat_colour(s: f32) -> [u8; 3] {
    if s == 0.0 {
        [0, 0, 0]
    } else if s.is_nan() || s.is_infinite() {
        [255, 0, 255]
    } else if s <= 1.0 {
        let k = s.clamp(0.0, 1.0);
        [0, (40.0 + 120.0 * k) as u8, (90.0 + 165.0 * k) as u8]
    } else {
        let l = (s.log10() / 3.0).clamp(0.0, 1.0);
        if l < 0.5 {
            [(510.0 * l) as u8, 255, 0]
        } else {
            [255, (255.0 - 510.0 * (l - 0.5)) as u8, 0]
        }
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
    let mut set = output::AtomicSet::new();
    set.add_bytes(out_dir.join(REPORT_JSON), &json)?;
    for f in &report.files {
        if f.width == 0 || f.height == 0 {
            continue;
        }
        let png = output::encode_png_rgb8(f.width, f.height, &f.heat_map())?;
        set.add_bytes(out_dir.join(f.heat_map_name()), &png)?;
    }
    set.commit()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::{encode_npy, write_frame};
    use std::fs;

    fn frame() -> Frame {
        let mut f = Frame::empty(4, 3);
        for i in 0..12 {
            if i == 5 {
                continue;
            }
            f.t[i] = 2.0 + i as f32 * 0.1;
            f.z[i] = 1.5 + i as f32 * 0.1;
            f.uv[i] = [0.25, 0.5 - i as f32 * 0.01];
            f.ids[i] = i as u32 + 10;
        }
        f
    }

    fn dirs(e: &Frame, a: &Frame) -> (tempfile::TempDir, PathBuf, PathBuf) {
        let root = tempfile::tempdir().unwrap();
        let (ed, ad) = (root.path().join("exp"), root.path().join("act"));
        write_frame(&ed, e, &serde_json::json!({"side": "e"})).unwrap();
        write_frame(&ad, a, &serde_json::json!({"side": "a"})).unwrap();
        (root, ed, ad)
    }

    fn chan<'a>(r: &'a DiffReport, file: &str, ch: &str) -> &'a ChannelDiff {
        r.files
            .iter()
            .find(|f| f.name == file)
            .unwrap_or_else(|| panic!("{file} not compared"))
            .channels
            .iter()
            .find(|c| c.channel == ch)
            .unwrap_or_else(|| panic!("{file} has no channel {ch}"))
    }

    #[test]
    fn identical_folders_match() {
        let f = frame();
        let (_root, e, a) = dirs(&f, &f);
        let r = diff_paths(&e, &a, &Tolerances::default()).unwrap();
        assert!(r.is_match(), "{}", r.summary());
        assert_eq!(r.files.len(), DIFF_FILES.len());
        assert!(r.summary().starts_with("MATCH"));
        let t = chan(&r, "t.npy", "t");
        assert_eq!((t.pixels, t.mismatches, t.max_abs), (12, 0, Some(0.0)));
        assert_eq!(chan(&r, "depth.exr", "Z").mismatches, 0);
        assert_eq!(chan(&r, "uv.npy", "v").mismatches, 0);
        assert_eq!(chan(&r, "ids.png", "G").mismatches, 0);
    }

    #[test]
    fn float_within_abs_or_rel_tolerance_matches() {
        let f = frame();
        let mut g = f.clone();
        g.t[0] += 5e-6; // within abs 1e-5
        g.z[0] *= 1.0 + 0.5e-5; // within rel
        let (_root, e, a) = dirs(&f, &g);
        let r = diff_paths(&e, &a, &Tolerances::default()).unwrap();
        assert!(r.is_match(), "{}", r.summary());
        let t = chan(&r, "t.npy", "t");
        assert_eq!(t.max_abs_at, Some(Pixel { col: 0, row: 0 }));
        assert!(t.max_abs.unwrap() > 4e-6);

        // A big value: abs tolerance fails, rel tolerance saves it.
        let e1 = [1000.0f32];
        let a1 = [1000.005f32];
        let mut sev = [0f32];
        let acc = compare_float(&e1, &a1, None, &Tolerances::default(), &mut sev);
        assert_eq!(acc.value, 0);
        assert!(sev[0] > 0.0 && sev[0] <= 1.0);
    }

    #[test]
    fn float_beyond_tolerance_fails_and_locates() {
        let f = frame();
        let mut g = f.clone();
        g.t[4 * 2 + 3] += 0.01; // (col 3, row 2)
        let (_root, e, a) = dirs(&f, &g);
        let r = diff_paths(&e, &a, &Tolerances::default()).unwrap();
        assert!(!r.is_match());
        let t = chan(&r, "t.npy", "t");
        assert!(!t.pass);
        assert_eq!(t.value_mismatches, 1);
        assert_eq!(t.max_abs_at, Some(Pixel { col: 3, row: 2 }));
        assert_eq!(t.first_mismatch_at, Some(Pixel { col: 3, row: 2 }));
        assert!((t.max_abs.unwrap() - 0.01).abs() < 1e-4);
        let rel = t.max_rel.unwrap();
        assert!((rel - 0.01 / 3.1).abs() < 1e-4, "{rel}");
        assert!(!chan(&r, "depth.exr", "T").pass);
        assert!(chan(&r, "depth.exr", "Z").pass);
        assert!(chan(&r, "z.npy", "z").pass);
        let s = r.summary();
        assert!(
            s.starts_with("MISMATCH") && s.contains("FAIL t.npy [t]") && s.contains("(3,2)"),
            "{s}"
        );
        // A loose tolerance accepts it.
        let loose = Tolerances {
            max_abs: 0.02,
            ..Tolerances::default()
        };
        assert!(diff_paths(&e, &a, &loose).unwrap().is_match());
    }

    #[test]
    fn inf_and_nan_rules() {
        let tol = Tolerances::default();
        let inf = f32::INFINITY;
        let e = [inf, inf, 1.0, f32::NAN, 1.0, -inf];
        let a = [inf, 1.0, inf, f32::NAN, f32::NAN, inf];
        let mut sev = [0f32; 6];
        let acc = compare_float(&e, &a, None, &tol, &mut sev);
        assert_eq!(acc.silhouette, 2);
        assert_eq!(acc.nan, 2); // NaN never matches, not even NaN
        assert_eq!(acc.value, 1); // -inf vs +inf
        assert_eq!(sev[0], 0.0);
        assert!(sev[1..].iter().all(|s| s.is_infinite()));
        assert_eq!(acc.first, Some(1));
    }

    #[test]
    fn silhouette_allowance_by_count_and_fraction() {
        let f = frame();
        let mut g = f.clone();
        // Pixel 5 becomes a hit, pixel 0 a miss: two silhouette pixels.
        g.t[5] = 2.5;
        g.z[5] = 2.0;
        g.uv[5] = [0.3, 0.3];
        g.ids[5] = 15;
        g.t[0] = f32::INFINITY;
        g.z[0] = f32::INFINITY;
        g.uv[0] = [0.0, 0.0];
        g.ids[0] = MISS_ID;
        let (_root, e, a) = dirs(&f, &g);
        let r = diff_paths(&e, &a, &Tolerances::default()).unwrap();
        assert!(!r.is_match());
        let t = chan(&r, "t.npy", "t");
        assert_eq!(
            (t.silhouette_mismatches, t.value_mismatches, t.pass),
            (2, 0, false)
        );
        let u = chan(&r, "uv.npy", "u");
        assert_eq!((u.silhouette_mismatches, u.value_mismatches), (2, 0));
        let ids = chan(&r, "ids.npy", "ids");
        assert_eq!((ids.mismatches, ids.silhouette_mismatches), (2, 2));
        assert_eq!(chan(&r, "mask.npy", "mask").mismatches, 2);
        assert_eq!(chan(&r, "bary.exr", "U").silhouette_mismatches, 2);

        let by_count = Tolerances {
            max_mismatched_ids: 2,
            ..Tolerances::default()
        };
        let r = diff_paths(&e, &a, &by_count).unwrap();
        assert!(r.is_match(), "{}", r.summary());
        // depth.png is renormalised (the nearest hit went away): it fails, but only advises.
        let dp = r.files.iter().find(|f| f.name == "depth.png").unwrap();
        assert!(!dp.pass && dp.advisory);
        assert!(r.summary().contains("warn depth.png"), "{}", r.summary());
        // 2 of 12 pixels: a fraction of 0.17 allows floor(2.04) = 2.
        let by_fraction = Tolerances {
            max_mismatched_fraction: 0.17,
            ..Tolerances::default()
        };
        assert!(diff_paths(&e, &a, &by_fraction).unwrap().is_match());
        let too_small = Tolerances {
            max_mismatched_fraction: 0.16,
            ..Tolerances::default()
        };
        assert!(!diff_paths(&e, &a, &too_small).unwrap().is_match());
    }

    #[test]
    fn allowance_is_the_larger() {
        let t = Tolerances {
            max_mismatched_ids: 3,
            max_mismatched_fraction: 0.01,
            ..Tolerances::default()
        };
        assert_eq!(t.allowance(100), 3);
        assert_eq!(t.allowance(1000), 10);
        assert_eq!(Tolerances::default().allowance(1_000_000), 0);
    }

    #[test]
    fn id_swap_is_a_mismatch_under_allowance() {
        let f = frame();
        let mut g = f.clone();
        g.ids[1] = 99;
        let (_root, e, a) = dirs(&f, &g);
        let r = diff_paths(&e, &a, &Tolerances::default()).unwrap();
        let ids = chan(&r, "ids.npy", "ids");
        assert_eq!(
            (ids.mismatches, ids.value_mismatches, ids.pass),
            (1, 1, false)
        );
        assert_eq!(ids.max_abs, None);
        assert_eq!(ids.first_mismatch_at, Some(Pixel { col: 1, row: 0 }));
        // The preview differs in colour: a mismatch under the same allowance.
        assert!(!r.files.iter().find(|f| f.name == "ids.png").unwrap().pass);
        let ok = Tolerances {
            max_mismatched_ids: 1,
            ..Tolerances::default()
        };
        assert!(diff_paths(&e, &a, &ok).unwrap().is_match());
    }

    #[test]
    fn single_files() {
        let root = tempfile::tempdir().unwrap();
        let (e, a) = (root.path().join("e.npy"), root.path().join("a.npy"));
        fs::write(
            &e,
            encode_npy(&[2, 3], &[1f32, 2., 3., 4., 5., 6.]).unwrap(),
        )
        .unwrap();
        fs::write(
            &a,
            encode_npy(&[2, 3], &[1f32, 2., 3., 4., 5., 6.5]).unwrap(),
        )
        .unwrap();
        let r = diff_paths(&e, &a, &Tolerances::default()).unwrap();
        assert_eq!(r.files.len(), 1);
        assert_eq!(r.files[0].name, "e.npy");
        assert_eq!(r.files[0].channels[0].channel, "e");
        assert_eq!(
            r.files[0].channels[0].max_abs_at,
            Some(Pixel { col: 2, row: 1 })
        );
        assert!(!r.is_match());
        assert!(diff_paths(&e, &e, &Tolerances::default())
            .unwrap()
            .is_match());

        // EXR and PNG single files.
        let f = frame();
        let (_r2, ed, ad) = dirs(&f, &f);
        for name in ["depth.exr", "bary.png"] {
            let r = diff_paths(&ed.join(name), &ad.join(name), &Tolerances::default()).unwrap();
            assert!(r.is_match(), "{name}");
        }
    }

    #[test]
    fn size_dtype_and_missing_are_errors_naming_both() {
        let root = tempfile::tempdir().unwrap();
        let p = |n: &str| root.path().join(n);
        fs::write(p("e.npy"), encode_npy(&[2, 3], &[0f32; 6]).unwrap()).unwrap();
        fs::write(p("wide.npy"), encode_npy(&[2, 4], &[0f32; 8]).unwrap()).unwrap();
        fs::write(p("ints.npy"), encode_npy(&[2, 3], &[0u32; 6]).unwrap()).unwrap();
        fs::write(
            p("e.png"),
            output::encode_png_luma16(3, 2, &[0; 6]).unwrap(),
        )
        .unwrap();
        let tol = Tolerances::default();
        for (other, what) in [
            ("wide.npy", "size"),
            ("ints.npy", "data type"),
            ("e.png", ".npy"),
            ("missing.npy", "missing"),
        ] {
            let err = diff_paths(&p("e.npy"), &p(other), &tol).unwrap_err();
            assert!(matches!(err, Error::Incomparable { .. }), "{err}");
            let msg = err.to_string();
            assert!(
                msg.contains("e.npy") && msg.contains(other) && msg.contains(what),
                "{msg}"
            );
        }
        let err = diff_paths(&p("nope.npy"), &p("e.npy"), &tol).unwrap_err();
        assert!(matches!(err, Error::Io { .. }) && err.to_string().contains("nope.npy"));

        // Folder mode: a file missing on the actual side.
        let f = frame();
        let (_r, ed, ad) = dirs(&f, &f);
        fs::remove_file(ad.join("bary.exr")).unwrap();
        let msg = diff_paths(&ed, &ad, &tol).unwrap_err().to_string();
        assert!(
            msg.contains("exp/bary.exr") && msg.contains("act/bary.exr"),
            "{msg}"
        );
        // Folder vs file.
        assert!(diff_paths(&ed, &p("e.npy"), &tol).is_err());
        // An empty expected folder.
        fs::create_dir(p("empty")).unwrap();
        assert!(diff_paths(&p("empty"), &ad, &tol)
            .unwrap_err()
            .to_string()
            .contains("none of the files"));
    }

    #[test]
    fn only_files_present_in_expected_are_compared() {
        let f = frame();
        let (_root, e, a) = dirs(&f, &f);
        for n in ["z.npy", "depth.png", "bary.exr", "render.json"] {
            fs::remove_file(e.join(n)).unwrap();
        }
        let r = diff_paths(&e, &a, &Tolerances::default()).unwrap();
        assert_eq!(r.files.len(), DIFF_FILES.len() - 3);
        assert!(r.files.iter().all(|f| f.name != "z.npy"));
    }

    #[test]
    fn previews_decide_without_their_data() {
        let f = frame();
        let mut g = f.clone();
        g.t[11] += 1.0; // the farthest hit: shifts depth.png's normalisation
        let (_root, e, a) = dirs(&f, &g);
        for n in DIFF_FILES.iter().filter(|n| !n.ends_with(".png")) {
            fs::remove_file(e.join(n)).unwrap();
        }
        let r = diff_paths(&e, &a, &Tolerances::default()).unwrap();
        assert_eq!(r.files.len(), 3);
        assert!(r.files.iter().all(|f| !f.advisory));
        assert!(!r.is_match());
        assert_eq!(r.failures().next().unwrap().name, "depth.png");
    }

    #[test]
    fn previews_tolerate_quantisation_but_not_changes() {
        let tol = Tolerances::default();
        let mut sev = [0f32; 3];
        let acc = compare_preview(
            &[1000, 0, 0],
            &[1100, 0, 40000],
            65535,
            None,
            &tol,
            &mut sev,
        );
        assert_eq!(acc.value, 1); // 100/65535 < 1/256; 40000 not
        assert!(sev[0] > 0.0 && sev[0] <= 1.0);
        assert_eq!(sev[1], 0.0);
        assert!(sev[2] > 1.0 && sev[2].is_finite());
    }

    #[test]
    fn diff_frames_in_memory() {
        let f = frame();
        assert!(diff_frames(&f, &f, &Tolerances::default())
            .unwrap()
            .is_match());
        let mut g = f.clone();
        g.uv[2][1] += 1e-3;
        let r = diff_frames(&f, &g, &Tolerances::default()).unwrap();
        assert!(!r.is_match());
        assert!(!chan(&r, "uv.npy", "v").pass);
        assert!(chan(&r, "uv.npy", "u").pass);
        let small = Frame::empty(2, 2);
        assert!(matches!(
            diff_frames(&f, &small, &Tolerances::default()),
            Err(Error::Incomparable { .. })
        ));
    }

    #[test]
    fn heat_colours() {
        assert_eq!(heat_colour(0.0), [0, 0, 0]);
        assert_eq!(heat_colour(f32::INFINITY), [255, 0, 255]);
        let within = heat_colour(0.5);
        assert_eq!(within[0], 0);
        assert!(within[2] > within[1]);
        assert_eq!(heat_colour(1.5)[1], 255); // greenish
        assert_eq!(heat_colour(1e6), [255, 0, 0]);
    }

    #[test]
    fn write_report_writes_json_and_heat_maps() {
        let f = frame();
        let mut g = f.clone();
        g.t[7] = f32::NAN;
        let (root, e, a) = dirs(&f, &g);
        let r = diff_paths(&e, &a, &Tolerances::default()).unwrap();
        assert_eq!(chan(&r, "t.npy", "t").nan_pixels, 1);
        let out = root.path().join("report");
        let paths = write_report(&r, &out).unwrap();
        assert_eq!(paths[0], out.join("diff.json"));
        assert_eq!(paths.len(), 1 + r.files.len());
        let json: serde_json::Value =
            serde_json::from_slice(&fs::read(out.join("diff.json")).unwrap()).unwrap();
        assert_eq!(json["pass"], false);
        let t = json["files"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["name"] == "t.npy")
            .unwrap();
        assert_eq!(t["channels"][0]["nan_pixels"], 1);
        assert_eq!(t["kind"], "float");
        assert_eq!(json["tolerances"]["max_abs"], 1e-5);
        let heat = output::read_png(&out.join("t_npy-heat.png")).unwrap();
        assert_eq!(
            (heat.width, heat.height, heat.channels, heat.bit_depth),
            (4, 3, 3, 8)
        );
        assert_eq!(&heat.data[7 * 3..7 * 3 + 3], &[255, 0, 255]);
        assert_eq!(&heat.data[0..3], &[0, 0, 0]);
        assert!(out.join("depth_exr-heat.png").is_file());
        assert!(out.join("depth_png-heat.png").is_file());
    }

    #[test]
    fn bad_tolerances_are_refused() {
        let f = frame();
        let bad = Tolerances {
            max_abs: -1.0,
            ..Tolerances::default()
        };
        assert!(matches!(
            diff_frames(&f, &f, &bad),
            Err(Error::InvalidArgument(_))
        ));
    }
}
