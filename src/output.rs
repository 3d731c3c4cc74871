//! Writing render results to disk, never half-written, and reading them back.
//!
//! # Files and conventions
//!
//! [`write_frame`] writes one [`Frame`] as a fixed set of files into a folder. Every image is
//! `H` rows × `W` columns, rows top-down (row 0 is the top of the picture), pixel `(col, row)`
//! at index `row * W + col`, exactly as in [`Frame`].
//!
//! | file         | content                                                                 |
//! | ------------ | ----------------------------------------------------------------------- |
//! | `t.npy`      | `float32`, shape `(H, W)`: ray distance `t`; `+inf` on a miss             |
//! | `z.npy`      | `float32`, shape `(H, W)`: camera-space depth; `+inf` on a miss           |
//! | `uv.npy`     | `float32`, shape `(H, W, 2)`: barycentrics `[..., 0] = u`, `[..., 1] = v`; `0, 0` on a miss |
//! | `ids.npy`    | `uint32`, shape `(H, W)`: triangle id; `4294967295` ([`MISS_ID`]) on a miss |
//! | `mask.npy`   | `uint8`, shape `(H, W)`: `1` where the ray hit a triangle, `0` on a miss   |
//! | `depth.exr`  | OpenEXR, one layer, `float32` channels `T` and `Z` (as in the npy files; `+inf` on a miss) |
//! | `bary.exr`   | OpenEXR, one layer, `float32` channels `U` and `V` (`0` on a miss)         |
//! | `depth.png`  | 16-bit grey preview of `t`, see below                                    |
//! | `bary.png`   | 16-bit RGB preview of the barycentrics, see below                        |
//! | `ids.png`    | 16-bit RGB preview of the triangle ids, see below                        |
//! | `render.json`| the caller's metadata, pretty-printed JSON                               |
//!
//! The `.npy` files are plain NumPy version-1 files, little-endian, C order: `np.load` reads
//! them as they are. The EXR files are ZIP-compressed (lossless) scan-line images.
//!
//! The PNG files are previews for people, not data (the npy and EXR files are the data):
//!
//! * `depth.png`: `Luma16`. Hits are normalised over the hit range `[min t, max t]` of the
//!   frame: the **nearest hit is brightest** (65535), the farthest hit is dark grey
//!   ([`DEPTH_PREVIEW_FAR`], kept above black so that far hits stay visible); misses are 0
//!   (black). If all hits have the same `t`, they are all 65535.
//! * `bary.png`: `Rgb16` false colour: `R = 1−u−v`, `G = u`, `B = v` (each clamped to `[0, 1]`),
//!   so vertex A is red, B green and C blue; misses are black.
//! * `ids.png`: `Rgb16`, each triangle id hashed to a stable colour by [`id_colour`] (the same id
//!   gives the same colour in every image and every run; no hit colour is black); misses are
//!   black.
//!
//! # Atomicity
//!
//! Every file is first written in full to a temporary file in its target folder (named
//! `.<name>.<random>.tmp`), flushed and synced, and only then renamed over the target. A set of
//! files ([`AtomicSet`], used by [`write_frame`]) is renamed into place only once every file of
//! the set was written; if a rename fails part-way, the files already replaced are restored from
//! hard-linked (or copied) backups. So after an error, every target path still holds its earlier
//! content (or still does not exist), and no temporary file is left behind.
//!
//! # Reading
//!
//! [`read_npy`], [`read_exr`] and [`read_png`] read the formats back (used by [`crate::diff`]).
//! Their errors name the file.

use std::fs;
use std::io::{BufWriter, Cursor, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::frame::{Frame, MISS_ID};

/// `t.npy`: f32 (H, W) ray distances.
pub const T_NPY: &str = "t.npy";
/// `z.npy`: f32 (H, W) camera-space depths.
pub const Z_NPY: &str = "z.npy";
/// `uv.npy`: f32 (H, W, 2) barycentrics.
pub const UV_NPY: &str = "uv.npy";
/// `ids.npy`: u32 (H, W) triangle ids.
pub const IDS_NPY: &str = "ids.npy";
/// `mask.npy`: u8 (H, W), 1 = hit.
pub const MASK_NPY: &str = "mask.npy";
/// `depth.exr`: channels `T`, `Z`.
pub const DEPTH_EXR: &str = "depth.exr";
/// `bary.exr`: channels `U`, `V`.
pub const BARY_EXR: &str = "bary.exr";
/// `depth.png`: Luma16 preview of `t`.
pub const DEPTH_PNG: &str = "depth.png";
/// `bary.png`: Rgb16 barycentric false colour.
pub const BARY_PNG: &str = "bary.png";
/// `ids.png`: Rgb16 hashed id colours.
pub const IDS_PNG: &str = "ids.png";
/// `render.json`: the caller's metadata.
pub const RENDER_JSON: &str = "render.json";

/// Every file [`write_frame`] writes, in the order it writes them.
pub const STANDARD_FILES: [&str; 11] = [
    T_NPY,
    Z_NPY,
    UV_NPY,
    IDS_NPY,
    MASK_NPY,
    DEPTH_EXR,
    BARY_EXR,
    DEPTH_PNG,
    BARY_PNG,
    IDS_PNG,
    RENDER_JSON,
];

/// Grey level of the farthest hit in `depth.png` (the nearest is 65535, misses are 0).
pub const DEPTH_PREVIEW_FAR: u16 = 8192;

// ---------------------------------------------------------------------------------------------
// Atomic writes
// ---------------------------------------------------------------------------------------------

struct Pending {
    target: PathBuf,
    temp: tempfile::NamedTempFile,
}

/// A set of files written all-or-nothing.
///
/// [`AtomicSet::add`] writes a file's full content to a temporary file next to its target right
/// away; [`AtomicSet::commit`] renames all of them into place. Dropping the set without
/// committing (for example after an error from `add`) deletes the temporary files and leaves the
/// targets untouched.
///
/// ```no_run
/// # fn main() -> tuvcast::Result<()> {
/// let mut set = tuvcast::output::AtomicSet::new();
/// set.add_bytes("out/a.txt", b"first")?;
/// set.add("out/b.txt", |w| w.write_all(b"second"))?;
/// let written = set.commit()?; // both or neither
/// # Ok(()) }
/// ```
#[derive(Default)]
pub struct AtomicSet {
    pending: Vec<Pending>,
    /// Test hook: make the rename of the file with this index fail.
    #[cfg(test)]
    fail_rename_at: Option<usize>,
}

impl std::fmt::Debug for AtomicSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AtomicSet")
            .field(
                "targets",
                &self.pending.iter().map(|p| &p.target).collect::<Vec<_>>(),
            )
            .finish()
    }
}

fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

fn temp_builder_for<'a>(prefix: &'a str) -> tempfile::Builder<'a, 'static> {
    let mut b = tempfile::Builder::new();
    b.prefix(prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // Like File::create: 0666 less the umask (NamedTempFile's default would be 0600).
        b.permissions(fs::Permissions::from_mode(0o666));
    }
    b
}

fn temp_prefix(target: &Path) -> String {
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    format!(".{name}.")
}

fn check_target(target: &Path) -> Result<()> {
    if target.file_name().is_none() {
        return Err(Error::output(target, "the path does not name a file"));
    }
    match fs::symlink_metadata(target) {
        Ok(m) if m.is_dir() => Err(Error::output(target, "the path is a directory")),
        _ => Ok(()),
    }
}

impl AtomicSet {
    /// An empty set.
    pub fn new() -> AtomicSet {
        AtomicSet::default()
    }

    /// Number of files added so far.
    pub fn len(&self) -> usize {
        self.pending.len()
    }

    /// Whether no file was added yet.
    pub fn is_empty(&self) -> bool {
        self.pending.is_empty()
    }

    /// The target paths added so far, in order.
    pub fn targets(&self) -> impl Iterator<Item = &Path> {
        self.pending.iter().map(|p| p.target.as_path())
    }

    /// Writes one file of the set: `write` gets a (buffered) writer onto a temporary file in the
    /// target's folder, which must exist. The target is not touched until [`Self::commit`].
    ///
    /// Fails (and writes nothing) if the target is already in the set, is a directory, or its
    /// folder is missing, or if `write` fails; its error becomes [`Error::Output`] naming the
    /// target.
    pub fn add<P, F, E>(&mut self, path: P, write: F) -> Result<()>
    where
        P: Into<PathBuf>,
        F: FnOnce(&mut dyn Write) -> std::result::Result<(), E>,
        E: std::fmt::Display,
    {
        let target: PathBuf = path.into();
        if self.pending.iter().any(|p| p.target == target) {
            return Err(Error::InvalidArgument(format!(
                "{} is written twice in one set",
                target.display()
            )));
        }
        check_target(&target)?;
        let temp = write_temp(&target, write)?;
        self.pending.push(Pending { target, temp });
        Ok(())
    }

    /// [`Self::add`] with content already in memory.
    pub fn add_bytes(&mut self, path: impl Into<PathBuf>, bytes: &[u8]) -> Result<()> {
        self.add(path, |w| w.write_all(bytes))
    }

    /// Renames every file of the set into place and returns their paths, in the order added.
    ///
    /// If a rename fails, the targets already replaced are restored, so on error every target
    /// holds what it held before; the temporary files are removed in every case.
    pub fn commit(self) -> Result<Vec<PathBuf>> {
        #[cfg(test)]
        let fail_at = self.fail_rename_at;
        #[cfg(not(test))]
        let fail_at: Option<usize> = None;

        // Phase 1: re-check the targets and keep a backup of each existing one.
        let mut backups: Vec<Option<tempfile::TempPath>> = Vec::with_capacity(self.pending.len());
        for p in &self.pending {
            check_target(&p.target)?;
            backups.push(backup(&p.target)?);
        }

        // Phase 2: rename; on a failure, undo the renames done so far.
        let mut done: Vec<PathBuf> = Vec::with_capacity(self.pending.len());
        for (i, p) in self.pending.into_iter().enumerate() {
            let result = if fail_at == Some(i) {
                Err(std::io::Error::other("injected rename failure"))
            } else {
                p.temp.persist(&p.target).map(|_| ()).map_err(|e| e.error)
            };
            if let Err(e) = result {
                let mut restore_errors = Vec::new();
                for (j, target) in done.iter().enumerate() {
                    let r = match backups[j].take() {
                        Some(b) => b.persist(target).map_err(|e| e.error),
                        None => fs::remove_file(target),
                    };
                    if let Err(re) = r {
                        restore_errors.push(format!("{}: {re}", target.display()));
                    }
                }
                let reason = if restore_errors.is_empty() {
                    format!("{e}; no file of the set was replaced")
                } else {
                    format!(
                        "{e}; restoring the files already replaced failed too: {}",
                        restore_errors.join(", ")
                    )
                };
                return Err(Error::output(&p.target, reason));
            }
            done.push(p.target);
        }
        // Backups are deleted as they drop.
        drop(backups);
        sync_dirs(done.iter().map(|p| parent_dir(p)));
        Ok(done)
    }
}

/// A hard link (or, where links are refused, a copy) of an existing `target` next to it, deleted
/// when dropped.
fn backup(target: &Path) -> Result<Option<tempfile::TempPath>> {
    if fs::symlink_metadata(target).is_err() {
        return Ok(None);
    }
    let prefix = format!("{}bak.", temp_prefix(target));
    let b = temp_builder_for(&prefix);
    let dir = parent_dir(target);
    let made = b
        .make_in(dir, |p| fs::hard_link(target, p))
        .or_else(|_| b.make_in(dir, |p| fs::copy(target, p).map(|_| ())))
        .map_err(|e| Error::output(target, format!("cannot back up the previous file: {e}")))?;
    Ok(Some(made.into_temp_path()))
}

fn write_temp<F, E>(target: &Path, write: F) -> Result<tempfile::NamedTempFile>
where
    F: FnOnce(&mut dyn Write) -> std::result::Result<(), E>,
    E: std::fmt::Display,
{
    let dir = parent_dir(target);
    let prefix = temp_prefix(target);
    let mut temp = temp_builder_for(&prefix).tempfile_in(dir).map_err(|e| {
        Error::output(
            target,
            format!("cannot create a file in {}: {e}", dir.display()),
        )
    })?;
    {
        let mut w = BufWriter::new(temp.as_file_mut());
        write(&mut w).map_err(|e| Error::output(target, e))?;
        w.flush().map_err(|e| Error::output(target, e))?;
    }
    temp.as_file()
        .sync_all()
        .map_err(|e| Error::output(target, e))?;
    Ok(temp)
}

fn sync_dirs<'a>(dirs: impl Iterator<Item = &'a Path>) {
    #[cfg(unix)]
    {
        let mut seen: Vec<&Path> = Vec::new();
        for d in dirs {
            if !seen.contains(&d) {
                seen.push(d);
                // Best effort: the renames are done; this only makes them durable sooner.
                if let Ok(f) = fs::File::open(d) {
                    let _ = f.sync_all();
                }
            }
        }
    }
    #[cfg(not(unix))]
    let _ = dirs;
}

