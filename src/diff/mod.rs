//! Headless image diffing for CI: compare an expected render with an actual one.
//!
//! [`diff_paths`] compares either two output folders (as written by
//! [`crate::io::write_frame`]) or two single files of the same kind (`.npy`, `.exr` or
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
//! `depth_exr-heat.png`, ...), all at once ([`crate::io::AtomicSet`]). Heat-map colours, per
//! pixel, from the worst channel:
//!
//! * black: equal;
//! * dark blue → light blue: differs, but within tolerance (brighter = closer to the tolerance);
//! * green → yellow → red: beyond tolerance, on a log scale from 1× (green) through ~30× (yellow)
//!   to ≥ 1000× the tolerance (red);
//! * magenta: a hard mismatch: NaN, silhouette (hit vs miss), or differing id/mask.
//!
//! # Modules
//!
//! [`tolerances`] holds the rules' numbers; `load` reads each side through [`crate::io`];
//! `compare` compares them channel by channel; [`report`] holds the results and writes them;
//! [`heat`] colours the heat maps.

mod compare;
pub mod heat;
mod load;
pub mod report;
#[cfg(test)]
mod tests;
pub mod tolerances;

use std::path::Path;

use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::io;
use crate::io::files::{misses_need_hit_mask, Format, IDS_NPY, IMAGE_FILES, T_NPY, UV_NPY, Z_NPY};
use crate::io::frame_files::{frame_npy, hit_flags, read_hits};
use compare::{compare_loaded, incomparable};
use load::load;

pub use heat::{heat_colour, heat_map_name};
pub use report::{
    write_report, ChannelDiff, CompareKind, DiffReport, FileDiff, Pixel, REPORT_JSON,
};
pub use tolerances::Tolerances;

/// The files compared in folder mode, when present in the expected folder: every image file of
/// a render folder ([`io::IMAGE_FILES`]).
pub const DIFF_FILES: [&str; 10] = IMAGE_FILES;

/// Marks the previews whose source data is compared too as advisory (folder mode).
fn mark_advisory(files: &mut [FileDiff]) {
    let names: Vec<String> = files.iter().map(|f| f.name.clone()).collect();
    for f in files {
        f.advisory = io::files::preview_sources(&f.name)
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
        let (ek, ak) = (Format::of(expected), Format::of(actual));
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
        return Ok(DiffReport::new(expected, actual, tol, vec![fd]));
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
    let masks = if names.iter().any(|n| misses_need_hit_mask(n)) {
        read_hits(expected).zip(read_hits(actual))
    } else {
        None
    };
    let mut files = Vec::with_capacity(pairs.len());
    for (name, ep, ap) in &pairs {
        let hits = masks
            .as_ref()
            .filter(|_| misses_need_hit_mask(name))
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
    Ok(DiffReport::new(expected, actual, tol, files))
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
    // The frames' arrays are what their files would hold: compared as diff_paths compares those.
    let arrays = |f: &Frame, name: &str| frame_npy(name, f).expect("an NPY file");
    let hits = |f: &Frame| hit_flags(&arrays(f, IDS_NPY).data);
    let (he, ha) = (hits(expected), hits(actual));
    let mut files = Vec::new();
    for name in [T_NPY, Z_NPY, UV_NPY, IDS_NPY] {
        let stem = load::stem(Path::new(name));
        let hits = misses_need_hit_mask(name).then_some((he.as_slice(), ha.as_slice()));
        files.push(compare_loaded(
            name,
            (ep, load::from_npy(&stem, arrays(expected, name))),
            (ap, load::from_npy(&stem, arrays(actual, name))),
            hits,
            tol,
        )?);
    }
    Ok(DiffReport::new(ep, ap, tol, files))
}
