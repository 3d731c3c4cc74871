//! A [`Frame`] as the standard files of a render folder: what each file holds, encoding them, and
//! writing them all at once.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::exr::encode_exr;
use super::files::*;
use super::npy::{read_npy, write_npy, NpyArray, NpyData};
use super::png::write_png16;
use super::preview::{bary_sample, id_sample, preview_rows, DepthRange};
use super::render_files::write_render_files;
use crate::error::{Error, Result};
use crate::frame::{Frame, MISS_ID};

/// The array a standard `.npy` file of `frame` holds, as [`read_npy`] gives it back; `None` for
/// the other files. The one place that says which frame data goes into which NPY file.
pub fn frame_npy(name: &str, frame: &Frame) -> Option<NpyArray> {
    let hw = vec![frame.height as usize, frame.width as usize];
    let (shape, data) = match name {
        T_NPY => (hw, NpyData::F32(frame.t.clone())),
        Z_NPY => (hw, NpyData::F32(frame.z.clone())),
        UV_NPY => (
            vec![hw[0], hw[1], 2],
            NpyData::F32(bytemuck::cast_slice::<[f32; 2], f32>(&frame.uv).to_vec()),
        ),
        IDS_NPY => (hw, NpyData::U32(frame.ids.clone())),
        MASK_NPY => (hw, NpyData::U8(frame.mask())),
        _ => return None,
    };
    Some(NpyArray { shape, data })
}

/// Per element, whether it marks a hit, by the conventions of the render's arrays: `float32`
/// finite (`t`, `z`), `uint32` not [`MISS_ID`] (ids), `uint8` not `0` (mask).
pub fn hit_flags(data: &NpyData) -> Vec<bool> {
    match data {
        NpyData::F32(v) => v.iter().map(|t| t.is_finite()).collect(),
        NpyData::U32(v) => v.iter().map(|&i| i != MISS_ID).collect(),
        NpyData::U8(v) => v.iter().map(|&m| m != 0).collect(),
    }
}

/// The integer that marks a miss in a render array of this element type: [`MISS_ID`] in
/// `uint32` arrays (ids), `0` in `uint8` arrays (mask); `None` for floats (misses are `+inf`).
pub fn integer_miss(data: &NpyData) -> Option<u32> {
    match data {
        NpyData::F32(_) => None,
        NpyData::U32(_) => Some(MISS_ID),
        NpyData::U8(_) => Some(0),
    }
}

/// Per-pixel hit flags of a render folder: from `ids.npy`, else `mask.npy`, else `t.npy` (the
/// first that is a 2-D array of its file's element type); `None` if none is.
pub fn read_hits(dir: &Path) -> Option<Vec<bool>> {
    [(IDS_NPY, "uint32"), (MASK_NPY, "uint8"), (T_NPY, "float32")]
        .iter()
        .find_map(|&(name, dtype)| {
            let a = read_npy(&dir.join(name)).ok()?;
            (a.shape.len() == 2 && a.data.dtype_name() == dtype).then(|| hit_flags(&a.data))
        })
}

pub(super) fn check_frame(frame: &Frame) -> Result<()> {
    let n = frame.pixel_count();
    if n == 0 {
        return Err(Error::InvalidArgument(format!(
            "cannot write a {}×{} frame: it has no pixels",
            frame.width, frame.height
        )));
    }
    let lens = [
        ("t", frame.t.len()),
        ("z", frame.z.len()),
        ("uv", frame.uv.len()),
        ("ids", frame.ids.len()),
    ];
    check_lengths("frame", frame.width, frame.height, &lens)
}

/// That every one of `what`'s per-pixel arrays (`(name, length)`) has one element per pixel of
/// a `width`×`height` image; else an error naming each array's length.
pub(super) fn check_lengths(
    what: &str,
    width: u32,
    height: u32,
    lens: &[(&str, usize)],
) -> Result<()> {
    let n = width as usize * height as usize;
    if lens.iter().all(|&(_, l)| l == n) {
        return Ok(());
    }
    let each: Vec<String> = lens.iter().map(|(name, l)| format!("{name} {l}")).collect();
    Err(Error::InvalidArgument(format!(
        "{what} arrays do not match its {width}×{height} size ({n} pixels): {}",
        each.join(", ")
    )))
}

/// Encodes one of the [`STANDARD_FILES`] of `frame` (`meta` is used by `render.json` only):
/// [`write_frame_file`] into memory.
pub fn encode_frame_file(name: &str, frame: &Frame, meta: &serde_json::Value) -> Result<Vec<u8>> {
    let mut buf = Vec::new();
    write_frame_file(&mut buf, name, frame, meta)?;
    Ok(buf)
}