/// Writes one file atomically: `write` fills a temporary file next to `path`, which is renamed
/// over `path` only if `write` succeeded. On error the previous file at `path` is intact.
pub fn write_atomic<F, E>(path: impl AsRef<Path>, write: F) -> Result<PathBuf>
where
    F: FnOnce(&mut dyn Write) -> std::result::Result<(), E>,
    E: std::fmt::Display,
{
    let mut set = AtomicSet::new();
    set.add(path.as_ref(), write)?;
    Ok(set.commit()?.remove(0))
}

// ---------------------------------------------------------------------------------------------
// Encoders
// ---------------------------------------------------------------------------------------------

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for u32 {}
    impl Sealed for u8 {}
}

/// Element types [`encode_npy`] writes: `f32` (`<f4`), `u32` (`<u4`), `u8` (`|u1`).
pub trait NpyElement: sealed::Sealed + npyz::AutoSerialize + Copy {}
impl NpyElement for f32 {}
impl NpyElement for u32 {}
impl NpyElement for u8 {}

/// Writes a C-order NPY (version 1) array of `shape` to `w`. `data.len()` must equal the product
/// of `shape`.
pub fn write_npy<T: NpyElement>(mut w: impl Write, shape: &[usize], data: &[T]) -> Result<()> {
    let n: usize = shape.iter().product();
    if n != data.len() {
        return Err(Error::InvalidArgument(format!(
            "NPY shape {shape:?} needs {n} elements, got {}",
            data.len()
        )));
    }
    use npyz::WriterBuilder;
    let shape: Vec<u64> = shape.iter().map(|&s| s as u64).collect();
    let io = |e: std::io::Error| Error::InvalidArgument(format!("cannot encode NPY: {e}"));
    let mut writer = npyz::WriteOptions::<T>::new()
        .default_dtype()
        .shape(&shape)
        .writer(&mut w)
        .begin_nd()
        .map_err(io)?;
    writer.extend(data.iter().copied()).map_err(io)?;
    writer.finish().map_err(io)?;
    Ok(())
}

/// [`write_npy`] into a new buffer.
pub fn encode_npy<T: NpyElement>(shape: &[usize], data: &[T]) -> Result<Vec<u8>> {
    let mut buf = Vec::new();
    write_npy(&mut buf, shape, data)?;
    Ok(buf)
}

/// Encodes a one-layer OpenEXR image of `float32` channels (ZIP, lossless). Each channel holds
/// `width * height` samples, rows top-down. Channels are stored sorted by name, as EXR requires.
pub fn encode_exr(width: u32, height: u32, channels: &[(&str, &[f32])]) -> Result<Vec<u8>> {
    use exr::prelude::{
        AnyChannel, AnyChannels, Encoding, FlatSamples, Image, SmallVec, Text, WritableImage,
    };
    let n = width as usize * height as usize;
    if n == 0 {
        return Err(Error::InvalidArgument(
            "an EXR image needs at least one pixel".into(),
        ));
    }
    if channels.is_empty() {
        return Err(Error::InvalidArgument(
            "an EXR image needs at least one channel".into(),
        ));
    }
    let mut list = Vec::with_capacity(channels.len());
    for (name, data) in channels {
        if data.len() != n {
            return Err(Error::InvalidArgument(format!(
                "EXR channel {name}: {width}×{height} needs {n} samples, got {}",
                data.len()
            )));
        }
        let text = Text::new_or_none(*name).ok_or_else(|| {
            Error::InvalidArgument(format!("EXR channel name {name:?} is not valid"))
        })?;
        list.push(AnyChannel::new(text, FlatSamples::F32(data.to_vec())));
    }
    let image = Image::from_encoded_channels(
        (width as usize, height as usize),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(SmallVec::from_vec(list)),
    );
    let mut cursor = Cursor::new(Vec::new());
    image
        .write()
        .to_buffered(&mut cursor)
        .map_err(|e| Error::InvalidArgument(format!("cannot encode EXR: {e}")))?;
    Ok(cursor.into_inner())
}

/// Encodes a 16-bit grey PNG (`data.len() == width * height`).
pub fn encode_png_luma16(width: u32, height: u32, data: &[u16]) -> Result<Vec<u8>> {
    encode_png16(width, height, 1, data)
}

/// Encodes a 16-bit RGB PNG from interleaved samples (`data.len() == 3 * width * height`).
pub fn encode_png_rgb16(width: u32, height: u32, data: &[u16]) -> Result<Vec<u8>> {
    encode_png16(width, height, 3, data)
}

fn encode_png16(width: u32, height: u32, channels: usize, data: &[u16]) -> Result<Vec<u8>> {
    let n = width as usize * height as usize * channels;
    if width == 0 || height == 0 || data.len() != n {
        return Err(Error::InvalidArgument(format!(
            "PNG {width}×{height}×{channels} needs {n} samples, got {}",
            data.len()
        )));
    }
    let mut buf = Vec::new();
    let bad = |e: image::ImageError| Error::InvalidArgument(format!("cannot encode PNG: {e}"));
    let encoder = image::codecs::png::PngEncoder::new(&mut buf);
    match channels {
        1 => image::ImageBuffer::<image::Luma<u16>, &[u16]>::from_raw(width, height, data)
            .expect("length checked")
            .write_with_encoder(encoder)
            .map_err(bad)?,
        _ => image::ImageBuffer::<image::Rgb<u16>, &[u16]>::from_raw(width, height, data)
            .expect("length checked")
            .write_with_encoder(encoder)
            .map_err(bad)?,
    }
    Ok(buf)
}

/// Encodes an 8-bit RGB PNG from interleaved samples (used for diff heat maps).
pub fn encode_png_rgb8(width: u32, height: u32, data: &[u8]) -> Result<Vec<u8>> {
    let n = width as usize * height as usize * 3;
    if width == 0 || height == 0 || data.len() != n {
        return Err(Error::InvalidArgument(format!(
            "PNG {width}×{height}×3 needs {n} samples, got {}",
            data.len()
        )));
    }
    let mut buf = Vec::new();
    image::ImageBuffer::<image::Rgb<u8>, &[u8]>::from_raw(width, height, data)
        .expect("length checked")
        .write_with_encoder(image::codecs::png::PngEncoder::new(&mut buf))
        .map_err(|e| Error::InvalidArgument(format!("cannot encode PNG: {e}")))?;
    Ok(buf)
}

