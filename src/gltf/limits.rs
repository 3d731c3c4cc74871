//! What a caller allows a load to cost ([`Limits`]) and which scene it loads ([`LoadOptions`]).

/// Resource bounds, checked before anything is allocated. `#[non_exhaustive]`: outside the
/// crate, start from `Limits::default()` and set fields with the `with_*` methods.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct Limits {
    /// Size of the glTF/GLB file itself.
    pub max_file_bytes: u64,
    /// Total bytes of the buffers that are read (external, embedded or GLB chunk).
    pub max_buffer_bytes: u64,
    /// Triangles held: each mesh once, however often it is drawn. Checked for each
    /// primitive from its accessor counts before the primitive is decoded. The flattened form
    /// (`--accel flat`, [`Scene::geometry_within`](crate::Scene::geometry_within)) holds
    /// every drawn triangle and is refused past the same figure.
    pub max_triangles: u64,
    /// Elements of any one accessor, and vertices held (each mesh once). Checked before
    /// decoding. The flattened form is held to it counting instances.
    pub max_vertices: u64,
    /// Triangles drawn, counting instances: what the per-pixel ids count in. Instances cost
    /// no geometry memory (two-level acceleration holds each mesh once), so this only keeps
    /// triangle ids within u32 ids' reach.
    pub max_drawn_triangles: u64,
    /// Nodes in the file, node visits while walking the scene (a node reachable along
    /// several paths, which the spec forbids but a hostile file may do, counts each time), and
    /// EXT_mesh_gpu_instancing instances, which count as visits.
    pub max_nodes: u64,
    /// Depth of the node hierarchy.
    pub max_depth: u64,
    /// Structural tokens of the JSON (`{`, `[`, `,` and `:` outside strings), counted in one
    /// cheap pass before it is parsed. Parsing costs memory per value, not per byte: measured
    /// up to ~250 bytes per token (6 MB of `{},` took 650 MB), so the file-size limit alone
    /// would let a 2 GiB file need ~200 GB. Long strings (data URIs) cost no tokens.
    pub max_json_tokens: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_file_bytes: 2 << 30,
            max_buffer_bytes: 4 << 30,
            max_triangles: 50_000_000,
            max_vertices: 150_000_000,
            // Triangle ids are u32, with u32::MAX for a miss.
            max_drawn_triangles: u32::MAX as u64 - 1,
            max_nodes: 1_000_000,
            max_depth: 4096,
            max_json_tokens: 32_000_000,
        }
    }
}

impl Limits {
    /// Tight limits for files from untrusted sources, what the fuzz targets load with
    /// (docs/fuzzing.md): 1 MiB files, 16 MiB of buffers, 1 Mi triangles, 3 Mi vertices,
    /// 64 Mi drawn triangles, 16 Ki nodes, depth 256, 1 Mi JSON tokens, so that a file the loader rightly accepts
    /// needs a few hundred MB at most. The checks are the same code as with the defaults.
    pub const fn untrusted() -> Limits {
        Limits {
            max_file_bytes: 1 << 20,
            max_buffer_bytes: 16 << 20,
            max_triangles: 1 << 20,
            max_vertices: 3 << 20,
            max_drawn_triangles: 1 << 26,
            max_nodes: 1 << 14,
            max_depth: 256,
            max_json_tokens: 1 << 20,
        }
    }
}

crate::builder::with_fields!(Limits {
    with_max_file_bytes: max_file_bytes: u64,
    with_max_buffer_bytes: max_buffer_bytes: u64,
    with_max_triangles: max_triangles: u64,
    with_max_vertices: max_vertices: u64,
    with_max_drawn_triangles: max_drawn_triangles: u64,
    with_max_nodes: max_nodes: u64,
    with_max_depth: max_depth: u64,
    with_max_json_tokens: max_json_tokens: u64,
});

/// How to load a file. `#[non_exhaustive]`: outside the crate, start from
/// `LoadOptions::default()` and set fields with the `with_*` methods.
#[derive(Clone, Debug, Default)]
#[non_exhaustive]
pub struct LoadOptions {
    /// The scene to load; `None` picks the file's default scene, else scene 0.
    pub scene: Option<usize>,
    pub limits: Limits,
}

crate::builder::with_fields!(LoadOptions {
    with_scene: scene: Option<usize>,
    with_limits: limits: Limits,
});
