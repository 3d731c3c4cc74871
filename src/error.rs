//! The library's error type. Every fallible public function returns [`Error`]; each variant
//! names the file (where there is one) and the problem, so the CLI can print it as-is.

use std::path::PathBuf;

/// Errors from loading, validating, rendering and writing.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The file could not be read (missing, unreadable, or a directory). The OS error is the
    /// [source](std::error::Error::source), not part of this message: print the chain
    /// (anyhow's `{:#}`) to see both, once each.
    #[error("{path}: cannot read file")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file is not glTF 2.0 (bad JSON, bad GLB header, schema or reference errors).
    #[error("{path}: not a valid glTF 2.0 file: {reason}")]
    InvalidGltf { path: PathBuf, reason: String },
    /// The file is glTF, but its content breaks a rule that tuvcast checks itself (accessor out
    /// of bounds, index out of range, non-finite positions, a node cycle, ...).
    #[error("{path}: {reason}")]
    BadScene { path: PathBuf, reason: String },
    /// A buffer or image URI could not be resolved or was refused.
    #[error("{path}: buffer {index} ({uri}): {reason}")]
    Buffer {
        path: PathBuf,
        index: usize,
        uri: String,
        reason: String,
    },
    /// The file needs an extension tuvcast does not implement (Draco, meshopt, ...).
    #[error("{path}: required extension {extension} is not supported")]
    UnsupportedExtension { path: PathBuf, extension: String },
    /// A configured resource limit would be exceeded.
    #[error("{path}: {what} is {value}, above the limit of {limit}")]
    LimitExceeded {
        path: PathBuf,
        what: String,
        value: u64,
        limit: u64,
    },
    /// The requested scene, camera or mesh does not exist.
    #[error("{0}")]
    NotFound(String),
    /// A user-supplied BVH does not fit the geometry it is uploaded with.
    #[error("invalid BVH: {0}")]
    InvalidBvh(BvhError),
    /// A parameter is out of range (resolution 0, NaN camera, zero fov, ...).
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// No GPU adapter could be found.
    #[error(
        "no GPU adapter found ({0}). On a machine without a GPU, install Mesa lavapipe: \
         `sudo scripts/setup-lavapipe.sh` (or `apt-get install mesa-vulkan-drivers`), \
         then select it with WGPU_ADAPTER_NAME=llvmpipe"
    )]
    NoAdapter(String),
    /// The device could not be created with the features/limits needed.
    #[error("cannot create GPU device: {0}")]
    RequestDevice(String),
    /// The scene or image does not fit the device's limits.
    #[error("does not fit the GPU: {0}")]
    DeviceLimit(String),
    /// The device lacks a feature the request needs (an f64 intersection method without
    /// `SHADER_F64`, ...).
    #[error("unsupported on this device: {0}")]
    MissingFeature(String),
    /// A GPU error (validation, out of memory, device lost) was reported.
    #[error("GPU error: {0}")]
    Gpu(String),
    /// Writing an output file failed. The previous file at that path, if any, is intact.
    #[error("{path}: cannot write output: {reason}")]
    Output { path: PathBuf, reason: String },
    /// A data file (NPY, EXR, PNG) was read but its content is not usable: not that format,
    /// an unsupported dtype, shape or channel layout.
    #[error("{path}: {reason}")]
    InvalidFile { path: PathBuf, reason: String },
    /// Two renders (or files) cannot be compared: a file is missing on the actual side, or the
    /// two differ in size, dtype or channels.
    #[error("cannot compare {expected} with {actual}: {reason}")]
    Incomparable {
        expected: PathBuf,
        actual: PathBuf,
        reason: String,
    },
}

impl From<BvhError> for Error {
    fn from(e: BvhError) -> Self {
        Error::InvalidBvh(e)
    }
}

/// `err` and its [sources](std::error::Error::source), joined by ": ", each said once. The
/// convention is that an error either prints its source or returns it, never both (tuvcast's
/// own variants keep it); where one breaks it (the OS error inside a third-party error, say),
/// a source whose message the text so far already contains is left out, so a missing file
/// reads "…: cannot read file: No such file or directory (os error 2)", not with the OS error
/// twice. The CLI prints its errors with this.
pub fn report(err: &(dyn std::error::Error + 'static)) -> String {
    let mut out = err.to_string();
    let mut next = err.source();
    while let Some(e) = next {
        let m = e.to_string();
        if !m.is_empty() && !out.contains(&m) {
            out.push_str(": ");
            out.push_str(&m);
        }
        next = e.source();
    }
    out
}

/// Why a BVH does not fit a geometry ([`crate::accel::CheckedBvh::new`]; its module lists the
/// rules). Here, beside [`Error`], so that `error` depends on no other module.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BvhError {
    #[error("the BVH has no nodes (even an empty BVH has its root leaf)")]
    NoNodes,
    #[error(
        "the BVH has {triangles} triangles and {ids} ids, but the geometry has {geometry} triangles"
    )]
    TriangleCount {
        triangles: usize,
        ids: usize,
        geometry: usize,
    },
    #[error(
        "reordered triangle {at} has vertex index {index}, but the geometry has {vertices} vertices"
    )]
    VertexOutOfRange {
        at: usize,
        index: u32,
        vertices: usize,
    },
    #[error("the id map gives reordered triangle {at} the id {id}, out of range or repeated")]
    BadId { at: usize, id: u32 },
    #[error(
        "reordered triangle {at} is not the geometry's triangle {id}: the BVH was built on another geometry"
    )]
    OtherTriangle { at: usize, id: u32 },
    #[error("node {node} has child {child}, outside the {nodes} nodes")]
    ChildOutOfRange {
        node: usize,
        child: u32,
        nodes: usize,
    },
    #[error("node {node}'s second child {child} does not point forward (a walk might not end)")]
    ChildNotForward { node: usize, child: u32 },
    #[error("node {node} is reached twice")]
    ReachedTwice { node: usize },
    #[error("node {node} is not in depth-first order: expected node {expected} there")]
    NotDepthFirst { node: usize, expected: usize },
    #[error("node {node} is not reachable from the root")]
    Unreached { node: usize },
    #[error(
        "leaf {node} holds triangles {first}..{first}+{count}, past the {triangles} triangles"
    )]
    LeafPastEnd {
        node: usize,
        first: u32,
        count: u32,
        triangles: usize,
    },
    #[error("node {node}'s box does not contain its children or its triangles")]
    BoxNotContained { node: usize },
    #[error("the tree is {depth} deep, above the shader's stack of {max}")]
    TooDeep { depth: usize, max: usize },
    #[error("the BVH says it is {stored} deep, but it is {actual} deep")]
    WrongDepth { stored: u32, actual: usize },
    #[error(
        "the scene scale {stored} does not cover the vertices used (largest magnitude {needed})"
    )]
    SceneScale { stored: f32, needed: f32 },
}

/// Shorthand used across the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
    pub(crate) fn bad(path: impl Into<PathBuf>, reason: impl Into<String>) -> Self {
        Error::BadScene {
            path: path.into(),
            reason: reason.into(),
        }
    }
    pub(crate) fn output(path: impl Into<PathBuf>, reason: impl std::fmt::Display) -> Self {
        Error::Output {
            path: path.into(),
            reason: reason.to_string(),
        }
    }
}
