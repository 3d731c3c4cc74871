//! glTF 2.0 → [`Scene`]: only the positions and indices of what the chosen scene draws.
//!
//! The `gltf` crate parses and validates what the load reads, with its limits worked around
//! here (see `document`): what a ray caster never reads (materials, textures, animations, ...)
//! is pruned first, so errors there refuse nothing; required extensions that leave geometry
//! alone are accepted; EXT_mesh_gpu_instancing, which the crate does not model, is read here. Accessors are decoded here rather than with the crate's reader, because that
//! reader has no normalised-integer positions; every offset, stride and count is bounds-checked
//! before anything is read or allocated. Images and textures are never loaded.
//!
//! One stage per file, in the order a load runs: `limits` (what the caller allows),
//! `document` (bytes → validated JSON document, with `extensions`, `unread` and `validate`),
//! `nodes` (the scene walk that defines triangle ids, with `cameras` and `instancing`),
//! `primitives` (one primitive's triangles),
//! `accessor` (typed, bounds-checked element reads), `buffers` (buffer bytes, with `uri`).

mod accessor;
mod buffers;
mod cameras;
mod document;
mod extensions;
mod instancing;
mod limits;
mod nodes;

// Only the lab's instanced scenes compose node transforms outside the loader.
#[cfg(feature = "lab")]
pub(crate) use nodes::trs;
mod primitives;
mod unread;
mod uri;
mod validate;

use std::collections::HashMap;
use std::path::Path;

use ::gltf::json;

use crate::error::{Error, Result};
use crate::scene::Scene;

pub use limits::{Limits, LoadOptions};

/// Loads the chosen scene of a `.gltf` or `.glb` file.
pub fn load(path: &Path, opts: &LoadOptions) -> Result<Scene> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if meta.is_dir() {
        return Err(Error::io(
            path,
            std::io::Error::other("is a directory, not a glTF file"),
        ));
    }
    within(path, "file size", meta.len(), opts.limits.max_file_bytes)?;
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let base = path.parent().map(Path::to_path_buf);
    load_slice(&bytes, base.as_deref(), path, opts)
}

/// Loads from bytes. `base_dir` is where external buffers are looked up (`None` refuses them);
/// `name` is the path used in error messages.
pub fn load_slice(
    bytes: &[u8],
    base_dir: Option<&Path>,
    name: &Path,
    opts: &LoadOptions,
) -> Result<Scene> {
    within(
        name,
        "file size",
        bytes.len() as u64,
        opts.limits.max_file_bytes,
    )?;
    let doc = document::parse(bytes, name, &opts.limits)?;
    let mut loader = Loader {
        root: &doc.root,
        blob: doc.blob.as_deref(),
        instancing: &doc.instancing,
        base_dir,
        name,
        limits: opts.limits,
        buffers: HashMap::new(),
        buffer_bytes: 0,
        skipped_modes: 0,
    };
    let scene = loader.scene(opts.scene)?;
    if loader.skipped_modes > 0 {
        log::warn!(
            "{}: skipped {} point/line primitive(s): tuvcast casts rays against triangles only",
            name.display(),
            loader.skipped_modes
        );
    }
    if scene.triangle_count() == 0 {
        log::warn!("{}: the scene draws no triangles", name.display());
    }
    Ok(scene)
}

/// The state of one load: the validated document, the buffers read so far and the totals the
/// limits are checked against. Each stage adds its methods in its own file.
struct Loader<'a> {
    root: &'a json::Root,
    /// The GLB binary chunk, where the file is GLB and has one.
    blob: Option<&'a [u8]>,
    /// EXT_mesh_gpu_instancing attributes, by node.
    instancing: &'a HashMap<usize, instancing::Attributes>,
    base_dir: Option<&'a Path>,
    /// The file's path, for messages.
    name: &'a Path,
    limits: Limits,
    /// Buffers by index, each read on first use.
    buffers: HashMap<usize, Vec<u8>>,
    /// Bytes of the buffers read so far, against [`Limits::max_buffer_bytes`].
    buffer_bytes: u64,
    /// Point and line primitives passed over, for one warning at the end.
    skipped_modes: usize,
}

impl Loader<'_> {
    fn bad(&self, reason: impl Into<String>) -> Error {
        Error::bad(self.name, reason)
    }

    /// [`within`] for this file.
    fn within(&self, what: &str, value: u64, limit: u64) -> Result<()> {
        within(self.name, what, value, limit)
    }
}

/// Fails with [`Error::LimitExceeded`] where `value` is above `limit`.
fn within(path: &Path, what: &str, value: u64, limit: u64) -> Result<()> {
    if value > limit {
        return Err(Error::LimitExceeded {
            path: path.to_path_buf(),
            what: what.to_string(),
            value,
            limit,
        });
    }
    Ok(())
}

fn invalid(path: &Path, reason: impl Into<String>) -> Error {
    Error::InvalidGltf {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}