/// The stable preview colour of a triangle id in `ids.png` (16-bit RGB). A hash of the id, never
/// black and never dark (each channel is at least 16384), so misses (black) stand out.
pub fn id_colour(id: u32) -> [u16; 3] {
    // SplitMix64 finaliser: cheap, stable, and neighbouring ids get unrelated colours.
    let mut x = u64::from(id).wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^= x >> 31;
    let ch = |k: u32| -> u16 {
        let h = ((x >> (16 * k)) & 0xFFFF) as u32;
        (16384 + h * 49151 / 65535) as u16
    };
    [ch(0), ch(1), ch(2)]
}

/// `depth.png` samples (Luma16): nearest hit 65535, farthest [`DEPTH_PREVIEW_FAR`], linear in
/// `t` between; misses (and hits with a non-finite `t`) 0.
pub fn depth_preview(frame: &Frame) -> Vec<u16> {
    let hit_t = |i: usize| -> Option<f32> {
        let t = frame.t[i];
        (frame.ids[i] != MISS_ID && t.is_finite()).then_some(t)
    };
    let n = frame.pixel_count();
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for t in (0..n).filter_map(hit_t) {
        lo = lo.min(t);
        hi = hi.max(t);
    }
    let range = f64::from(hi) - f64::from(lo);
    let far = f64::from(DEPTH_PREVIEW_FAR);
    (0..n)
        .map(|i| match hit_t(i) {
            None => 0,
            Some(_) if range <= 0.0 || !range.is_finite() => u16::MAX,
            Some(t) => {
                let s = (f64::from(hi) - f64::from(t)) / range; // 1 = nearest
                (far + s * (65535.0 - far)).round().clamp(1.0, 65535.0) as u16
            }
        })
        .collect()
}

/// `bary.png` samples (Rgb16, interleaved): `R = 1−u−v`, `G = u`, `B = v`; misses black.
pub fn bary_preview(frame: &Frame) -> Vec<u16> {
    let q = |x: f32| -> u16 {
        if x.is_nan() {
            0
        } else {
            (f64::from(x).clamp(0.0, 1.0) * 65535.0).round() as u16
        }
    };
    let mut out = Vec::with_capacity(frame.pixel_count() * 3);
    for (i, &[u, v]) in frame.uv.iter().enumerate().take(frame.pixel_count()) {
        if frame.ids[i] == MISS_ID {
            out.extend_from_slice(&[0, 0, 0]);
        } else {
            out.extend_from_slice(&[q(1.0 - u - v), q(u), q(v)]);
        }
    }
    out
}

/// `ids.png` samples (Rgb16, interleaved): [`id_colour`] per hit, misses black.
pub fn ids_preview(frame: &Frame) -> Vec<u16> {
    let mut out = Vec::with_capacity(frame.pixel_count() * 3);
    for &id in &frame.ids {
        if id == MISS_ID {
            out.extend_from_slice(&[0, 0, 0]);
        } else {
            out.extend_from_slice(&id_colour(id));
        }
    }
    out
}

fn check_frame(frame: &Frame) -> Result<()> {
    let n = frame.pixel_count();
    if n == 0 {
        return Err(Error::InvalidArgument(format!(
            "cannot write a {}×{} frame: it has no pixels",
            frame.width, frame.height
        )));
    }
    let lens = [
        frame.t.len(),
        frame.z.len(),
        frame.uv.len(),
        frame.ids.len(),
    ];
    if lens.iter().any(|&l| l != n) {
        return Err(Error::InvalidArgument(format!(
            "frame arrays do not match its {}×{} size ({n} pixels): t {}, z {}, uv {}, ids {}",
            frame.width, frame.height, lens[0], lens[1], lens[2], lens[3]
        )));
    }
    Ok(())
}

/// Encodes one of the [`STANDARD_FILES`] of `frame` (`meta` is used by `render.json` only).
pub fn encode_frame_file(name: &str, frame: &Frame, meta: &serde_json::Value) -> Result<Vec<u8>> {
    check_frame(frame)?;
    let (w, h) = (frame.width, frame.height);
    let hw = [h as usize, w as usize];
    match name {
        T_NPY => encode_npy(&hw, &frame.t),
        Z_NPY => encode_npy(&hw, &frame.z),
        UV_NPY => encode_npy(
            &[hw[0], hw[1], 2],
            bytemuck::cast_slice::<[f32; 2], f32>(&frame.uv),
        ),
        IDS_NPY => encode_npy(&hw, &frame.ids),
        MASK_NPY => encode_npy(&hw, &frame.mask()),
        DEPTH_EXR => encode_exr(w, h, &[("T", &frame.t), ("Z", &frame.z)]),
        BARY_EXR => {
            let u: Vec<f32> = frame.uv.iter().map(|p| p[0]).collect();
            let v: Vec<f32> = frame.uv.iter().map(|p| p[1]).collect();
            encode_exr(w, h, &[("U", &u), ("V", &v)])
        }
        DEPTH_PNG => encode_png_luma16(w, h, &depth_preview(frame)),
        BARY_PNG => encode_png_rgb16(w, h, &bary_preview(frame)),
        IDS_PNG => encode_png_rgb16(w, h, &ids_preview(frame)),
        RENDER_JSON => {
            let mut s = serde_json::to_vec_pretty(meta)
                .map_err(|e| Error::InvalidArgument(format!("cannot encode render.json: {e}")))?;
            s.push(b'\n');
            Ok(s)
        }
        other => Err(Error::InvalidArgument(format!(
            "{other:?} is not a standard output file (one of {})",
            STANDARD_FILES.join(", ")
        ))),
    }
}

/// Writes the chosen [`STANDARD_FILES`] of `frame` into `dir` (created if needed) as one
/// [`AtomicSet`]: all of them, or none. Returns the paths written, in the order of `names`.
pub fn write_frame_files(
    dir: &Path,
    frame: &Frame,
    names: &[&str],
    meta: &serde_json::Value,
) -> Result<Vec<PathBuf>> {
    check_frame(frame)?;
    // Encode everything before touching the disk.
    let encoded = names
        .iter()
        .map(|&name| encode_frame_file(name, frame, meta).map(|b| (name, b)))
        .collect::<Result<Vec<_>>>()?;
    fs::create_dir_all(dir)
        .map_err(|e| Error::output(dir, format!("cannot create folder: {e}")))?;
    let mut set = AtomicSet::new();
    for (name, bytes) in &encoded {
        set.add_bytes(dir.join(name), bytes)?;
    }
    set.commit()
}

/// Writes every one of the [`STANDARD_FILES`] of `frame` into `dir` (created if needed), all or
/// none, and returns their paths. See the [module docs](self) for the files' content.
pub fn write_frame(dir: &Path, frame: &Frame, meta: &serde_json::Value) -> Result<Vec<PathBuf>> {
    write_frame_files(dir, frame, &STANDARD_FILES, meta)
}

