//! An independent triangle counter for glTF files, for checking tuvcast's loader.
//!
//! It shares no code with `tuvcast::gltf` (nor with the `gltf` crate): it reads the JSON
//! with `serde_json` (taking it out of a GLB container itself), walks the chosen scene's node
//! tree, and counts triangles from each reachable primitive's mode and accessor counts. It reads
//! no binary data, so it says nothing about whether the file's buffers are valid; the tests use
//! it only where the loader is expected to succeed.
//!
//! Counting rules (glTF 2.0 spec, mesh primitive topology): with `n` the index accessor's count, or the POSITION
//! accessor's count for a non-indexed primitive, mode 4 (TRIANGLES, the default) draws `n / 3`,
//! modes 5 (TRIANGLE_STRIP) and 6 (TRIANGLE_FAN) draw `max(n − 2, 0)`, and every other mode
//! draws none. A primitive without POSITION draws none. Every node that reaches a mesh counts
//! it again, and a node with EXT_mesh_gpu_instancing counts it once per instance: the count of
//! its attribute accessors (the counter takes the largest; the extension says they are equal).
//! Counts only: an accessor without `bufferView` counts like any other.

use std::collections::BTreeSet;
use std::path::Path;

use serde_json::Value;

/// What the chosen scene draws.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Count {
    /// Triangles, counting each node instance.
    pub triangles: usize,
    /// (node, instance, mesh, primitive) placements that draw at least one triangle.
    pub instances: usize,
    /// Indices of the glTF meshes with at least one triangle-drawing primitive in the scene.
    pub meshes: BTreeSet<usize>,
    /// Indices of the nodes that place a camera.
    pub camera_nodes: BTreeSet<usize>,
}

const GLB_MAGIC: u32 = 0x4654_6C67; // "glTF"
const CHUNK_JSON: u32 = 0x4E4F_534A; // "JSON"

fn u32_at(b: &[u8], at: usize) -> Result<u32, String> {
    b.get(at..at + 4)
        .map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
        .ok_or_else(|| format!("GLB: truncated at byte {at}"))
}

/// The JSON document of a `.gltf` or `.glb` file (told apart by the GLB magic, not the name).
pub fn read_json(path: &Path) -> Result<Value, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    parse_json(&bytes).map_err(|e| format!("{}: {e}", path.display()))
}

/// Parses `.gltf` JSON, or takes the JSON chunk out of a GLB container.
pub fn parse_json(bytes: &[u8]) -> Result<Value, String> {
    let json: &[u8] = if bytes.len() >= 4 && u32_at(bytes, 0)? == GLB_MAGIC {
        // 12-byte header: magic, version, total length; then chunk 0: length, type, data.
        let version = u32_at(bytes, 4)?;
        if version != 2 {
            return Err(format!("GLB version {version}, expected 2"));
        }
        let total = u32_at(bytes, 8)? as usize;
        if total > bytes.len() {
            return Err(format!(
                "GLB header says {total} bytes, the file has {}",
                bytes.len()
            ));
        }
        let len = u32_at(bytes, 12)? as usize;
        if u32_at(bytes, 16)? != CHUNK_JSON {
            return Err("GLB: the first chunk is not JSON".into());
        }
        bytes
            .get(20..20 + len)
            .filter(|_| 20 + len <= total)
            .ok_or_else(|| format!("GLB: JSON chunk of {len} bytes runs past the end"))?
    } else {
        bytes
    };
    serde_json::from_slice(json).map_err(|e| format!("JSON: {e}"))
}

/// Counts what the file's default scene (its `scene`, else scene 0) draws.
pub fn count_file(path: &Path) -> Result<Count, String> {
    count_file_scene(path, None)
}

/// Counts what scene `scene` (or the default scene, for `None`) draws.
pub fn count_file_scene(path: &Path, scene: Option<usize>) -> Result<Count, String> {
    count_json(&read_json(path)?, scene).map_err(|e| format!("{}: {e}", path.display()))
}

fn array<'a>(doc: &'a Value, key: &str) -> &'a [Value] {
    doc.get(key)
        .and_then(Value::as_array)
        .map_or(&[][..], Vec::as_slice)
}

