//! glTF 2.0 → [`Scene`]: only the positions and indices of what the chosen scene draws.
//!
//! The `gltf` crate parses and validates, with two of its limits worked around here (see
//! `parse_document`): it refuses files that require KHR_mesh_quantization, and a scene with no
//! `nodes` field. Accessors are decoded here rather than with the crate's reader, because that
//! reader has no normalised-integer positions; every offset, stride and count is bounds-checked
//! before anything is read or allocated. Images and textures are never loaded.

use std::collections::HashMap;
use std::path::{Component, Path, PathBuf};

use base64::Engine as _;
use glam::{DMat4, DQuat, DVec3, Vec3};
use gltf::json::{self, validation::Checked};

use crate::error::{Error, Result};
use crate::scene::{GltfProjection, Instance, Mesh, Scene, SceneCamera};

/// Resource bounds, checked before anything is allocated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Size of the glTF/GLB file itself.
    pub max_file_bytes: u64,
    /// Total bytes of the buffers that are read (external, embedded or GLB chunk).
    pub max_buffer_bytes: u64,
    /// Triangles drawn, counting instances. Checked for each primitive from its accessor
    /// counts before the primitive is decoded.
    pub max_triangles: u64,
    /// Elements of any one accessor, and vertices of the whole scene counting instances (what
    /// [`Scene::geometry`] allocates). Checked before decoding.
    pub max_vertices: u64,
    /// Nodes in the file, and node visits while walking the scene (a node reachable along
    /// several paths, which the spec forbids but a hostile file may do, counts each time).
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
            max_nodes: 1_000_000,
            max_depth: 4096,
            max_json_tokens: 32_000_000,
        }
    }
}

/// How to load a file.
#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    /// The scene to load; `None` picks the file's default scene, else scene 0.
    pub scene: Option<usize>,
    pub limits: Limits,
}

/// Extensions a file may require: none of them changes which triangles are drawn or where,
/// except KHR_mesh_quantization, which is implemented here.
const SUPPORTED_REQUIRED: &[&str] = &[
    "KHR_mesh_quantization",
    "KHR_materials_pbrSpecularGlossiness",
    "KHR_materials_unlit",
    "KHR_materials_transmission",
    "KHR_materials_ior",
    "KHR_materials_emissive_strength",
    "KHR_materials_clearcoat",
    "KHR_materials_sheen",
    "KHR_materials_specular",
    "KHR_materials_volume",
    "KHR_materials_variants",
    "KHR_texture_transform",
    "KHR_texture_basisu",
    "KHR_lights_punctual",
    "EXT_texture_webp",
    "MSFT_texture_dds",
];

