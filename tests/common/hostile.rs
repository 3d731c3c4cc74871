//! Small hand-built glTF documents for the hostile-input tests.

use base64::Engine as _;
use serde_json::{json, Value};

pub fn data_uri(bytes: &[u8]) -> String {
    format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    )
}

pub fn f32_bytes(v: &[[f32; 3]]) -> Vec<u8> {
    v.iter().flatten().flat_map(|c| c.to_le_bytes()).collect()
}

/// One triangle: buffer 0 (a data URI) holds three float positions; accessor 0 is POSITION.
pub fn triangle() -> Value {
    let bin = f32_bytes(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 } }] }],
        "accessors": [{ "bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3" }],
        "bufferViews": [{ "buffer": 0, "byteLength": bin.len() }],
        "buffers": [{ "byteLength": bin.len(), "uri": data_uri(&bin) }],
    })
}

/// The triangle, with its buffer in an external file `uri` instead of a data URI.
pub fn triangle_external(uri: &str) -> Value {
    let mut d = triangle();
    d["buffers"][0]["uri"] = json!(uri);
    d
}

pub fn triangle_bin() -> Vec<u8> {
    f32_bytes(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
}

pub fn bytes(doc: &Value) -> Vec<u8> {
    serde_json::to_vec(doc).unwrap()
}
