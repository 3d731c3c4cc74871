//! Writing render results to disk, never half-written, and reading them back: the one place that
//! knows the output formats (file names, layouts, channel names, miss values).
//!
//! # Files and conventions
//!
//! [`write_frame`] writes one [`Frame`](crate::Frame) as a fixed set of files into a folder. Every image is
//! `H` rows × `W` columns, rows top-down (row 0 is the top of the picture), pixel `(col, row)`
//! at index `row * W + col`, exactly as in [`Frame`](crate::Frame).
//!
//! | file         | content                                                                 |
//! | ------------ | ----------------------------------------------------------------------- |
//! | `t.npy`      | `float32`, shape `(H, W)`: ray distance `t`; `+inf` on a miss             |
//! | `z.npy`      | `float32`, shape `(H, W)`: camera-space depth; `+inf` on a miss           |
//! | `uv.npy`     | `float32`, shape `(H, W, 2)`: barycentrics `[..., 0] = u`, `[..., 1] = v`; `0, 0` on a miss |
//! | `ids.npy`    | `uint32`, shape `(H, W)`: triangle id; `4294967295` ([`MISS_ID`](crate::MISS_ID)) on a miss |
//! | `mask.npy`   | `uint8`, shape `(H, W)`: `1` where the ray hit a triangle, `0` on a miss   |
//! | `depth.exr`  | OpenEXR, one layer, `float32` channels `T` and `Z` (as in the npy files; `+inf` on a miss) |
//! | `bary.exr`   | OpenEXR, one layer, `float32` channels `U` and `V` (`0` on a miss)         |
//! | `depth.png`  | 16-bit grey preview of `t`, see below                                    |
//! | `bary.png`   | 16-bit RGB preview of the barycentrics, see below                        |
//! | `ids.png`    | 16-bit RGB preview of the triangle ids, see below                        |
//! | `render.json`| the caller's metadata, pretty-printed JSON                               |
//!
//! [`write_render`] writes those and, in the same set, the glTF
//! sources of each pixel's triangle id ([`SourceIds`](crate::ids::SourceIds), computed from
//! `ids.npy` and the scene), each `uint32`, shape `(H, W)`, `4294967295` on a miss:
//!
//! | file                         | content                                                  |
//! | ---------------------------- | -------------------------------------------------------- |
//! | `instance_ids.npy`           | instance id: nodes depth-first, then each node's EXT_mesh_gpu_instancing instances (`render.json`'s `instances` maps it to the node) |
//! | `mesh_ids.npy`               | index of the glTF mesh                                   |
//! | `primitive_ids.npy`          | index of the primitive within that mesh                  |
//! | `primitive_triangle_ids.npy` | index of the triangle within that primitive (strips and fans unrolled) |
//! | `instance.png`               | 16-bit RGB instance segmentation, see below              |
//!
//! [`write_render_files`] (what `tuvcast render` calls) writes any subset of them; [`Outputs`]
//! names the subsets. Each file is encoded on its own thread straight onto its own temporary
//! file: NPY arrays from the frame's memory as it lies, PNG previews row by row as they are
//! drawn (no image-sized temporary); the bytes do not depend on the order the encoders finish in.
//!
//! The `.npy` files are plain NumPy version-1 files, little-endian, C order: `np.load` reads
//! them as they are. The EXR files are RLE-compressed (lossless) scan-line images.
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
//! * `instance.png`: `Rgb16`, each instance id hashed to a colour by the same [`id_colour`];
//!   misses black.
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
//!
//! # Modules
//!
//! [`files`] names the files and says what each means to a reader; [`outputs`] groups them
//! under the names `tuvcast render --outputs` takes; [`frame_files`] encodes a frame as those
//! files; [`source_id_files`] encodes the source ids; [`render_files`] writes a chosen set of
//! them in parallel ([`write_render_files`], [`write_render`]); [`view_files`] writes a
//! many-view folder (stacked arrays, images per view: [`write_view_files`]); [`npy`], [`exr`] and [`png`] write and read the formats (with npyz, exr
//! and image); [`preview`] draws the PNG previews; [`atomic`] writes files all-or-nothing.

pub mod atomic;
pub mod exr;
pub mod files;
pub mod frame_files;
pub mod npy;
pub mod outputs;
pub mod png;
pub mod preview;
mod read;
pub mod render_files;
pub mod source_id_files;
pub mod view_files;

pub use atomic::{write_atomic, AtomicSet};
pub use exr::{decode_exr, encode_exr, read_exr, ExrImage};
pub use files::{
    Format, BARY_EXR, BARY_PNG, DEPTH_EXR, DEPTH_PNG, IDS_NPY, IDS_PNG, IMAGE_FILES,
    INSTANCE_IDS_NPY, INSTANCE_PNG, MASK_NPY, MESH_IDS_NPY, PRIMITIVE_IDS_NPY,
    PRIMITIVE_TRIANGLE_IDS_NPY, RENDER_FILES, RENDER_JSON, SOURCE_ID_FILES, STANDARD_FILES, T_NPY,
    UV_NPY, Z_NPY,
};
pub use frame_files::{encode_frame_file, write_frame, write_frame_file, write_frame_files};
pub use npy::{decode_npy, encode_npy, read_npy, write_npy, NpyArray, NpyData, NpyElement};
pub use outputs::{OutputGroup, Outputs, ALL_OUTPUTS, OUTPUT_GROUPS};
pub use png::{
    decode_png, encode_png_luma16, encode_png_rgb16, encode_png_rgb8, read_png, write_png16,
    PngImage,
};
pub use preview::{
    bary_preview, bary_sample, depth_preview, id_colour, id_preview, id_sample, ids_preview,
    preview_rows, DepthRange, DEPTH_PREVIEW_FAR,
};
pub use render_files::{write_render, write_render_files};
pub use source_id_files::{
    encode_source_id_file, source_id_columns, source_ids_npy, write_source_id_file,
};
pub use view_files::{is_per_view, view_file_name, write_view_files};