// ---------------------------------------------------------------------------------------------
// Readers
// ---------------------------------------------------------------------------------------------

/// The elements of an NPY array read by [`read_npy`].
#[derive(Clone, Debug, PartialEq)]
pub enum NpyData {
    /// `<f4` / `>f4`.
    F32(Vec<f32>),
    /// `<u4` / `>u4`.
    U32(Vec<u32>),
    /// `|u1`, or `|b1` (bool, read as 0/1).
    U8(Vec<u8>),
}

impl NpyData {
    /// The NumPy name of the element type: `float32`, `uint32` or `uint8`.
    pub fn dtype_name(&self) -> &'static str {
        match self {
            NpyData::F32(_) => "float32",
            NpyData::U32(_) => "uint32",
            NpyData::U8(_) => "uint8",
        }
    }
    /// Number of elements.
    pub fn len(&self) -> usize {
        match self {
            NpyData::F32(v) => v.len(),
            NpyData::U32(v) => v.len(),
            NpyData::U8(v) => v.len(),
        }
    }
    /// Whether there are no elements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// An NPY array: C-order elements of `shape` (`(H, W)` or `(H, W, C)`).
#[derive(Clone, Debug, PartialEq)]
pub struct NpyArray {
    pub shape: Vec<usize>,
    pub data: NpyData,
}

fn invalid(path: &Path, reason: impl std::fmt::Display) -> Error {
    Error::InvalidFile {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    }
}

fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    fs::read(path).map_err(|e| Error::io(path, e))
}

/// Reads an NPY file of `float32`, `uint32` or `uint8` (or `bool`) elements, 2-D `(H, W)` or 3-D
/// `(H, W, C)`, C order.
pub fn read_npy(path: &Path) -> Result<NpyArray> {
    decode_npy(&read_bytes(path)?).map_err(|e| invalid(path, e))
}

/// [`read_npy`] from memory; the error is a bare reason.
pub fn decode_npy(bytes: &[u8]) -> std::result::Result<NpyArray, String> {
    use npyz::{DType, TypeChar};
    let npy = npyz::NpyFile::new(bytes).map_err(|e| format!("not a valid NPY file: {e}"))?;
    let shape: Vec<usize> = npy.shape().iter().map(|&s| s as usize).collect();
    if !(2..=3).contains(&shape.len()) {
        return Err(format!(
            "NPY array has shape {shape:?}; expected (H, W) or (H, W, C)"
        ));
    }
    if shape.len() == 3 && npy.order() == npyz::Order::Fortran {
        return Err("NPY array is in Fortran order; save it in C order".into());
    }
    if npy.order() == npyz::Order::Fortran && shape[0] > 1 && shape[1] > 1 {
        return Err("NPY array is in Fortran order; save it in C order".into());
    }
    let dtype = npy.dtype();
    let read_err = |e: std::io::Error| format!("cannot read NPY data: {e}");
    let data = match &dtype {
        DType::Plain(ts) => match (ts.type_char(), ts.size_field()) {
            (TypeChar::Float, 4) => NpyData::F32(npy.into_vec::<f32>().map_err(read_err)?),
            (TypeChar::Uint, 4) => NpyData::U32(npy.into_vec::<u32>().map_err(read_err)?),
            (TypeChar::Uint, 1) => NpyData::U8(npy.into_vec::<u8>().map_err(read_err)?),
            (TypeChar::Bool, 1) => NpyData::U8(
                npy.into_vec::<bool>()
                    .map_err(read_err)?
                    .into_iter()
                    .map(u8::from)
                    .collect(),
            ),
            _ => {
                return Err(format!(
                    "NPY dtype {} is not supported (expected float32, uint32, uint8 or bool)",
                    dtype.descr()
                ))
            }
        },
        _ => {
            return Err(format!(
                "NPY dtype {} is not supported (expected float32, uint32, uint8 or bool)",
                dtype.descr()
            ))
        }
    };
    let n: usize = shape.iter().product();
    if data.len() != n {
        return Err(format!(
            "NPY array has {} elements, its shape {shape:?} needs {n}",
            data.len()
        ));
    }
    Ok(NpyArray { shape, data })
}

/// The `float32` channels of the first layer of an EXR file, by name.
#[derive(Clone, Debug, PartialEq)]
pub struct ExrImage {
    pub width: usize,
    pub height: usize,
    /// `(name, samples)`, sorted by name; samples row-major, rows top-down.
    pub channels: Vec<(String, Vec<f32>)>,
}

impl ExrImage {
    /// The samples of the channel called `name`.
    pub fn channel(&self, name: &str) -> Option<&[f32]> {
        self.channels
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }
    /// The channel names, sorted.
    pub fn channel_names(&self) -> Vec<&str> {
        self.channels.iter().map(|(n, _)| n.as_str()).collect()
    }
}

/// Reads the first layer of an EXR file (its full-resolution level): every `float32` channel,
/// and `float16` channels widened to `f32`; `uint32` channels are left out.
pub fn read_exr(path: &Path) -> Result<ExrImage> {
    decode_exr(&read_bytes(path)?).map_err(|e| invalid(path, e))
}

/// [`read_exr`] from memory; the error is a bare reason.
pub fn decode_exr(bytes: &[u8]) -> std::result::Result<ExrImage, String> {
    use exr::prelude::{read, FlatSamples, ReadChannels, ReadLayers};
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_buffered(Cursor::new(bytes))
        .map_err(|e| format!("not a readable EXR file: {e}"))?;
    let layer = image.layer_data;
    let (width, height) = (layer.size.width(), layer.size.height());
    let n = width * height;
    let mut channels = Vec::new();
    for ch in &layer.channel_data.list {
        let name = ch.name.to_string();
        let samples: Vec<f32> = match &ch.sample_data {
            FlatSamples::F32(v) => v.clone(),
            FlatSamples::F16(v) => v.iter().map(|s| s.to_f32()).collect(),
            FlatSamples::U32(_) => continue,
        };
        if samples.len() != n {
            return Err(format!(
                "EXR channel {name} has {} samples for {width}×{height} pixels (subsampled channels are not supported)",
                samples.len()
            ));
        }
        channels.push((name, samples));
    }
    channels.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(ExrImage {
        width,
        height,
        channels,
    })
}

/// A PNG image as 16-bit samples.
#[derive(Clone, Debug, PartialEq)]
pub struct PngImage {
    pub width: u32,
    pub height: u32,
    /// Samples per pixel: 1 (grey), 2 (grey + alpha), 3 (RGB) or 4 (RGBA).
    pub channels: u8,
    /// 8 or 16: the file's sample depth. Samples keep their value (0..=255 for 8-bit files).
    pub bit_depth: u8,
    /// Interleaved samples, row-major, rows top-down.
    pub data: Vec<u16>,
}

