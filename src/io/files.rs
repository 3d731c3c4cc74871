//! The names of the files a render folder holds and what each one means to a reader: the one
//! place that knows the set (the writer, the diff and the tests all take it from here).

use std::path::Path;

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
/// `instance_ids.npy`: u32 (H, W) instance ids.
pub const INSTANCE_IDS_NPY: &str = "instance_ids.npy";
/// `mesh_ids.npy`: u32 (H, W) glTF mesh indices.
pub const MESH_IDS_NPY: &str = "mesh_ids.npy";
/// `primitive_ids.npy`: u32 (H, W) primitive indices within the glTF mesh.
pub const PRIMITIVE_IDS_NPY: &str = "primitive_ids.npy";
/// `primitive_triangle_ids.npy`: u32 (H, W) triangle indices within the primitive.
pub const PRIMITIVE_TRIANGLE_IDS_NPY: &str = "primitive_triangle_ids.npy";
/// `instance.png`: Rgb16 instance segmentation (hashed instance-id colours).
pub const INSTANCE_PNG: &str = "instance.png";

/// The image files of a render folder (data and previews), in the order they are written:
/// every standard file but the metadata.
pub const IMAGE_FILES: [&str; 10] = [
    T_NPY, Z_NPY, UV_NPY, IDS_NPY, MASK_NPY, DEPTH_EXR, BARY_EXR, DEPTH_PNG, BARY_PNG, IDS_PNG,
];

/// Every file [`crate::io::write_frame`] writes, in the order it writes them: the images, then
/// the metadata.
pub const STANDARD_FILES: [&str; 11] = concat(IMAGE_FILES, [RENDER_JSON]);

/// `a` then `b`, in a constant (`C` must be `A + B`, checked when the constant is built).
const fn concat<const A: usize, const B: usize, const C: usize>(
    a: [&'static str; A],
    b: [&'static str; B],
) -> [&'static str; C] {
    assert!(A + B == C, "concat: C must be A + B");
    let mut all = [""; C];
    let mut i = 0;
    while i < C {
        all[i] = if i < A { a[i] } else { b[i - A] };
        i += 1;
    }
    all
}

/// The files of a render folder drawn from the scene as well as the frame: the glTF sources
/// of each pixel's triangle id ([`crate::ids::SourceIds`]) and their preview, in the order
/// they are written.
pub const SOURCE_ID_FILES: [&str; 5] = [
    INSTANCE_IDS_NPY,
    MESH_IDS_NPY,
    PRIMITIVE_IDS_NPY,
    PRIMITIVE_TRIANGLE_IDS_NPY,
    INSTANCE_PNG,
];

/// Every file `tuvcast render` writes ([`crate::io::write_render`]), in the order it writes
/// them: the frame's images, the source-id files, then the metadata.
pub const RENDER_FILES: [&str; 16] = concat(
    concat::<10, 5, 15>(IMAGE_FILES, SOURCE_ID_FILES),
    [RENDER_JSON],
);

/// The file formats the readers know, told apart by the file name's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.npy`: NumPy arrays ([`crate::io::read_npy`]).
    Npy,
    /// `.exr`: OpenEXR float channels ([`crate::io::read_exr`]).
    Exr,
    /// `.png`: 8- or 16-bit previews ([`crate::io::read_png`]).
    Png,
}

impl Format {
    /// The format of `path` by its extension (any case); `None` for any other file.
    pub fn of(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "npy" => Some(Format::Npy),
            "exr" => Some(Format::Exr),
            "png" => Some(Format::Png),
            _ => None,
        }
    }
}

/// Whether a miss in this standard file looks like a value a hit could have (barycentrics are
/// `0, 0`, previews black), so that a reader needs the render's hit mask to tell them apart.
/// The depth and id files carry their own misses (`+inf`, [`crate::MISS_ID`], `0`).
pub fn misses_need_hit_mask(name: &str) -> bool {
    matches!(
        name,
        UV_NPY | BARY_EXR | DEPTH_PNG | BARY_PNG | IDS_PNG | INSTANCE_PNG
    )
}

/// The data files a standard preview is drawn from (empty for every other file).
pub fn preview_sources(name: &str) -> &'static [&'static str] {
    match name {
        DEPTH_PNG => &[T_NPY, DEPTH_EXR],
        BARY_PNG => &[UV_NPY, BARY_EXR],
        IDS_PNG => &[IDS_NPY],
        INSTANCE_PNG => &[INSTANCE_IDS_NPY],
        _ => &[],
    }
}

/// The names of the channels of an NPY file called `stem`.npy whose elements have `shape`:
/// the stem for a 2-D array; `u`, `v` for the barycentrics; else `stem[k]` per last-axis entry.
pub fn npy_channel_names(stem: &str, shape: &[usize]) -> Vec<String> {
    match shape {
        [_, _] => vec![stem.to_string()],
        [_, _, c] if stem == "uv" && *c == 2 => vec!["u".into(), "v".into()],
        [_, _, c] => (0..*c).map(|k| format!("{stem}[{k}]")).collect(),
        _ => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_files_are_the_standard_files_but_the_metadata() {
        assert_eq!(&STANDARD_FILES[..10], &IMAGE_FILES[..]);
        assert_eq!(STANDARD_FILES[10], RENDER_JSON);
    }

    #[test]
    fn formats_by_extension() {
        assert_eq!(Format::of(Path::new("a/t.npy")), Some(Format::Npy));
        assert_eq!(Format::of(Path::new("D.EXR")), Some(Format::Exr));
        assert_eq!(Format::of(Path::new("x.png")), Some(Format::Png));
        assert_eq!(Format::of(Path::new("render.json")), None);
        assert_eq!(Format::of(Path::new("npy")), None);
    }

    #[test]
    fn channel_names() {
        assert_eq!(npy_channel_names("t", &[3, 4]), vec!["t"]);
        assert_eq!(npy_channel_names("uv", &[3, 4, 2]), vec!["u", "v"]);
        assert_eq!(npy_channel_names("x", &[3, 4, 2]), vec!["x[0]", "x[1]"]);
    }

    #[test]
    fn render_files_are_the_images_the_source_ids_then_the_metadata() {
        assert_eq!(&RENDER_FILES[..10], &IMAGE_FILES[..]);
        assert_eq!(&RENDER_FILES[10..15], &SOURCE_ID_FILES[..]);
        assert_eq!(RENDER_FILES[15], RENDER_JSON);
        let mut unique = RENDER_FILES.to_vec();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), RENDER_FILES.len());
    }

    #[test]
    fn every_preview_source_is_a_data_file() {
        for name in RENDER_FILES {
            for src in preview_sources(name) {
                assert!(RENDER_FILES.contains(src) && !src.ends_with(".png"));
            }
        }
    }
}
