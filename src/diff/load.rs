//! Loading the two sides of a diff: a file (through the readers of [`crate::io`]) or a frame's
//! array becomes channels of samples, each with what it takes to compare them.

use std::fmt::Write as _;
use std::path::Path;

use super::report::CompareKind;
use crate::error::{Error, Result};
use crate::io::{self, files, frame_files, Format, NpyArray, NpyData};

/// One channel's samples, by how they are compared.
pub(super) enum Samples {
    Float(Vec<f32>),
    /// Integers with the value that means "miss" (silhouette classification).
    Exact(Vec<u32>, u32),
    /// Samples with the full-scale value.
    Preview(Vec<u16>, u16),
}

/// One side of a file comparison.
pub(super) struct Loaded {
    pub(super) width: usize,
    pub(super) height: usize,
    /// Element type / layout, compared for equality.
    pub(super) dtype: String,
    pub(super) kind: CompareKind,
    pub(super) channels: Vec<(String, Samples)>,
}

/// The file name without its extension (`t.npy` → `t`), which names an NPY file's channel.
pub(super) fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn deinterleave<T: Copy>(data: &[T], c: usize) -> Vec<Vec<T>> {
    (0..c)
        .map(|k| data.iter().skip(k).step_by(c).copied().collect())
        .collect()
}

/// Reads a `.npy`, `.exr` or `.png` file, by its extension.
pub(super) fn load(path: &Path) -> Result<Loaded> {
    match Format::of(path) {
        Some(Format::Npy) => Ok(from_npy(&stem(path), io::read_npy(path)?)),
        Some(Format::Exr) => load_exr(path),
        Some(Format::Png) => load_png(path),
        None => Err(Error::InvalidFile {
            path: path.to_path_buf(),
            reason: "unknown file kind (expected .npy, .exr or .png)".into(),
        }),
    }
}

/// The channels of an NPY array of a file called `stem`.npy (read from disk or taken from a
/// frame by [`frame_files::frame_npy`]).
pub(super) fn from_npy(stem: &str, arr: NpyArray) -> Loaded {
    let (height, width) = (arr.shape[0], arr.shape[1]);
    let c = arr.shape.get(2).copied().unwrap_or(1);
    let names = files::npy_channel_names(stem, &arr.shape);
    let dtype = format!(
        "{} shape {}",
        arr.data.dtype_name(),
        shape_text(&arr.shape[2..])
    );
    let miss = frame_files::integer_miss(&arr.data).unwrap_or_default();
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
                .map(|p| Samples::Exact(p, miss))
                .collect(),
        ),
        NpyData::U8(v) => (
            CompareKind::Exact,
            deinterleave(&v, c)
                .into_iter()
                .map(|p| Samples::Exact(p.into_iter().map(u32::from).collect(), miss))
                .collect(),
        ),
    };
    Loaded {
        width,
        height,
        dtype,
        kind,
        channels: names.into_iter().zip(planes).collect(),
    }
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
    let img = io::read_exr(path)?;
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
    let img = io::read_png(path)?;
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