impl PngImage {
    /// The largest sample value of this bit depth (255 or 65535).
    pub fn max_value(&self) -> u16 {
        if self.bit_depth == 8 {
            255
        } else {
            u16::MAX
        }
    }
    /// Names of the samples of a pixel: `Y`, `YA`, `RGB` or `RGBA`, one letter each.
    pub fn channel_names(&self) -> &'static [&'static str] {
        match self.channels {
            1 => &["Y"],
            2 => &["Y", "A"],
            3 => &["R", "G", "B"],
            _ => &["R", "G", "B", "A"],
        }
    }
}

/// Reads an 8- or 16-bit PNG (grey, grey+alpha, RGB or RGBA; palette images are expanded to RGB(A)
/// 8-bit).
pub fn read_png(path: &Path) -> Result<PngImage> {
    decode_png(&read_bytes(path)?).map_err(|e| invalid(path, e))
}

/// [`read_png`] from memory; the error is a bare reason.
pub fn decode_png(bytes: &[u8]) -> std::result::Result<PngImage, String> {
    use image::DynamicImage as D;
    let img = image::load_from_memory_with_format(bytes, image::ImageFormat::Png)
        .map_err(|e| format!("not a readable PNG file: {e}"))?;
    let (width, height) = (img.width(), img.height());
    let widen = |v: &[u8]| v.iter().map(|&x| u16::from(x)).collect::<Vec<u16>>();
    let (channels, bit_depth, data) = match &img {
        D::ImageLuma8(b) => (1, 8, widen(b.as_raw())),
        D::ImageLumaA8(b) => (2, 8, widen(b.as_raw())),
        D::ImageRgb8(b) => (3, 8, widen(b.as_raw())),
        D::ImageRgba8(b) => (4, 8, widen(b.as_raw())),
        D::ImageLuma16(b) => (1, 16, b.as_raw().clone()),
        D::ImageLumaA16(b) => (2, 16, b.as_raw().clone()),
        D::ImageRgb16(b) => (3, 16, b.as_raw().clone()),
        D::ImageRgba16(b) => (4, 16, b.as_raw().clone()),
        other => return Err(format!("unsupported PNG colour type {:?}", other.color())),
    };
    Ok(PngImage {
        width,
        height,
        channels,
        bit_depth,
        data,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_frame() -> Frame {
        // 4 wide, 3 high; a few misses.
        let (w, h) = (4u32, 3u32);
        let mut f = Frame::empty(w, h);
        for i in 0..(w * h) as usize {
            if i % 5 == 3 {
                continue; // miss
            }
            f.t[i] = 1.0 + i as f32 * 0.25;
            f.z[i] = 0.9 + i as f32 * 0.2;
            f.uv[i] = [i as f32 / 24.0, 1.0 - i as f32 / 12.0 - i as f32 / 24.0];
            f.ids[i] = (i as u32) * 7 + 1;
        }
        f
    }

    fn file_names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn npy_round_trip_all_kinds() {
        let f = sample_frame();
        let meta = serde_json::json!({});
        let t = decode_npy(&encode_frame_file(T_NPY, &f, &meta).unwrap()).unwrap();
        assert_eq!(t.shape, vec![3, 4]);
        assert_eq!(t.data, NpyData::F32(f.t.clone()));
        let uv = decode_npy(&encode_frame_file(UV_NPY, &f, &meta).unwrap()).unwrap();
        assert_eq!(uv.shape, vec![3, 4, 2]);
        let flat: Vec<f32> = f.uv.iter().flatten().copied().collect();
        assert_eq!(uv.data, NpyData::F32(flat));
        let ids = decode_npy(&encode_frame_file(IDS_NPY, &f, &meta).unwrap()).unwrap();
        assert_eq!(ids.data, NpyData::U32(f.ids.clone()));
        let mask = decode_npy(&encode_frame_file(MASK_NPY, &f, &meta).unwrap()).unwrap();
        assert_eq!(mask.data, NpyData::U8(f.mask()));
        assert_eq!(mask.data.dtype_name(), "uint8");
    }

    #[test]
    fn npy_header_is_what_numpy_expects() {
        let bytes = encode_npy(&[3, 4], &[0f32; 12]).unwrap();
        assert_eq!(&bytes[..6], b"\x93NUMPY");
        let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        let header = std::str::from_utf8(&bytes[10..10 + header_len]).unwrap();
        assert!(header.contains("'descr': '<f4'"), "{header}");
        assert!(header.contains("'fortran_order': False"), "{header}");
        assert!(header.contains("'shape': (3, 4"), "{header}");
        assert_eq!((10 + header_len) % 64, 0, "data must be 64-byte aligned");
        assert_eq!(bytes.len(), 10 + header_len + 12 * 4);

        let u8s = encode_npy(&[2, 2], &[1u8, 0, 1, 1]).unwrap();
        let hl = u16::from_le_bytes([u8s[8], u8s[9]]) as usize;
        assert!(std::str::from_utf8(&u8s[10..10 + hl])
            .unwrap()
            .contains("'|u1'"));
        let u32s = encode_npy(&[1, 2, 2], &[1u32, 2, 3, 4]).unwrap();
        let hl = u16::from_le_bytes([u32s[8], u32s[9]]) as usize;
        let h = std::str::from_utf8(&u32s[10..10 + hl]).unwrap();
        assert!(h.contains("'<u4'") && h.contains("(1, 2, 2"), "{h}");
    }

    #[test]
    fn npy_shape_must_match() {
        assert!(matches!(
            encode_npy(&[2, 2], &[0f32; 3]),
            Err(Error::InvalidArgument(_))
        ));
    }

    #[test]
    fn npy_rejects_other_dtypes_and_ranks() {
        use npyz::WriterBuilder;
        let mut buf = Vec::new();
        let mut w = npyz::WriteOptions::<f64>::new()
            .default_dtype()
            .shape(&[1, 2])
            .writer(&mut buf)
            .begin_nd()
            .unwrap();
        w.extend([1.0, 2.0]).unwrap();
        w.finish().unwrap();
        let e = decode_npy(&buf).unwrap_err();
        assert!(e.contains("<f8"), "{e}");
        let one_d = encode_npy(&[4], &[0f32; 4]).unwrap();
        assert!(decode_npy(&one_d).unwrap_err().contains("shape"));
        assert!(decode_npy(b"not an npy").is_err());
    }

    #[test]
    fn exr_round_trip_keeps_inf_and_names() {
        let f = sample_frame();
        let meta = serde_json::json!({});
        let depth = decode_exr(&encode_frame_file(DEPTH_EXR, &f, &meta).unwrap()).unwrap();
        assert_eq!((depth.width, depth.height), (4, 3));
        assert_eq!(depth.channel_names(), vec!["T", "Z"]);
        assert_eq!(depth.channel("T").unwrap(), &f.t[..]);
        assert_eq!(depth.channel("Z").unwrap(), &f.z[..]);
        assert!(depth.channel("T").unwrap()[3].is_infinite());
        let bary = decode_exr(&encode_frame_file(BARY_EXR, &f, &meta).unwrap()).unwrap();
        assert_eq!(bary.channel_names(), vec!["U", "V"]);
        let u: Vec<f32> = f.uv.iter().map(|p| p[0]).collect();
        let v: Vec<f32> = f.uv.iter().map(|p| p[1]).collect();
        assert_eq!(bary.channel("U").unwrap(), &u[..]);
        assert_eq!(bary.channel("V").unwrap(), &v[..]);
        assert_eq!(bary.channel("U").unwrap()[3], 0.0);
    }

    #[test]
    fn exr_reads_with_the_exr_crate_directly() {
        // Independent of decode_exr: the plain exr API sees the same channels and values.
        let data: Vec<f32> = (0..6).map(|i| i as f32 * 0.5).collect();
        let bytes = encode_exr(3, 2, &[("T", &data)]).unwrap();
        use exr::prelude::*;
        let image = read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .all_layers()
            .all_attributes()
            .from_buffered(Cursor::new(&bytes))
            .unwrap();
        assert_eq!(image.layer_data.len(), 1);
        let layer = &image.layer_data[0];
        assert_eq!(layer.size, Vec2(3, 2));
        let ch = &layer.channel_data.list[0];
        assert_eq!(ch.name.to_string(), "T");
        match &ch.sample_data {
            FlatSamples::F32(v) => assert_eq!(v, &data),
            other => panic!("expected f32 samples, got {other:?}"),
        }
    }

    #[test]
    fn png_round_trip_and_previews() {
        let f = sample_frame();
        let meta = serde_json::json!({});
        let depth = decode_png(&encode_frame_file(DEPTH_PNG, &f, &meta).unwrap()).unwrap();
        assert_eq!(
            (depth.width, depth.height, depth.channels, depth.bit_depth),
            (4, 3, 1, 16)
        );
        assert_eq!(depth.data, depth_preview(&f));
        // Nearest hit (index 0, t = 1) brightest, farthest (index 11) darkest hit, miss black.
        assert_eq!(depth.data[0], 65535);
        assert_eq!(depth.data[11], DEPTH_PREVIEW_FAR);
        assert_eq!(depth.data[3], 0);
        assert!(depth.data[1] < depth.data[0] && depth.data[1] > depth.data[2]);

        let bary = decode_png(&encode_frame_file(BARY_PNG, &f, &meta).unwrap()).unwrap();
        assert_eq!((bary.channels, bary.bit_depth), (3, 16));
        assert_eq!(bary.data, bary_preview(&f));
        assert_eq!(&bary.data[9..12], &[0, 0, 0]); // pixel 3 is a miss
        assert_eq!(&bary.data[0..3], &[0, 0, 65535]); // u = 0, v = 1 → blue

        let ids = decode_png(&encode_frame_file(IDS_PNG, &f, &meta).unwrap()).unwrap();
        assert_eq!(ids.data, ids_preview(&f));
        assert_eq!(&ids.data[0..3], &id_colour(1));
        assert_eq!(&ids.data[9..12], &[0, 0, 0]);
    }

    #[test]
    fn id_colours_are_stable_and_never_dark() {
        assert_eq!(id_colour(0), id_colour(0));
        assert_ne!(id_colour(0), id_colour(1));
        for id in [0, 1, 2, 1000, u32::MAX - 1] {
            assert!(id_colour(id).iter().all(|&c| c >= 16384));
        }
    }

    #[test]
    fn depth_preview_single_depth_and_all_miss() {
        let mut f = Frame::empty(2, 1);
        assert_eq!(depth_preview(&f), vec![0, 0]);
        f.t[1] = 3.0;
        f.ids[1] = 0;
        assert_eq!(depth_preview(&f), vec![0, 65535]);
    }

    #[test]
    fn png_reader_reads_8_bit() {
        let mut buf = Vec::new();
        image::ImageBuffer::<image::Rgb<u8>, Vec<u8>>::from_raw(2, 1, vec![1, 2, 3, 250, 251, 252])
            .unwrap()
            .write_with_encoder(image::codecs::png::PngEncoder::new(&mut buf))
            .unwrap();
        let p = decode_png(&buf).unwrap();
        assert_eq!((p.channels, p.bit_depth, p.max_value()), (3, 8, 255));
        assert_eq!(p.data, vec![1, 2, 3, 250, 251, 252]);
    }

    #[test]
    fn write_frame_writes_every_standard_file() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("sub/dir");
        let f = sample_frame();
        let meta = serde_json::json!({"camera": "main", "width": 4});
        let paths = write_frame(&out, &f, &meta).unwrap();
        assert_eq!(paths.len(), STANDARD_FILES.len());
        let mut want: Vec<String> = STANDARD_FILES.iter().map(|s| s.to_string()).collect();
        want.sort();
        assert_eq!(file_names(&out), want);
        let t = read_npy(&out.join(T_NPY)).unwrap();
        assert_eq!(t.data, NpyData::F32(f.t.clone()));
        let json: serde_json::Value =
            serde_json::from_slice(&fs::read(out.join(RENDER_JSON)).unwrap()).unwrap();
        assert_eq!(json, meta);
        assert!(read_exr(&out.join(DEPTH_EXR)).is_ok());
        assert!(read_png(&out.join(IDS_PNG)).is_ok());
    }

    #[test]
    fn write_frame_rejects_bad_frames() {
        let dir = tempfile::tempdir().unwrap();
        let mut f = sample_frame();
        f.t.pop();
        assert!(matches!(
            write_frame(dir.path(), &f, &serde_json::json!({})),
            Err(Error::InvalidArgument(_))
        ));
        let empty = Frame::empty(0, 5);
        assert!(write_frame(dir.path(), &empty, &serde_json::json!({})).is_err());
        assert!(file_names(dir.path()).is_empty());
    }

    #[test]
    fn reader_errors_name_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("broken.npy");
        fs::write(&p, b"garbage").unwrap();
        let e = read_npy(&p).unwrap_err();
        assert!(matches!(e, Error::InvalidFile { .. }));
        assert!(e.to_string().contains("broken.npy"), "{e}");
        let missing = dir.path().join("missing.exr");
        let e = read_exr(&missing).unwrap_err();
        assert!(matches!(e, Error::Io { .. }));
        assert!(e.to_string().contains("missing.exr"), "{e}");
        let p = dir.path().join("broken.png");
        fs::write(&p, b"garbage").unwrap();
        assert!(read_png(&p).unwrap_err().to_string().contains("broken.png"));
    }

    #[test]
    fn write_atomic_replaces_and_keeps_on_error() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic(&p, |w| w.write_all(b"one")).unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"one");
        write_atomic(&p, |w| w.write_all(b"two")).unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        let e = write_atomic(&p, |w| {
            w.write_all(b"partial")?;
            Err(std::io::Error::other("disk on fire"))
        })
        .unwrap_err();
        assert!(e.to_string().contains("disk on fire") && e.to_string().contains("a.txt"));
        assert_eq!(fs::read(&p).unwrap(), b"two");
        assert_eq!(file_names(dir.path()), vec!["a.txt"]);
    }

    /// Writes a first version of three files and returns their content.
    fn first_version(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
        let files: Vec<(PathBuf, Vec<u8>)> = ["a.bin", "b.bin", "c.bin"]
            .iter()
            .map(|n| (dir.join(n), format!("old {n}").into_bytes()))
            .collect();
        let mut set = AtomicSet::new();
        for (p, b) in &files {
            set.add_bytes(p, b).unwrap();
        }
        set.commit().unwrap();
        files
    }

    fn assert_intact(dir: &Path, files: &[(PathBuf, Vec<u8>)], extra: &[&str]) {
        for (p, b) in files {
            assert_eq!(&fs::read(p).unwrap(), b, "{} changed", p.display());
        }
        let mut want: Vec<String> = files
            .iter()
            .map(|(p, _)| p.file_name().unwrap().to_string_lossy().into_owned())
            .chain(extra.iter().map(|s| s.to_string()))
            .collect();
        want.sort();
        assert_eq!(file_names(dir), want, "temporary files left behind");
    }

    #[test]
    fn failing_writer_leaves_earlier_files_intact() {
        let dir = tempfile::tempdir().unwrap();
        let files = first_version(dir.path());
        let mut set = AtomicSet::new();
        set.add_bytes(&files[0].0, b"new a").unwrap();
        set.add_bytes(&files[1].0, b"new b").unwrap();
        let e = set
            .add(&files[2].0, |w: &mut dyn Write| {
                w.write_all(b"half of c")?;
                Err::<(), _>(std::io::Error::other("encoder failed"))
            })
            .unwrap_err();
        assert!(e.to_string().contains("c.bin"), "{e}");
        drop(set);
        assert_intact(dir.path(), &files, &[]);
    }

    #[test]
    fn directory_in_the_way_leaves_earlier_files_intact() {
        let dir = tempfile::tempdir().unwrap();
        let files = first_version(dir.path());
        let blocker = dir.path().join("d.bin");
        fs::create_dir(&blocker).unwrap();
        let mut set = AtomicSet::new();
        set.add_bytes(&files[0].0, b"new a").unwrap();
        set.add_bytes(&files[1].0, b"new b").unwrap();
        let e = set.add_bytes(&blocker, b"new d").unwrap_err();
        assert!(matches!(e, Error::Output { .. }), "{e}");
        drop(set);
        assert_intact(dir.path(), &files, &["d.bin"]);

        // The directory appears only after the file was added: caught at commit, before any
        // rename.
        let late = dir.path().join("e.bin");
        let mut set = AtomicSet::new();
        set.add_bytes(&files[0].0, b"new a").unwrap();
        set.add_bytes(&late, b"new e").unwrap();
        fs::create_dir(&late).unwrap();
        assert!(set.commit().is_err());
        assert_intact(dir.path(), &files, &["d.bin", "e.bin"]);
    }

    #[test]
    fn failed_rename_midway_restores_replaced_files() {
        let dir = tempfile::tempdir().unwrap();
        let files = first_version(dir.path());
        let new_file = dir.path().join("new.bin");
        let mut set = AtomicSet::new();
        set.add_bytes(&files[0].0, b"new a").unwrap();
        set.add_bytes(&new_file, b"brand new").unwrap();
        set.add_bytes(&files[1].0, b"new b").unwrap();
        set.add_bytes(&files[2].0, b"new c").unwrap();
        set.fail_rename_at = Some(3);
        let e = set.commit().unwrap_err();
        assert!(e.to_string().contains("c.bin"), "{e}");
        assert!(
            e.to_string().contains("no file of the set was replaced"),
            "{e}"
        );
        // a and b were renamed and restored; new.bin was created and removed again.
        assert_intact(dir.path(), &files, &[]);
    }

    #[test]
    fn write_frame_failure_keeps_previous_frame() {
        let dir = tempfile::tempdir().unwrap();
        let f = sample_frame();
        let meta = serde_json::json!({"run": 1});
        write_frame(dir.path(), &f, &meta).unwrap();
        let before: Vec<(PathBuf, Vec<u8>)> = STANDARD_FILES
            .iter()
            .map(|n| (dir.path().join(n), fs::read(dir.path().join(n)).unwrap()))
            .collect();
        // Block the last file of the set with a directory.
        fs::remove_file(dir.path().join(RENDER_JSON)).unwrap();
        fs::create_dir(dir.path().join(RENDER_JSON)).unwrap();
        let mut g = sample_frame();
        g.t[0] = 42.0;
        let e = write_frame(dir.path(), &g, &serde_json::json!({"run": 2})).unwrap_err();
        assert!(e.to_string().contains("render.json"), "{e}");
        for (p, b) in &before[..before.len() - 1] {
            assert_eq!(&fs::read(p).unwrap(), b, "{} changed", p.display());
        }
        let mut want: Vec<String> = STANDARD_FILES.iter().map(|s| s.to_string()).collect();
        want.sort();
        assert_eq!(file_names(dir.path()), want);
    }

    #[test]
    fn same_target_twice_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let mut set = AtomicSet::new();
        set.add_bytes(dir.path().join("x"), b"1").unwrap();
        assert!(set.add_bytes(dir.path().join("x"), b"2").is_err());
    }

    #[cfg(unix)]
    #[test]
    fn written_files_are_not_private() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let p = write_atomic(dir.path().join("p"), |w| w.write_all(b"x")).unwrap();
        let mode = fs::metadata(p).unwrap().permissions().mode() & 0o777;
        let plain = dir.path().join("plain");
        fs::File::create(&plain).unwrap();
        let want = fs::metadata(plain).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, want, "mode {mode:o}, File::create gives {want:o}");
    }
}