/// Writes one of the [`STANDARD_FILES`] of `frame` to `w` (`meta` is used by `render.json`
/// only). The NPY arrays go out from the frame's slices as they lie (no copy), the PNG
/// previews row by row as they are drawn; only the EXR files are encoded into memory first
/// (their offset table precedes the pixels). An error says only why (the caller names the file).
pub fn write_frame_file(
    w: &mut dyn Write,
    name: &str,
    frame: &Frame,
    meta: &serde_json::Value,
) -> Result<()> {
    check_frame(frame)?;
    let (width, height) = (frame.width, frame.height);
    let hw = [height as usize, width as usize];
    let cols = width as usize;
    match name {
        T_NPY => write_npy(w, &hw, &frame.t),
        Z_NPY => write_npy(w, &hw, &frame.z),
        UV_NPY => write_npy(
            w,
            &[hw[0], hw[1], 2],
            bytemuck::cast_slice::<_, f32>(&frame.uv),
        ),
        IDS_NPY => write_npy(w, &hw, &frame.ids),
        MASK_NPY => write_npy(w, &hw, &frame.mask()),
        DEPTH_EXR => write_bytes(
            w,
            &encode_exr(width, height, &[("T", &frame.t), ("Z", &frame.z)])?,
        ),
        BARY_EXR => {
            let u: Vec<f32> = frame.uv.iter().map(|p| p[0]).collect();
            let v: Vec<f32> = frame.uv.iter().map(|p| p[1]).collect();
            write_bytes(w, &encode_exr(width, height, &[("U", &u), ("V", &v)])?)
        }
        DEPTH_PNG => {
            let r = DepthRange::of(frame);
            let rows = preview_rows(cols, |i| r.sample(frame, i));
            write_png16(w, width, height, 1, rows)
        }
        BARY_PNG => write_png16(
            w,
            width,
            height,
            3,
            preview_rows(cols, |i| bary_sample(frame, i)),
        ),
        IDS_PNG => write_png16(
            w,
            width,
            height,
            3,
            preview_rows(cols, |i| id_sample(frame.ids[i])),
        ),
        RENDER_JSON => {
            let mut s = serde_json::to_vec_pretty(meta)
                .map_err(|e| Error::InvalidArgument(format!("cannot encode render.json: {e}")))?;
            s.push(b'\n');
            write_bytes(w, &s)
        }
        other => Err(Error::InvalidArgument(format!(
            "{other:?} is not a standard output file (one of {})",
            STANDARD_FILES.join(", ")
        ))),
    }
}

/// Writes encoded bytes; an error says only why (the caller names the file).
fn write_bytes(w: &mut dyn Write, bytes: &[u8]) -> Result<()> {
    w.write_all(bytes)
        .map_err(|e| Error::InvalidArgument(format!("cannot write: {e}")))
}

/// Writes the chosen [`STANDARD_FILES`] of `frame` into `dir` (created if needed) as one
/// [`AtomicSet`](super::AtomicSet): all of them, or none, encoded in parallel
/// ([`write_render_files`]). Returns the paths written, in the order of `names`.
pub fn write_frame_files(
    dir: &Path,
    frame: &Frame,
    names: &[&str],
    meta: &serde_json::Value,
) -> Result<Vec<PathBuf>> {
    if let Some(other) = names.iter().find(|n| !STANDARD_FILES.contains(n)) {
        return Err(Error::InvalidArgument(format!(
            "{other:?} is not a standard output file (one of {})",
            STANDARD_FILES.join(", ")
        )));
    }
    write_render_files(dir, frame, None, names, meta)
}

/// Writes every one of the [`STANDARD_FILES`] of `frame` into `dir` (created if needed), all or
/// none, and returns their paths. See [`crate::io`] for the files' content.
pub fn write_frame(dir: &Path, frame: &Frame, meta: &serde_json::Value) -> Result<Vec<PathBuf>> {
    write_frame_files(dir, frame, &STANDARD_FILES, meta)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::atomic::file_names;
    use crate::io::preview::{
        bary_preview, depth_preview, id_colour, ids_preview, DEPTH_PREVIEW_FAR,
    };
    use crate::io::{decode_exr, decode_npy, decode_png, read_exr, read_npy, read_png, NpyData};
    use std::fs;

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
}
