//! The render folder's files that need the scene as well as the frame: each pixel's glTF
//! source ([`SourceIds`]: instance, mesh, primitive, triangle within the primitive) as NPY
//! arrays, and the instance-segmentation preview ([`super::render_files`] writes them with
//! the frame's standard files as one all-or-nothing set).

use std::io::Write;

use super::files::*;
use super::frame_files::check_lengths;
use super::npy::{write_npy, NpyArray, NpyData};
use super::png::write_png16;
use super::preview::{id_sample, preview_rows};
use crate::error::{Error, Result};
use crate::ids::SourceIds;

/// Each source-id array with the name of its `.npy` file: the one place that says which id
/// goes into which file (a render folder's, and after the output's stem, `tuvcast rays`').
pub fn source_id_columns(ids: &SourceIds) -> [(&'static str, &[u32]); 4] {
    [
        (INSTANCE_IDS_NPY, &ids.instance),
        (MESH_IDS_NPY, &ids.mesh),
        (PRIMITIVE_IDS_NPY, &ids.primitive),
        (PRIMITIVE_TRIANGLE_IDS_NPY, &ids.primitive_triangle),
    ]
}

/// The `uint32 (H, W)` array a source-id `.npy` file holds (as [`crate::io::read_npy`] gives it
/// back); `None` for the other files.
pub fn source_ids_npy(name: &str, width: u32, height: u32, ids: &SourceIds) -> Option<NpyArray> {
    let (_, data) = source_id_columns(ids)
        .into_iter()
        .find(|(n, _)| *n == name)?;
    Some(NpyArray {
        shape: vec![height as usize, width as usize],
        data: NpyData::U32(data.to_vec()),
    })
}

pub(super) fn check_ids(width: u32, height: u32, ids: &SourceIds) -> Result<()> {
    let lens = source_id_columns(ids).map(|(name, a)| (name, a.len()));
    check_lengths("source-id", width, height, &lens)
}

/// Encodes one of the [`SOURCE_ID_FILES`] of a `width`×`height` image:
/// [`write_source_id_file`] into memory.
pub fn encode_source_id_file(
    name: &str,
    width: u32,
    height: u32,
    ids: &SourceIds,
) -> Result<Vec<u8>> {
    let mut buf = Vec::new();
    write_source_id_file(&mut buf, name, width, height, ids)?;
    Ok(buf)
}

/// Writes one of the [`SOURCE_ID_FILES`] of a `width`×`height` image to `w`: the NPY arrays
/// from the ids' slices as they lie, `instance.png` row by row.
pub fn write_source_id_file(
    w: &mut dyn Write,
    name: &str,
    width: u32,
    height: u32,
    ids: &SourceIds,
) -> Result<()> {
    check_ids(width, height, ids)?;
    if name == INSTANCE_PNG {
        let rows = preview_rows(width as usize, |i| id_sample(ids.instance[i]));
        return write_png16(w, width, height, 3, rows);
    }
    match source_id_columns(ids).into_iter().find(|(n, _)| *n == name) {
        Some((_, data)) => write_npy(w, &[height as usize, width as usize], data),
        None => Err(Error::InvalidArgument(format!(
            "{name:?} is not a source-id file (one of {})",
            SOURCE_ID_FILES.join(", ")
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::{Frame, MISS_ID};
    use crate::io::atomic::file_names;
    use crate::io::preview::id_colour;
    use crate::io::render_files::write_render;
    use crate::io::{read_npy, read_png};

    /// A 3×2 image: ids chosen per pixel, two misses.
    fn sample() -> (Frame, SourceIds) {
        let mut f = Frame::empty(3, 2);
        let m = MISS_ID;
        f.ids = vec![0, 1, m, 5, 5, m];
        for i in [0, 1, 3, 4] {
            f.t[i] = 1.0;
            f.z[i] = 1.0;
        }
        let ids = SourceIds {
            instance: vec![0, 0, m, 2, 2, m],
            mesh: vec![4, 4, m, 1, 1, m],
            primitive: vec![0, 1, m, 0, 0, m],
            primitive_triangle: vec![0, 0, m, 3, 3, m],
        };
        (f, ids)
    }

    #[test]
    fn write_render_writes_every_render_file_with_the_ids() {
        let dir = tempfile::tempdir().unwrap();
        let (f, ids) = sample();
        let paths = write_render(dir.path(), &f, &ids, &serde_json::json!({})).unwrap();
        assert_eq!(paths.len(), RENDER_FILES.len());
        let mut want: Vec<String> = RENDER_FILES.iter().map(|s| s.to_string()).collect();
        want.sort();
        assert_eq!(file_names(dir.path()), want);
        for (name, data) in [
            (INSTANCE_IDS_NPY, &ids.instance),
            (MESH_IDS_NPY, &ids.mesh),
            (PRIMITIVE_IDS_NPY, &ids.primitive),
            (PRIMITIVE_TRIANGLE_IDS_NPY, &ids.primitive_triangle),
        ] {
            let a = read_npy(&dir.path().join(name)).unwrap();
            assert_eq!(a.shape, vec![2, 3], "{name}");
            assert_eq!(a.data, NpyData::U32(data.clone()), "{name}");
        }
        let png = read_png(&dir.path().join(INSTANCE_PNG)).unwrap();
        assert_eq!((png.width, png.height, png.channels), (3, 2, 3));
        assert_eq!(&png.data[0..3], &id_colour(0));
        assert_eq!(&png.data[6..9], &[0, 0, 0]); // a miss
        assert_eq!(&png.data[9..12], &id_colour(2));
    }

    #[test]
    fn ids_of_the_wrong_size_write_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let (f, mut ids) = sample();
        ids.mesh.pop();
        let e = write_render(dir.path(), &f, &ids, &serde_json::json!({})).unwrap_err();
        assert!(e.to_string().contains("mesh_ids.npy 5"), "{e}");
        assert!(file_names(dir.path()).is_empty());
        let e = encode_source_id_file("t.npy", 3, 2, &sample().1).unwrap_err();
        assert!(e.to_string().contains("not a source-id file"), "{e}");
    }
}
