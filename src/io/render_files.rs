//! Writing a chosen set of a render folder's files at once: each file's encoder runs in
//! parallel onto its own temporary file ([`AtomicSet::add_parallel`]), the NPY arrays straight
//! from the frame's (or the source ids') memory, and the set is renamed into place all or
//! nothing. Why parallel: at 2048×1536 the sixteen files took longer to encode one after the
//! other than the kernel took to cast (issue 13); they are independent, so the encoders (PNG
//! deflate, EXR zip) overlap.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::atomic::AtomicSet;
use super::files::*;
use super::frame_files::{check_frame, write_frame_file};
use super::source_id_files::{check_ids, write_source_id_file};
use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::ids::SourceIds;

/// One file's writer: fills its temporary file.
type Job<'a> = Box<dyn FnOnce(&mut dyn Write) -> Result<()> + Send + 'a>;

/// The writer of file `name`: straight onto its temporary file ([`write_frame_file`],
/// [`write_source_id_file`]), so the NPY arrays go out from the slices they live in and the
/// previews row by row.
fn job<'a>(
    name: &'static str,
    frame: &'a Frame,
    ids: Option<&'a SourceIds>,
    meta: &'a serde_json::Value,
) -> Result<Job<'a>> {
    if !SOURCE_ID_FILES.contains(&name) {
        return Ok(Box::new(move |w| write_frame_file(w, name, frame, meta)));
    }
    let ids = ids.ok_or_else(|| {
        Error::InvalidArgument(format!(
            "{name} is drawn from the scene's source ids, which were not given"
        ))
    })?;
    let (width, height) = (frame.width, frame.height);
    Ok(Box::new(move |w| {
        write_source_id_file(w, name, width, height, ids)
    }))
}

/// The render file called `name` (its constant, for the `'static` name a [`Job`] keeps), or
/// the error of a name that is none.
pub(super) fn known(name: &str) -> Result<&'static str> {
    RENDER_FILES
        .into_iter()
        .find(|&f| f == name)
        .ok_or_else(|| {
            Error::InvalidArgument(format!(
                "{name:?} is not a render output file (one of {})",
                RENDER_FILES.join(", ")
            ))
        })
}

/// Writes the render files `names` (each one of [`RENDER_FILES`]) into `dir` (created if
/// needed) as one [`AtomicSet`]: all of them, or none. `ids` are the sources of `frame.ids`
/// ([`SourceIds::of`]), needed only where a [`SOURCE_ID_FILES`] file is named. Returns the
/// paths written, in the order of `names`; the files' bytes depend only on the inputs, not on
/// how the parallel encoders were scheduled.
pub fn write_render_files(
    dir: &Path,
    frame: &Frame,
    ids: Option<&SourceIds>,
    names: &[&str],
    meta: &serde_json::Value,
) -> Result<Vec<PathBuf>> {
    check_frame(frame)?;
    if let Some(ids) = ids {
        check_ids(frame.width, frame.height, ids)?;
    }
    // Every name and the ids it needs are checked before the disk is touched.
    let jobs = names
        .iter()
        .map(|&n| {
            let name = known(n)?;
            Ok((dir.join(name), job(name, frame, ids, meta)?))
        })
        .collect::<Result<Vec<_>>>()?;
    std::fs::create_dir_all(dir)
        .map_err(|e| Error::output(dir, format!("cannot create folder: {e}")))?;
    let mut set = AtomicSet::new();
    set.add_parallel(jobs)?;
    set.commit()
}

/// Writes every one of the [`RENDER_FILES`] into `dir` (created if needed), all or none: the
/// [`STANDARD_FILES`] of `frame` and the [`SOURCE_ID_FILES`] of `ids` (the sources of
/// `frame.ids`, [`SourceIds::of`]). Returns their paths, in the order of [`RENDER_FILES`].
pub fn write_render(
    dir: &Path,
    frame: &Frame,
    ids: &SourceIds,
    meta: &serde_json::Value,
) -> Result<Vec<PathBuf>> {
    write_render_files(dir, frame, Some(ids), &RENDER_FILES, meta)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::MISS_ID;
    use crate::io::atomic::file_names;
    use crate::io::{encode_frame_file, encode_source_id_file};

    /// A 5×3 frame with hits, misses, and source ids per pixel.
    fn sample() -> (Frame, SourceIds) {
        let mut f = Frame::empty(5, 3);
        let mut ids = SourceIds {
            instance: vec![MISS_ID; 15],
            mesh: vec![MISS_ID; 15],
            primitive: vec![MISS_ID; 15],
            primitive_triangle: vec![MISS_ID; 15],
        };
        for i in (0..15).filter(|i| i % 4 != 1) {
            f.t[i] = 1.0 + i as f32 / 7.0;
            f.z[i] = 0.9 + i as f32 / 9.0;
            f.uv[i] = [i as f32 / 31.0, 0.5 - i as f32 / 40.0];
            f.ids[i] = i as u32 * 3;
            ids.instance[i] = i as u32 % 3;
            ids.mesh[i] = 7;
            ids.primitive[i] = i as u32 % 2;
            ids.primitive_triangle[i] = i as u32;
        }
        (f, ids)
    }

    fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
        file_names(dir)
            .into_iter()
            .map(|n| {
                let b = std::fs::read(dir.join(&n)).unwrap();
                (n, b)
            })
            .collect()
    }

    /// The parallel writer's files are the bytes of each file's own encoder, the same in
    /// every run (here ten runs, so that the encoders finish in varying orders).
    #[test]
    fn parallel_files_are_each_encoders_bytes_in_every_run() {
        let (f, ids) = sample();
        let meta = serde_json::json!({"k": 1});
        let first = tempfile::tempdir().unwrap();
        write_render(first.path(), &f, &ids, &meta).unwrap();
        let want = contents(first.path());
        assert_eq!(want.len(), RENDER_FILES.len());
        for (name, bytes) in &want {
            let alone = if SOURCE_ID_FILES.contains(&name.as_str()) {
                encode_source_id_file(name, 5, 3, &ids).unwrap()
            } else {
                encode_frame_file(name, &f, &meta).unwrap()
            };
            assert_eq!(&alone, bytes, "{name}");
        }
        for _ in 0..10 {
            let again = tempfile::tempdir().unwrap();
            write_render(again.path(), &f, &ids, &meta).unwrap();
            assert_eq!(contents(again.path()), want);
        }
    }

    #[test]
    fn a_subset_writes_only_its_files_and_needs_ids_only_for_theirs() {
        let (f, ids) = sample();
        let dir = tempfile::tempdir().unwrap();
        let meta = serde_json::json!({});
        let paths = write_render_files(dir.path(), &f, None, &[Z_NPY, T_NPY], &meta).unwrap();
        assert_eq!(paths, [dir.path().join(Z_NPY), dir.path().join(T_NPY)]);
        assert_eq!(file_names(dir.path()), [T_NPY, Z_NPY]);
        let e = write_render_files(dir.path(), &f, None, &[T_NPY, MESH_IDS_NPY], &meta)
            .unwrap_err()
            .to_string();
        assert!(e.contains("source ids"), "{e}");
        let e = write_render_files(dir.path(), &f, Some(&ids), &["x.npy"], &meta)
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a render output file"), "{e}");
        assert_eq!(
            file_names(dir.path()),
            [T_NPY, Z_NPY],
            "nothing else written"
        );
    }
}