fn index(v: &Value, what: &str) -> Result<usize, String> {
    v.as_u64()
        .map(|i| i as usize)
        .ok_or_else(|| format!("{what} is not an index: {v}"))
}

/// The count of accessor `i`.
fn accessor_count(doc: &Value, i: &Value) -> Result<usize, String> {
    let i = index(i, "accessor reference")?;
    let acc = array(doc, "accessors")
        .get(i)
        .ok_or_else(|| format!("accessor {i} does not exist"))?;
    acc.get("count")
        .and_then(Value::as_u64)
        .map(|c| c as usize)
        .ok_or_else(|| format!("accessor {i} has no count"))
}

/// Triangles one primitive draws.
pub fn primitive_triangles(doc: &Value, prim: &Value) -> Result<usize, String> {
    let mode = match prim.get("mode") {
        None => 4,
        Some(m) => m
            .as_u64()
            .ok_or_else(|| format!("mode is not an integer: {m}"))?,
    };
    let Some(position) = prim.pointer("/attributes/POSITION") else {
        return Ok(0);
    };
    let n = match prim.get("indices") {
        Some(i) => accessor_count(doc, i)?,
        None => accessor_count(doc, position)?,
    };
    Ok(match mode {
        4 => n / 3,
        5 | 6 => n.saturating_sub(2),
        _ => 0,
    })
}

/// How many times a node draws its mesh: 1, or its EXT_mesh_gpu_instancing instance count.
pub fn instance_count(doc: &Value, node: &Value) -> Result<usize, String> {
    let Some(attrs) = node
        .pointer("/extensions/EXT_mesh_gpu_instancing/attributes")
        .and_then(Value::as_object)
    else {
        return Ok(1);
    };
    let mut n = 0;
    for a in attrs.values() {
        n = n.max(accessor_count(doc, a)?);
    }
    Ok(n)
}

/// Counts what scene `scene` (or the default: `scene`, else 0) of a parsed document draws.
/// A file without scenes draws nothing; a scene without `nodes` draws nothing.
pub fn count_json(doc: &Value, scene: Option<usize>) -> Result<Count, String> {
    let scenes = array(doc, "scenes");
    let chosen = match (scene, doc.get("scene")) {
        (Some(s), _) => s,
        (None, Some(s)) => index(s, "scene")?,
        (None, None) => 0,
    };
    let mut count = Count::default();
    let Some(sc) = scenes.get(chosen) else {
        if scene.is_none() && doc.get("scene").is_none() {
            return Ok(count);
        }
        return Err(format!("scene {chosen} does not exist"));
    };
    let nodes = array(doc, "nodes");
    let meshes = array(doc, "meshes");
    // Depth-first with the path kept, to refuse cycles instead of looping.
    fn walk(
        doc: &Value,
        nodes: &[Value],
        meshes: &[Value],
        n: usize,
        path: &mut Vec<usize>,
        count: &mut Count,
    ) -> Result<(), String> {
        if path.contains(&n) {
            return Err(format!("node cycle through node {n}"));
        }
        let node = nodes
            .get(n)
            .ok_or_else(|| format!("node {n} does not exist"))?;
        if node.get("camera").is_some() {
            count.camera_nodes.insert(n);
        }
        if let Some(m) = node.get("mesh") {
            let m = index(m, "mesh reference")?;
            let mesh = meshes
                .get(m)
                .ok_or_else(|| format!("mesh {m} does not exist"))?;
            let copies = instance_count(doc, node)?;
            for prim in array(mesh, "primitives") {
                let t = primitive_triangles(doc, prim)?;
                if t > 0 && copies > 0 {
                    count.triangles += t * copies;
                    count.instances += copies;
                    count.meshes.insert(m);
                }
            }
        }
        path.push(n);
        for c in array(node, "children") {
            walk(doc, nodes, meshes, index(c, "child")?, path, count)?;
        }
        path.pop();
        Ok(())
    }
    for root in array(sc, "nodes") {
        walk(
            doc,
            nodes,
            meshes,
            index(root, "scene node")?,
            &mut Vec::new(),
            &mut count,
        )?;
    }
    Ok(count)
}
