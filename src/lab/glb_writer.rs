//! A small GLB (binary glTF 2.0) writer: one binary chunk of tightly packed accessors, and the
//! JSON the caller builds around them.
//!
//! The lab writes the scenes it generates (the instanced ones of [`super::instanced`]) so that
//! tests and peer scripts load them through the same `tuvcast::load` a user's file takes,
//! rather than handing the in-memory [`Scene`](crate::Scene) past the loader. It writes only
//! what the loader and the glTF validator need: f32 VEC3/VEC4 accessors (POSITION with its
//! required `min`/`max`) and u32 triangle indices, each in its own 4-byte-aligned buffer view.

use serde_json::{json, Value};

/// glTF's component type for f32 (5126) and u32 (5125).
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;
/// Buffer view targets: vertex attributes and indices.
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;

/// Little-endian bytes of f32 components, as glTF stores them.
fn le_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|c| c.to_le_bytes()).collect()
}

/// `g` as a GLB of one node called `name` drawing one mesh of one primitive.
pub fn mesh_glb(g: &crate::Geometry, name: &str) -> Vec<u8> {
    let mut w = GlbWriter::new();
    let pos: Vec<[f32; 3]> = g.positions.iter().map(|p| p.to_array()).collect();
    let p = w.positions(&pos);
    let i = w.indices(&g.triangles);
    let doc = json!({
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0, "name": name }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": p }, "indices": i }] }],
    });
    w.finish(doc)
}

/// Accumulates accessors into one binary buffer; [`GlbWriter::finish`] packs the container.
#[derive(Debug, Default)]
pub struct GlbWriter {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl GlbWriter {
    pub fn new() -> GlbWriter {
        GlbWriter::default()
    }

    /// Vertex positions: an f32 VEC3 accessor with the `min`/`max` the spec requires of
    /// POSITION. Returns its accessor index.
    pub fn positions(&mut self, v: &[[f32; 3]]) -> usize {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in v {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let bounds = json!({ "min": lo, "max": hi });
        let bytes = le_bytes(v.as_flattened());
        self.push(&bytes, (v.len(), FLOAT, "VEC3"), Some(ARRAY_BUFFER), bounds)
    }

    /// An f32 VEC3 accessor with no target (EXT_mesh_gpu_instancing's TRANSLATION, SCALE).
    pub fn vec3(&mut self, v: &[[f32; 3]]) -> usize {
        let bytes = le_bytes(v.as_flattened());
        self.push(&bytes, (v.len(), FLOAT, "VEC3"), None, json!({}))
    }

    /// An f32 VEC4 accessor with no target (EXT_mesh_gpu_instancing's ROTATION, x y z w).
    pub fn vec4(&mut self, v: &[[f32; 4]]) -> usize {
        let bytes = le_bytes(v.as_flattened());
        self.push(&bytes, (v.len(), FLOAT, "VEC4"), None, json!({}))
    }

    /// Triangle indices as a u32 SCALAR accessor (three per triangle).
    pub fn indices(&mut self, t: &[[u32; 3]]) -> usize {
        let flat = t.as_flattened();
        let bytes: Vec<u8> = flat.iter().flat_map(|i| i.to_le_bytes()).collect();
        let element = (flat.len(), UNSIGNED_INT, "SCALAR");
        self.push(&bytes, element, Some(ELEMENT_ARRAY_BUFFER), json!({}))
    }

    /// Appends `bytes` (`count` elements) in a buffer view of its own and its accessor.
    fn push(
        &mut self,
        bytes: &[u8],
        (count, component, ty): (usize, u32, &str),
        target: Option<u32>,
        extra: Value,
    ) -> usize {
        // Every component here is 4 bytes, so 4-byte alignment satisfies the spec's rule that
        // an accessor's offset be a multiple of its component size.
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.bin.resize(self.bin.len().next_multiple_of(4), 0);
        let mut view = json!({ "buffer": 0, "byteOffset": offset, "byteLength": bytes.len() });
        if let Some(t) = target {
            view["target"] = json!(t);
        }
        self.views.push(view);
        let mut acc = json!({
            "bufferView": self.views.len() - 1,
            "componentType": component,
            "count": count,
            "type": ty,
        });
        if let (Some(a), Value::Object(e)) = (acc.as_object_mut(), extra) {
            a.extend(e);
        }
        self.accessors.push(acc);
        self.accessors.len() - 1
    }

    /// The GLB container: `doc` (scenes, nodes, meshes, ... referring to the accessors by the
    /// indices the calls above returned) with `asset`, `buffers`, `bufferViews` and
    /// `accessors` filled in, as the JSON chunk, then the binary chunk.
    pub fn finish(self, mut doc: Value) -> Vec<u8> {
        doc["asset"] = json!({ "version": "2.0", "generator": "tuvcast lab" });
        doc["buffers"] = json!([{ "byteLength": self.bin.len() }]);
        doc["bufferViews"] = Value::Array(self.views);
        doc["accessors"] = Value::Array(self.accessors);
        let mut js = serde_json::to_vec(&doc).expect("a serde_json::Value always serialises");
        // The JSON chunk pads with spaces, the binary one with zeros (glTF 2.0, GLB chunks).
        js.resize(js.len().next_multiple_of(4), b' ');
        let mut bin = self.bin;
        bin.resize(bin.len().next_multiple_of(4), 0);
        let total = 12 + 8 + js.len() + 8 + bin.len();
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        for (chunk, kind) in [(&js, b"JSON"), (&bin, b"BIN\0")] {
            out.extend_from_slice(&(chunk.len() as u32).to_le_bytes());
            out.extend_from_slice(kind);
            out.extend_from_slice(chunk);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_written_triangle_loads_back() {
        let mut w = GlbWriter::new();
        let p = w.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0]]);
        let i = w.indices(&[[0, 1, 2]]);
        let doc = json!({
            "scene": 0,
            "scenes": [{ "nodes": [0] }],
            "nodes": [{ "mesh": 0, "translation": [0.0, 0.0, 5.0] }],
            "meshes": [{ "primitives": [{ "attributes": { "POSITION": p }, "indices": i }] }],
        });
        let glb = w.finish(doc);
        assert_eq!(glb.len() % 4, 0);
        let opts = crate::LoadOptions::default();
        let scene = crate::load_slice(&glb, None, "t.glb".as_ref(), &opts).unwrap();
        let g = scene.geometry();
        assert_eq!(g.triangles, vec![[0, 1, 2]]);
        assert_eq!(g.triangle(0)[2], glam::Vec3::new(0.0, 2.0, 5.0));
    }
}