/// Loads the chosen scene of a `.gltf` or `.glb` file.
pub fn load(path: &Path, opts: &LoadOptions) -> Result<Scene> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if meta.is_dir() {
        return Err(Error::io(
            path,
            std::io::Error::other("is a directory, not a glTF file"),
        ));
    }
    if meta.len() > opts.limits.max_file_bytes {
        return Err(limit(
            path,
            "file size",
            meta.len(),
            opts.limits.max_file_bytes,
        ));
    }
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
    if bytes.len() as u64 > opts.limits.max_file_bytes {
        return Err(limit(
            name,
            "file size",
            bytes.len() as u64,
            opts.limits.max_file_bytes,
        ));
    }
    let (root, blob) = parse_document(bytes, name, &opts.limits)?;
    let mut loader = Loader {
        root: &root,
        blob: blob.as_deref(),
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

fn limit(path: &Path, what: &str, value: u64, limit: u64) -> Error {
    Error::LimitExceeded {
        path: path.to_path_buf(),
        what: what.to_string(),
        value,
        limit,
    }
}

fn invalid(path: &Path, reason: impl Into<String>) -> Error {
    Error::InvalidGltf {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// Parses JSON (or GLB) into the crate's document model and validates it.
///
/// Two deviations from `gltf::Gltf::from_slice`, both where the crate is stricter than the spec:
/// a scene without `nodes` gets an empty list before typed parsing (the field is optional in
/// the schema, but required by the crate's serde model), and the validator's "unsupported"
/// report for a required KHR_mesh_quantization is dropped, since this loader implements it.
/// Every other validation error is kept. Required extensions outside [`SUPPORTED_REQUIRED`]
/// are refused by name.
fn parse_document(
    bytes: &[u8],
    name: &Path,
    limits: &Limits,
) -> Result<(json::Root, Option<Vec<u8>>)> {
    let (json_bytes, blob): (std::borrow::Cow<[u8]>, Option<Vec<u8>>) = if bytes
        .starts_with(b"glTF")
    {
        // `Glb::from_slice` subtracts the 12-byte header from the declared length
        // unchecked (an overflow panic in debug builds; found by fuzzing).
        let declared = bytes
            .get(8..12)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as u64);
        match declared {
            None => return Err(invalid(name, "bad GLB container: the header is truncated")),
            Some(n) if n < 12 => {
                return Err(invalid(
                    name,
                    format!("bad GLB container: header length {n} is less than the 12-byte header"),
                ))
            }
            Some(_) => {}
        }
        let glb = gltf::binary::Glb::from_slice(bytes)
            .map_err(|e| invalid(name, format!("bad GLB container: {e}")))?;
        (
            std::borrow::Cow::Owned(glb.json.into_owned()),
            glb.bin.map(|b| b.into_owned()),
        )
    } else {
        (std::borrow::Cow::Borrowed(bytes), None)
    };
    let tokens = json_tokens(&json_bytes);
    if tokens > limits.max_json_tokens {
        return Err(limit(
            name,
            "JSON structural token count",
            tokens,
            limits.max_json_tokens,
        ));
    }
    let mut value: serde_json::Value =
        serde_json::from_slice(&json_bytes).map_err(|e| invalid(name, format!("JSON: {e}")))?;
    if !value.is_object() {
        return Err(invalid(name, "the top level is not a JSON object"));
    }
    if let Some(scenes) = value.get_mut("scenes").and_then(|s| s.as_array_mut()) {
        for s in scenes.iter_mut().filter_map(|s| s.as_object_mut()) {
            s.entry("nodes")
                .or_insert_with(|| serde_json::Value::Array(Vec::new()));
        }
    }
    let version = value
        .pointer("/asset/version")
        .and_then(|v| v.as_str())
        .unwrap_or("");
    if !version.starts_with("2.") {
        return Err(invalid(
            name,
            format!("asset.version is {version:?}; only glTF 2.x is supported"),
        ));
    }
    if let Some(req) = value.get("extensionsRequired").and_then(|r| r.as_array()) {
        for ext in req.iter().filter_map(|e| e.as_str()) {
            if !SUPPORTED_REQUIRED.contains(&ext) {
                return Err(Error::UnsupportedExtension {
                    path: name.to_path_buf(),
                    extension: ext.to_string(),
                });
            }
        }
    }
    check_extension_objects(&value, name)?;
    let root: json::Root =
        serde_json::from_value(value).map_err(|e| invalid(name, format!("schema: {e}")))?;
    precheck_indices(&root, name)?;

    use json::validation::Validate;
    let mut errors = Vec::new();
    root.validate(&root, json::Path::new, &mut |path, error| {
        let p = path().to_string();
        let allowed = match error {
            json::validation::Error::Unsupported => p.contains("KHR_mesh_quantization"),
            // The spec requires POSITION min/max, but bounds are computed here from the data,
            // and many exporters omit them.
            json::validation::Error::Missing => {
                p.contains("POSITION") && (p.ends_with(".min") || p.ends_with(".max"))
            }
            _ => false,
        };
        if !allowed {
            errors.push(format!("{p}: {error}"));
        }
    });
    if !errors.is_empty() {
        let n = errors.len();
        errors.truncate(5);
        let more = if n > 5 {
            format!(" (and {} more)", n - 5)
        } else {
            String::new()
        };
        return Err(invalid(name, format!("{}{more}", errors.join("; "))));
    }
    Ok((root, blob))
}

/// Counts `{`, `[`, `,` and `:` outside strings: a bound on the number of JSON values, which is
/// what parsing allocates for.
fn json_tokens(b: &[u8]) -> u64 {
    let (mut n, mut in_str, mut esc) = (0u64, false, false);
    for &c in b {
        if in_str {
            if esc {
                esc = false;
            } else if c == b'\\' {
                esc = true;
            } else if c == b'"' {
                in_str = false;
            }
        } else {
            match c {
                b'"' => in_str = true,
                b'{' | b'[' | b',' | b':' => n += 1,
                _ => {}
            }
        }
    }
    n
}

/// The core schema requires every value of an `extensions` object to be a JSON object, known
/// extension or not; the crate keeps unknown ones as loose values, so this is checked here.
fn check_extension_objects(v: &serde_json::Value, name: &Path) -> Result<()> {
    let mut stack = vec![(v, String::new())];
    while let Some((v, at)) = stack.pop() {
        match v {
            serde_json::Value::Object(map) => {
                for (k, child) in map {
                    if k == "extensions" {
                        if let Some(exts) = child.as_object() {
                            for (ext, body) in exts {
                                if !body.is_object() {
                                    return Err(invalid(
                                        name,
                                        format!("{at}/extensions/{ext}: an extension must be a JSON object"),
                                    ));
                                }
                            }
                        }
                    }
                    stack.push((child, format!("{at}/{k}")));
                }
            }
            serde_json::Value::Array(items) => {
                for (i, child) in items.iter().enumerate() {
                    stack.push((child, format!("{at}/{i}")));
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// The crate's validator indexes `accessors` with a primitive's POSITION index without a bounds
/// check (a panic on a hostile file), so those indices are checked first.
fn precheck_indices(root: &json::Root, name: &Path) -> Result<()> {
    for (mi, mesh) in root.meshes.iter().enumerate() {
        for (pi, prim) in mesh.primitives.iter().enumerate() {
            for (sem, acc) in &prim.attributes {
                if acc.value() >= root.accessors.len() {
                    let sem = match sem {
                        Checked::Valid(s) => s.to_string(),
                        Checked::Invalid => "?".into(),
                    };
                    return Err(invalid(
                        name,
                        format!(
                            "meshes[{mi}].primitives[{pi}].attributes.{sem}: accessor {} does not exist",
                            acc.value()
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

struct Loader<'a> {
    root: &'a json::Root,
    blob: Option<&'a [u8]>,
    base_dir: Option<&'a Path>,
    name: &'a Path,
    limits: Limits,
    buffers: HashMap<usize, Vec<u8>>,
    buffer_bytes: u64,
    skipped_modes: usize,
}

/// An accessor's data, resolved to a byte slice with a stride.
struct View<'b> {
    bytes: &'b [u8],
    offset: usize,
    stride: usize,
}

impl<'a> Loader<'a> {
    fn bad(&self, reason: impl Into<String>) -> Error {
        Error::bad(self.name, reason)
    }

    fn scene(&mut self, choice: Option<usize>) -> Result<Scene> {
        let root = self.root;
        if root.nodes.len() as u64 > self.limits.max_nodes {
            return Err(limit(
                self.name,
                "node count",
                root.nodes.len() as u64,
                self.limits.max_nodes,
            ));
        }
        let index = match choice.or(root.scene.map(|s| s.value())) {
            Some(i) => i,
            None if root.scenes.is_empty() => {
                log::warn!(
                    "{}: the file has no scenes; nothing is drawn",
                    self.name.display()
                );
                return Ok(Scene::default());
            }
            None => 0,
        };
        let scene = root.scenes.get(index).ok_or_else(|| {
            Error::NotFound(format!(
                "{}: scene {index} does not exist (the file has {})",
                self.name.display(),
                root.scenes.len()
            ))
        })?;

        let mut out = Scene::default();
        let mut mesh_ids: HashMap<(usize, usize), usize> = HashMap::new();
        let mut triangles: u64 = 0;
        let mut vertices: u64 = 0;
        let mut visits: u64 = 0;
        // Depth-first, pre-order, children in file order: this order defines triangle ids.
        // `on_path` finds cycles; the explicit stack keeps hostile depths off the call stack.
        let mut on_path = vec![false; root.nodes.len()];
        let mut stack: Vec<(usize, DMat4, usize, bool)> = Vec::new();
        for n in scene.nodes.iter().rev() {
            stack.push((n.value(), DMat4::IDENTITY, 0, false));
        }
        while let Some((ni, parent, depth, leaving)) = stack.pop() {
            if leaving {
                on_path[ni] = false;
                continue;
            }
            let node = root
                .nodes
                .get(ni)
                .ok_or_else(|| self.bad(format!("node {ni} does not exist")))?;
            if on_path[ni] {
                return Err(self.bad(format!("node hierarchy has a cycle through node {ni}")));
            }
            visits += 1;
            if visits > self.limits.max_nodes {
                return Err(limit(
                    self.name,
                    "node visits (nodes reachable along several paths count each time)",
                    visits,
                    self.limits.max_nodes,
                ));
            }
            if depth as u64 >= self.limits.max_depth {
                return Err(limit(
                    self.name,
                    "node hierarchy depth",
                    depth as u64 + 1,
                    self.limits.max_depth,
                ));
            }
            on_path[ni] = true;
            let world = parent * local_transform(node);
            if !world.is_finite() {
                return Err(self.bad(format!("node {ni}: transform is not finite")));
            }
            if let Some(cam) = node.camera {
                out.cameras.push(self.camera(cam.value(), ni, node, world)?);
            }
            if let Some(m) = node.mesh {
                let mi = m.value();
                let mesh = root
                    .meshes
                    .get(mi)
                    .ok_or_else(|| self.bad(format!("node {ni}: mesh {mi} does not exist")))?;
                for pi in 0..mesh.primitives.len() {
                    let id = match mesh_ids.get(&(mi, pi)) {
                        Some(&id) => Some(id),
                        None => match self.primitive(mi, pi, triangles, vertices)? {
                            Some(geom) => {
                                out.meshes.push(geom);
                                mesh_ids.insert((mi, pi), out.meshes.len() - 1);
                                Some(out.meshes.len() - 1)
                            }
                            None => None,
                        },
                    };
                    if let Some(id) = id {
                        triangles += out.meshes[id].triangles.len() as u64;
                        vertices += out.meshes[id].positions.len() as u64;
                        if vertices > self.limits.max_vertices {
                            return Err(limit(
                                self.name,
                                "vertex count (counting instances)",
                                vertices,
                                self.limits.max_vertices,
                            ));
                        }
                        if triangles > self.limits.max_triangles {
                            return Err(limit(
                                self.name,
                                "triangle count",
                                triangles,
                                self.limits.max_triangles,
                            ));
                        }
                        self.check_world_range(&out.meshes[id], ni, world, pos_accessor(mesh, pi))?;
                        out.instances.push(Instance {
                            node: ni,
                            mesh: id,
                            world,
                        });
                    }
                }
            }
            stack.push((ni, parent, depth, true));
            if let Some(children) = &node.children {
                for c in children.iter().rev() {
                    stack.push((c.value(), world, depth + 1, false));
                }
            }
        }
        Ok(out)
    }

    /// World-space positions are rounded to f32 by [`Scene::geometry`]; a finite local position
    /// under a huge transform would become ±inf there. Affine maps keep points inside the hull of
    /// the transformed bounding box, so checking its 8 corners covers every vertex.
    fn check_world_range(
        &self,
        mesh: &Mesh,
        ni: usize,
        world: DMat4,
        accessor: usize,
    ) -> Result<()> {
        let Some((lo, hi)) = mesh
            .positions
            .iter()
            .fold(None, |acc: Option<(Vec3, Vec3)>, p| {
                Some(acc.map_or((*p, *p), |(lo, hi)| (lo.min(*p), hi.max(*p))))
            })
        else {
            return Ok(());
        };
        let max = f32::MAX as f64;
        for k in 0..8 {
            let c = DVec3::new(
                if k & 1 == 0 { lo.x } else { hi.x } as f64,
                if k & 2 == 0 { lo.y } else { hi.y } as f64,
                if k & 4 == 0 { lo.z } else { hi.z } as f64,
            );
            let w = world.transform_point3(c);
            if !w.is_finite() || w.abs().max_element() > max {
                return Err(self.bad(format!(
                    "node {ni}: accessor {accessor} (POSITION) of mesh {} primitive {} is not finite in \
                     world space as f32 (a corner of its bounds maps to {w})",
                    mesh.gltf_mesh, mesh.primitive
                )));
            }
        }
        Ok(())
    }

    fn camera(&self, ci: usize, ni: usize, node: &json::Node, world: DMat4) -> Result<SceneCamera> {
        let cam = self
            .root
            .cameras
            .get(ci)
            .ok_or_else(|| self.bad(format!("node {ni}: camera {ci} does not exist")))?;
        let projection = match (&cam.perspective, &cam.orthographic) {
            (Some(p), _) => {
                let yfov = p.yfov as f64;
                if !(yfov.is_finite() && yfov > 0.0 && yfov < std::f64::consts::PI) {
                    return Err(self.bad(format!("camera {ci}: yfov {yfov} is not in (0, π)")));
                }
                GltfProjection::Perspective {
                    yfov,
                    aspect_ratio: p.aspect_ratio.map(f64::from),
                }
            }
            (None, Some(o)) => {
                let (xmag, ymag) = (o.xmag as f64, o.ymag as f64);
                if !(xmag.is_finite() && ymag.is_finite() && xmag != 0.0 && ymag != 0.0) {
                    return Err(self.bad(format!(
                        "camera {ci}: orthographic xmag/ymag ({xmag}, {ymag}) must be finite and non-zero"
                    )));
                }
                GltfProjection::Orthographic {
                    xmag: xmag.abs(),
                    ymag: ymag.abs(),
                }
            }
            (None, None) => {
                return Err(self.bad(format!("camera {ci}: neither perspective nor orthographic")))
            }
        };
        Ok(SceneCamera {
            camera: ci,
            node: ni,
            name: cam.name.clone().or_else(|| node.name.clone()),
            cam_to_world: crate::camera::rigid_frame(world),
            projection,
        })
    }

    /// Decodes one primitive; `None` for points and lines. `triangles` and `vertices` are the
    /// scene's totals so far: the primitive's own are computed from its accessor counts and
    /// checked against the limits before anything is decoded.
    fn primitive(
        &mut self,
        mi: usize,
        pi: usize,
        triangles: u64,
        vertices: u64,
    ) -> Result<Option<Mesh>> {
        let prim = &self.root.meshes[mi].primitives[pi];
        let here = format!("meshes[{mi}].primitives[{pi}]");
        let mode = match prim.mode {
            Checked::Valid(m) => m,
            Checked::Invalid => return Err(self.bad(format!("{here}: invalid mode"))),
        };
        use json::mesh::Mode;
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            self.skipped_modes += 1;
            return Ok(None);
        }
        let pos_acc = prim
            .attributes
            .get(&Checked::Valid(json::mesh::Semantic::Positions))
            .ok_or_else(|| self.bad(format!("{here}: no POSITION attribute")))?
            .value();
        let n_pos = self.accessor(pos_acc)?.count.0;
        let n_corners = match prim.indices {
            Some(ia) => self.accessor(ia.value())?.count.0,
            None => n_pos,
        };
        let n_tris = match mode {
            Mode::Triangles => n_corners / 3,
            _ => n_corners.saturating_sub(2),
        };
        let (t, v) = (
            triangles.saturating_add(n_tris),
            vertices.saturating_add(n_pos),
        );
        if v > self.limits.max_vertices {
            return Err(limit(
                self.name,
                &format!("vertex count (counting instances) with {here}"),
                v,
                self.limits.max_vertices,
            ));
        }
        if t > self.limits.max_triangles {
            return Err(limit(
                self.name,
                &format!("triangle count with {here}"),
                t,
                self.limits.max_triangles,
            ));
        }
        let positions = self.read_positions(pos_acc)?;
        let n = positions.len() as u64;
        let corners: Vec<u32> = match prim.indices {
            Some(ia) => {
                let idx = self.read_indices(ia.value())?;
                if let Some((k, &bad)) = idx.iter().enumerate().find(|(_, &i)| i as u64 >= n) {
                    return Err(self.bad(format!(
                        "{here}: index {bad} (element {k} of accessor {}) is out of range for {n} vertices",
                        ia.value()
                    )));
                }
                idx
            }
            None => {
                if n > u32::MAX as u64 {
                    return Err(self.bad(format!("{here}: more than 2^32 vertices")));
                }
                (0..n as u32).collect()
            }
        };
        let triangles = unroll(mode, &corners);
        if mode == Mode::Triangles && corners.len() % 3 != 0 {
            log::warn!(
                "{}: {here}: {} indices is not a multiple of 3; the last {} are ignored",
                self.name.display(),
                corners.len(),
                corners.len() % 3
            );
        }
        Ok(Some(Mesh {
            gltf_mesh: mi,
            primitive: pi,
            positions,
            triangles,
        }))
    }

    fn accessor(&self, ai: usize) -> Result<&'a json::Accessor> {
        self.root
            .accessors
            .get(ai)
            .ok_or_else(|| self.bad(format!("accessor {ai} does not exist")))
    }

    fn read_positions(&mut self, ai: usize) -> Result<Vec<Vec3>> {
        let acc = self.accessor(ai)?;
        let here = format!("accessor {ai} (POSITION)");
        if acc.type_ != Checked::Valid(json::accessor::Type::Vec3) {
            return Err(self.bad(format!("{here}: type must be VEC3")));
        }
        let ct =
            component_type(acc).ok_or_else(|| self.bad(format!("{here}: bad componentType")))?;
        use json::accessor::ComponentType as C;
        if ct == C::U32 {
            return Err(self.bad(format!("{here}: UNSIGNED_INT positions are not allowed")));
        }
        let norm = acc.normalized;
        let comp = component_size(ct);
        let one = move |b: &[u8]| -> f32 {
            match ct {
                C::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
                C::I8 => dequant(b[0] as i8 as f32, norm, 127.0, true),
                C::U8 => dequant(b[0] as f32, norm, 255.0, false),
                C::I16 => dequant(i16::from_le_bytes([b[0], b[1]]) as f32, norm, 32767.0, true),
                C::U16 => dequant(
                    u16::from_le_bytes([b[0], b[1]]) as f32,
                    norm,
                    65535.0,
                    false,
                ),
                C::U32 => unreachable!(),
            }
        };
        let decode = move |b: &[u8]| Vec3::new(one(b), one(&b[comp..]), one(&b[2 * comp..]));
        let out = self.read_elements(ai, 3 * comp, decode, Vec3::ZERO)?;
        if let Some((k, v)) = out.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(self.bad(format!(
                "{here}: vertex {k} is not finite ({}, {}, {})",
                v.x, v.y, v.z
            )));
        }
        Ok(out)
    }

    fn read_indices(&mut self, ai: usize) -> Result<Vec<u32>> {
        let acc = self.accessor(ai)?;
        let here = format!("accessor {ai} (indices)");
        if acc.type_ != Checked::Valid(json::accessor::Type::Scalar) {
            return Err(self.bad(format!("{here}: type must be SCALAR")));
        }
        let ct =
            component_type(acc).ok_or_else(|| self.bad(format!("{here}: bad componentType")))?;
        use json::accessor::ComponentType as C;
        if !matches!(ct, C::U8 | C::U16 | C::U32) {
            return Err(self.bad(format!(
                "{here}: componentType must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT"
            )));
        }
        read_uints(self, ai, ct)
    }

    /// Reads `count` elements of `elem` bytes each through `decode` (which gets exactly one
    /// element's bytes), applying sparse substitution. The count is checked against
    /// `max_vertices`, and every offset in u64, before the output is allocated.
    fn read_elements<T: Copy>(
        &mut self,
        ai: usize,
        elem: usize,
        decode: impl Fn(&[u8]) -> T,
        zero: T,
    ) -> Result<Vec<T>> {
        let acc = self.accessor(ai)?;
        let count = acc.count.0;
        if count > self.limits.max_vertices {
            return Err(limit(
                self.name,
                &format!("accessor {ai} count"),
                count,
                self.limits.max_vertices,
            ));
        }
        let count = count as usize;
        let elem_u = elem;
        let elem = elem as u64;
        let mut out: Vec<T>;
        match acc.buffer_view {
            Some(bv) => {
                let view = self.view(
                    ai,
                    bv.value(),
                    acc.byte_offset.map_or(0, |o| o.0),
                    elem,
                    count as u64,
                )?;
                out = Vec::with_capacity(count);
                for e in 0..count {
                    let at = view.offset + e * view.stride;
                    out.push(decode(&view.bytes[at..at + elem_u]));
                }
            }
            None => out = vec![zero; count],
        }
        if let Some(sparse) = &acc.sparse {
            let n = sparse.count.0;
            if n > count as u64 {
                return Err(self.bad(format!(
                    "accessor {ai}: sparse count {n} exceeds the accessor count {count}"
                )));
            }
            let ict = match sparse.indices.component_type {
                Checked::Valid(json::accessor::IndexComponentType(c)) => c,
                Checked::Invalid => {
                    return Err(self.bad(format!("accessor {ai}: bad sparse index componentType")))
                }
            };
            let isz = component_size(ict) as u64;
            let iv = self.view(
                ai,
                sparse.indices.buffer_view.value(),
                sparse.indices.byte_offset.0,
                isz,
                n,
            )?;
            let idx: Vec<usize> = (0..n as usize)
                .map(|k| read_uint(&iv.bytes[iv.offset + k * isz as usize..], ict) as usize)
                .collect();
            let vv = self.view(
                ai,
                sparse.values.buffer_view.value(),
                sparse.values.byte_offset.0,
                elem,
                n,
            )?;
            for (k, &i) in idx.iter().enumerate() {
                if i >= count {
                    return Err(self.bad(format!(
                        "accessor {ai}: sparse index {i} is out of range for {count} elements"
                    )));
                }
                let at = vv.offset + k * elem_u;
                out[i] = decode(&vv.bytes[at..at + elem_u]);
            }
        }
        Ok(out)
    }

    /// Resolves a buffer view for `count` elements of `elem` bytes, and checks that the last
    /// element ends inside both the view and the buffer.
    fn view(
        &mut self,
        ai: usize,
        vi: usize,
        offset: u64,
        elem: u64,
        count: u64,
    ) -> Result<View<'_>> {
        let v =
            self.root.buffer_views.get(vi).ok_or_else(|| {
                self.bad(format!("accessor {ai}: buffer view {vi} does not exist"))
            })?;
        let stride = match v.byte_stride {
            Some(s) if (s.0 as u64) < elem => {
                return Err(self.bad(format!(
                    "buffer view {vi}: byteStride {} is smaller than the element size {elem}",
                    s.0
                )))
            }
            Some(s) => s.0 as u64,
            None => elem,
        };
        let view_off = v.byte_offset.map_or(0, |o| o.0);
        let view_len = v.byte_length.0;
        let needed = if count == 0 {
            offset
        } else {
            (count - 1)
                .checked_mul(stride)
                .and_then(|x| x.checked_add(offset))
                .and_then(|x| x.checked_add(elem))
                .unwrap_or(u64::MAX)
        };
        if needed > view_len {
            return Err(self.bad(format!(
                "accessor {ai} is out of bounds: it needs {needed} bytes of buffer view {vi}, which has {view_len}"
            )));
        }
        let bi = v.buffer.value();
        let name = self.name;
        let data = self.buffer(bi)?;
        let end = view_off.saturating_add(view_len);
        if end > data.len() as u64 {
            return Err(Error::bad(
                name,
                format!(
                    "buffer view {vi} is out of bounds: it ends at byte {end} of buffer {bi}, which has {}",
                    data.len()
                ),
            ));
        }
        Ok(View {
            bytes: data,
            offset: (view_off + offset) as usize,
            stride: stride as usize,
        })
    }

    /// Loads a buffer on first use, so buffers that the scene never reads are never touched.
    fn buffer(&mut self, bi: usize) -> Result<&[u8]> {
        if !self.buffers.contains_key(&bi) {
            let data = self.fetch_buffer(bi)?;
            self.buffers.insert(bi, data);
        }
        Ok(&self.buffers[&bi])
    }

    fn fetch_buffer(&mut self, bi: usize) -> Result<Vec<u8>> {
        let b = self
            .root
            .buffers
            .get(bi)
            .ok_or_else(|| self.bad(format!("buffer {bi} does not exist")))?;
        let declared = b.byte_length.0;
        let uri = b.uri.clone().unwrap_or_default();
        let err = |reason: String| Error::Buffer {
            path: self.name.to_path_buf(),
            index: bi,
            uri: if uri.len() > 80 {
                format!(
                    "{}…",
                    &uri[..uri.char_indices().nth(60).map_or(uri.len(), |c| c.0)]
                )
            } else {
                uri.clone()
            },
            reason,
        };
        let total = self.buffer_bytes.saturating_add(declared);
        if total > self.limits.max_buffer_bytes {
            return Err(limit(
                self.name,
                &format!("buffer {bi} byteLength (with the buffers before it)"),
                total,
                self.limits.max_buffer_bytes,
            ));
        }
        let data = match &b.uri {
            None => {
                let blob = self
                    .blob
                    .ok_or_else(|| err("no URI, and the file has no GLB binary chunk".into()))?;
                if bi != 0 {
                    return Err(err("only buffer 0 may refer to the GLB binary chunk".into()));
                }
                blob.to_vec()
            }
            Some(u) if u.starts_with("data:") => {
                let (head, payload) = u
                    .split_once(',')
                    .ok_or_else(|| err("data URI has no ','".into()))?;
                if !head.ends_with(";base64") {
                    return Err(err("only base64 data URIs are supported".into()));
                }
                if payload.len() as u64 / 4 * 3 > self.limits.max_buffer_bytes {
                    return Err(limit(
                        self.name,
                        &format!("buffer {bi} data URI size"),
                        payload.len() as u64 / 4 * 3,
                        self.limits.max_buffer_bytes,
                    ));
                }
                base64::engine::general_purpose::STANDARD
                    .decode(payload.trim_end())
                    .map_err(|e| err(format!("bad base64: {e}")))?
            }
            Some(u) => {
                let path = resolve_uri(self.base_dir, u).map_err(err)?;
                let path =
                    stay_inside(self.base_dir.unwrap_or(Path::new(".")), &path).map_err(err)?;
                let meta = std::fs::metadata(&path)
                    .map_err(|e| err(format!("cannot read {}: {e}", path.display())))?;
                let with_file = self.buffer_bytes.saturating_add(meta.len().max(declared));
                if with_file > self.limits.max_buffer_bytes {
                    return Err(limit(
                        self.name,
                        &format!("buffer {bi} file size (with the buffers before it)"),
                        with_file,
                        self.limits.max_buffer_bytes,
                    ));
                }
                if !meta.is_file() {
                    return Err(err(format!("{} is not a regular file", path.display())));
                }
                std::fs::read(&path)
                    .map_err(|e| err(format!("cannot read {}: {e}", path.display())))?
            }
        };
        if (data.len() as u64) < declared {
            return Err(err(format!(
                "has {} bytes, but byteLength says {declared}",
                data.len()
            )));
        }
        // Count what was read, which may be more than declared.
        self.buffer_bytes = self
            .buffer_bytes
            .saturating_add((data.len() as u64).max(declared));
        Ok(data)
    }
}

/// Resolves an external URI relative to the model's folder. Refuses absolute paths, `..`
/// escapes and URL schemes other than `data:` (handled by the caller), so a file cannot make
/// tuvcast read outside its folder.
fn resolve_uri(base: Option<&Path>, uri: &str) -> std::result::Result<PathBuf, String> {
    let base = base.ok_or("external buffers are not allowed when loading from memory")?;
    if let Some(colon) = uri.find(':') {
        if !uri[..colon].contains('/') {
            return Err(format!(
                "URI scheme {:?} is not allowed (only relative paths and data: URIs)",
                &uri[..colon]
            ));
        }
    }
    let decoded = percent_decode(uri)?;
    let rel = Path::new(&decoded);
    for c in rel.components() {
        match c {
            Component::Normal(_) | Component::CurDir => {}
            Component::ParentDir => return Err("'..' in a URI is not allowed".into()),
            Component::RootDir | Component::Prefix(_) => {
                return Err("absolute paths are not allowed".into())
            }
        }
    }
    if decoded.contains('\\') {
        return Err("backslashes are not allowed in URIs".into());
    }
    Ok(base.join(rel))
}

/// Resolves symbolic links in `path` and checks that the file it names is still inside `base`
/// (both canonicalised, so a model folder reached through a link is fine). A link inside the
/// model folder that points elsewhere (say, one unpacked from a hostile archive) is refused,
/// like a `..` in the URI.
fn stay_inside(base: &Path, path: &Path) -> std::result::Result<PathBuf, String> {
    let base = if base.as_os_str().is_empty() {
        Path::new(".")
    } else {
        base
    };
    let real =
        std::fs::canonicalize(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let root = std::fs::canonicalize(base)
        .map_err(|e| format!("cannot resolve the model folder {}: {e}", base.display()))?;
    if !real.starts_with(&root) {
        return Err(format!(
            "{} resolves (through a symbolic link) to {}, outside the model folder {}",
            path.display(),
            real.display(),
            root.display()
        ));
    }
    Ok(real)
}

fn percent_decode(s: &str) -> std::result::Result<String, String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = s
                .get(i + 1..i + 3)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("bad percent escape in URI {s:?}"))?;
            out.push(hex);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    let s = String::from_utf8(out).map_err(|_| "URI is not UTF-8".to_string())?;
    if s.contains('\0') {
        return Err("NUL in URI".into());
    }
    Ok(s)
}

fn read_uints(
    l: &mut Loader<'_>,
    ai: usize,
    ct: json::accessor::ComponentType,
) -> Result<Vec<u32>> {
    l.read_elements(ai, component_size(ct), move |b| read_uint(b, ct), 0)
}

fn read_uint(b: &[u8], ct: json::accessor::ComponentType) -> u32 {
    use json::accessor::ComponentType as C;
    match ct {
        C::U8 | C::I8 => b[0] as u32,
        C::U16 | C::I16 => u16::from_le_bytes([b[0], b[1]]) as u32,
        C::U32 | C::F32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    }
}

fn component_type(acc: &json::Accessor) -> Option<json::accessor::ComponentType> {
    match acc.component_type {
        Checked::Valid(json::accessor::GenericComponentType(c)) => Some(c),
        Checked::Invalid => None,
    }
}

fn component_size(ct: json::accessor::ComponentType) -> usize {
    use json::accessor::ComponentType as C;
    match ct {
        C::I8 | C::U8 => 1,
        C::I16 | C::U16 => 2,
        C::U32 | C::F32 => 4,
    }
}

/// KHR_mesh_quantization / glTF normalised integers: `max(c / (2^(n−1) − 1), −1)` for signed,
/// `c / (2^n − 1)` for unsigned. Non-normalised integers are used as-is.
fn dequant(c: f32, normalized: bool, max: f32, signed: bool) -> f32 {
    if !normalized {
        c
    } else if signed {
        (c / max).max(-1.0)
    } else {
        c / max
    }
}

/// Unrolls strips and fans into triangles, as the glTF spec orders their vertices:
/// strip triangle i is (v_i, v_{i+1+i%2}, v_{i+2−i%2}); fan triangle i is (v_{i+1}, v_{i+2}, v_0).
fn unroll(mode: json::mesh::Mode, c: &[u32]) -> Vec<[u32; 3]> {
    use json::mesh::Mode;
    match mode {
        Mode::Triangles => c.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
        Mode::TriangleStrip => (0..c.len().saturating_sub(2))
            .map(|i| {
                let odd = i % 2;
                [c[i], c[i + 1 + odd], c[i + 2 - odd]]
            })
            .collect(),
        Mode::TriangleFan => (0..c.len().saturating_sub(2))
            .map(|i| [c[i + 1], c[i + 2], c[0]])
            .collect(),
        _ => Vec::new(),
    }
}

/// The POSITION accessor index of a primitive (for messages; 0 where there is none).
fn pos_accessor(mesh: &json::Mesh, pi: usize) -> usize {
    mesh.primitives[pi]
        .attributes
        .get(&Checked::Valid(json::mesh::Semantic::Positions))
        .map_or(0, |a| a.value())
}

fn local_transform(node: &json::Node) -> DMat4 {
    if let Some(m) = node.matrix {
        return DMat4::from_cols_array(&m.map(f64::from));
    }
    let t = node
        .translation
        .map_or(DVec3::ZERO, |t| DVec3::from_array(t.map(f64::from)));
    let r = node.rotation.map_or(DQuat::IDENTITY, |q| {
        let q = DQuat::from_array(q.0.map(f64::from));
        // Exporters round quaternions; an unnormalised one would scale the node.
        if q.length_squared() > 0.0 {
            q.normalize()
        } else {
            DQuat::IDENTITY
        }
    });
    let s = node
        .scale
        .map_or(DVec3::ONE, |s| DVec3::from_array(s.map(f64::from)));
    DMat4::from_scale_rotation_translation(s, r, t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strip_and_fan_order_follow_the_spec() {
        use json::mesh::Mode;
        assert_eq!(
            unroll(Mode::TriangleStrip, &[0, 1, 2, 3, 4]),
            vec![[0, 1, 2], [1, 3, 2], [2, 3, 4]]
        );
        assert_eq!(
            unroll(Mode::TriangleFan, &[0, 1, 2, 3]),
            vec![[1, 2, 0], [2, 3, 0]]
        );
        assert!(unroll(Mode::TriangleStrip, &[0, 1]).is_empty());
    }

    #[test]
    fn uris_cannot_escape_the_model_folder() {
        let base = Path::new("/models/x");
        assert_eq!(
            resolve_uri(Some(base), "a%20b.bin").unwrap(),
            base.join("a b.bin")
        );
        assert!(resolve_uri(Some(base), "../secret.bin").is_err());
        assert!(resolve_uri(Some(base), "sub/../../secret.bin").is_err());
        assert!(resolve_uri(Some(base), "/etc/passwd").is_err());
        assert!(resolve_uri(Some(base), "http://example.invalid/a.bin").is_err());
        assert!(resolve_uri(Some(base), "file:///etc/passwd").is_err());
        assert!(resolve_uri(None, "a.bin").is_err());
    }

    #[test]
    fn normalised_integers_dequantise_as_the_spec_says() {
        assert_eq!(dequant(-128.0, true, 127.0, true), -1.0);
        assert_eq!(dequant(127.0, true, 127.0, true), 1.0);
        assert_eq!(dequant(65535.0, true, 65535.0, false), 1.0);
        assert_eq!(dequant(7.0, false, 255.0, false), 7.0);
    }
}
