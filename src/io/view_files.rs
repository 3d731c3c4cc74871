//! The files of a many-view render folder (`tuvcast render --cameras`): each NPY array once,
//! stacked over the views (`(N, H, W)`, `(N, H, W, 2)` for `uv`), and the EXR and PNG images
//! once per view, named `view_000_depth.exr`, `view_001_depth.exr`, ... (the single-view file
//! name after `view_` and the view's index, three digits or more). The arrays and images are
//! the single-view writers' ([`frame_npy`], [`write_frame_file`], [`write_source_id_file`]):
//! a stacked array is the views' single-view arrays one after the other, with the stacked
//! shape. Written as one all-or-nothing set, like a single view's files.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::atomic::AtomicSet;
use super::files::*;
use super::frame_files::{check_frame, frame_npy, write_frame_file};
use super::render_files::known;
use super::source_id_files::{check_ids, source_ids_npy, write_source_id_file};
use crate::error::{Error, Result};
use crate::frame_stack::FrameStack;
use crate::ids::SourceIds;

type Job<'a> = Box<dyn FnOnce(&mut dyn Write) -> Result<()> + Send + 'a>;

/// Whether file `name` is written once per view (the EXR and PNG images) rather than once,
/// stacked (the NPY arrays, `render.json`).
pub fn is_per_view(name: &str) -> bool {
    name.ends_with(".exr") || name.ends_with(".png")
}

/// The file name of view `k`'s copy of the per-view file `name`: `view_000_depth.exr`.
pub fn view_file_name(k: u32, name: &str) -> String {
    format!("view_{k:03}_{name}")
}

/// Writes the render files `names` (each one of [`RENDER_FILES`]) of `stack` into `dir`
/// (created if needed) as one [`AtomicSet`]: the NPY arrays stacked, the images per view (see
/// the module's docs), `render.json` once. `ids` are the sources of `stack.all.ids`
/// ([`SourceIds::of`]), needed only where a [`SOURCE_ID_FILES`] file is named. Returns the
/// paths written: per name in the order of `names`, the views in order.
pub fn write_view_files(
    dir: &Path,
    stack: &FrameStack,
    ids: Option<&SourceIds>,
    names: &[&str],
    meta: &serde_json::Value,
) -> Result<Vec<PathBuf>> {
    check_frame(&stack.all)?;
    if let Some(ids) = ids {
        check_ids(stack.all.width, stack.all.height, ids)?;
    }
    let frames = stack.frames();
    let view_ids: Vec<SourceIds> = match ids {
        Some(ids) => (0..stack.views).map(|k| view_of(ids, stack, k)).collect(),
        None => Vec::new(),
    };
    let mut jobs: Vec<(PathBuf, Job<'_>)> = Vec::new();
    for &name in names {
        let name = known(name)?;
        let needs_ids = SOURCE_ID_FILES.contains(&name);
        if needs_ids && ids.is_none() {
            return Err(Error::InvalidArgument(format!(
                "{name} is drawn from the scene's source ids, which were not given"
            )));
        }
        if !is_per_view(name) {
            jobs.push((dir.join(name), stacked(name, stack, ids, meta)));
            continue;
        }
        for (k, frame) in frames.iter().enumerate() {
            let path = dir.join(view_file_name(k as u32, name));
            let job: Job<'_> = match view_ids.get(k).filter(|_| needs_ids) {
                Some(v) => {
                    Box::new(move |w| write_source_id_file(w, name, frame.width, frame.height, v))
                }
                None => Box::new(move |w| write_frame_file(w, name, frame, meta)),
            };
            jobs.push((path, job));
        }
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| Error::output(dir, format!("cannot create folder: {e}")))?;
    let mut set = AtomicSet::new();
    set.add_parallel(jobs)?;
    set.commit()
}

/// The writer of the stacked file `name` (an NPY array, or `render.json`).
fn stacked<'a>(
    name: &'static str,
    stack: &'a FrameStack,
    ids: Option<&'a SourceIds>,
    meta: &'a serde_json::Value,
) -> Job<'a> {
    Box::new(move |w| {
        let all = &stack.all;
        let array = frame_npy(name, all)
            .or_else(|| ids.and_then(|i| source_ids_npy(name, all.width, all.height, i)));
        let Some(mut array) = array else {
            return write_frame_file(w, name, all, meta);
        };
        // (N·H, W, ...) → (N, H, W, ...): the same elements in the same order.
        array
            .shape
            .splice(0..1, [stack.views as usize, stack.height as usize]);
        let bytes = array.encode()?;
        w.write_all(&bytes)
            .map_err(|e| Error::InvalidArgument(format!("cannot write: {e}")))
    })
}

/// View `k`'s part of the stacked source ids.
fn view_of(ids: &SourceIds, stack: &FrameStack, k: u32) -> SourceIds {
    let n = stack.view_pixels();
    let r = k as usize * n..(k as usize + 1) * n;
    SourceIds {
        instance: ids.instance[r.clone()].to_vec(),
        mesh: ids.mesh[r.clone()].to_vec(),
        primitive: ids.primitive[r.clone()].to_vec(),
        primitive_triangle: ids.primitive_triangle[r].to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::Frame;
    use crate::io::encode_npy;

    fn frame(seed: u32) -> Frame {
        let (w, h) = (3u32, 2u32);
        let n = (w * h) as usize;
        Frame {
            width: w,
            height: h,
            t: (0..n).map(|i| (i as u32 + seed) as f32).collect(),
            z: (0..n).map(|i| (i as u32 * seed) as f32).collect(),
            uv: (0..n).map(|i| [i as f32 * 0.1, seed as f32]).collect(),
            ids: (0..n)
                .map(|i| if i == 2 { u32::MAX } else { i as u32 + seed })
                .collect(),
        }
    }

    #[test]
    fn stacked_arrays_are_the_views_single_arrays_and_images_go_per_view() {
        let frames = [frame(1), frame(7)];
        let stack = FrameStack::of(&frames).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let names = [T_NPY, UV_NPY, MASK_NPY, DEPTH_PNG, RENDER_JSON];
        let meta = serde_json::json!({"views": 2});
        let paths = write_view_files(dir.path(), &stack, None, &names, &meta).unwrap();
        assert_eq!(paths.len(), 6);
        // The views' single arrays one after the other, under the stacked shape.
        let read = |name: &str| std::fs::read(dir.path().join(name)).unwrap();
        let t: Vec<f32> = frames.iter().flat_map(|f| f.t.clone()).collect();
        assert_eq!(read(T_NPY), encode_npy(&[2, 2, 3], &t).unwrap());
        let uv: Vec<f32> = (frames.iter())
            .flat_map(|f| bytemuck::cast_slice::<[f32; 2], f32>(&f.uv).to_vec())
            .collect();
        assert_eq!(read(UV_NPY), encode_npy(&[2, 2, 3, 2], &uv).unwrap());
        let mask: Vec<u8> = frames.iter().flat_map(|f| f.mask()).collect();
        assert_eq!(read(MASK_NPY), encode_npy(&[2, 2, 3], &mask).unwrap());
        for (k, f) in frames.iter().enumerate() {
            let png = dir.path().join(view_file_name(k as u32, DEPTH_PNG));
            let mut want = Vec::new();
            write_frame_file(&mut want, DEPTH_PNG, f, &meta).unwrap();
            assert_eq!(std::fs::read(png).unwrap(), want);
        }
        let bad = write_view_files(dir.path(), &stack, None, &[INSTANCE_PNG], &meta);
        assert!(bad.is_err());
    }
}
