//! Bytes → the `gltf` crate's validated document model: the GLB container, a cheap token count
//! before parsing, and the fix-ups and gates that run on the loose JSON before it is typed.
//!
//! Two deviations from `gltf::Gltf::from_slice`, both where the crate is stricter than the spec:
//! a scene without `nodes` gets an empty list before typed parsing (the field is optional in
//! the schema, but required by the crate's serde model), and the validator's "unsupported"
//! report for a required KHR_mesh_quantization is dropped, since this loader implements it (see
//! [`validate`](super::validate)). Every other validation error is kept. Required extensions
//! outside [`SUPPORTED_REQUIRED`] are refused by name.

use std::borrow::Cow;
use std::path::Path;

use ::gltf::json;

use super::{invalid, validate, within, Limits};
use crate::error::{Error, Result};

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

/// Parses JSON (or GLB) into the crate's document model and validates it. Returns the document
/// and the GLB binary chunk, if there is one.
pub(super) fn parse(
    bytes: &[u8],
    name: &Path,
    limits: &Limits,
) -> Result<(json::Root, Option<Vec<u8>>)> {
    let Container {
        json: json_bytes,
        bin: blob,
    } = unwrap_container(bytes, name)?;
    within(
        name,
        "JSON structural token count",
        json_tokens(&json_bytes),
        limits.max_json_tokens,
    )?;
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
    validate::extension_objects(&value, name)?;
    let root: json::Root =
        serde_json::from_value(value).map_err(|e| invalid(name, format!("schema: {e}")))?;
    validate::attribute_accessors(&root, name)?;
    validate::schema(&root, name)?;
    Ok((root, blob))
}

/// A file's JSON text, and its GLB binary chunk where it is GLB.
struct Container<'b> {
    json: Cow<'b, [u8]>,
    bin: Option<Vec<u8>>,
}

/// Splits a GLB file into its chunks; any other file is all JSON.
fn unwrap_container<'b>(bytes: &'b [u8], name: &Path) -> Result<Container<'b>> {
    if !bytes.starts_with(b"glTF") {
        return Ok(Container {
            json: Cow::Borrowed(bytes),
            bin: None,
        });
    }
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
    let glb = ::gltf::binary::Glb::from_slice(bytes)
        .map_err(|e| invalid(name, format!("bad GLB container: {e}")))?;
    Ok(Container {
        json: Cow::Owned(glb.json.into_owned()),
        bin: glb.bin.map(|b| b.into_owned()),
    })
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_inside_strings_do_not_count() {
        assert_eq!(json_tokens(br#"{"a":[1,2],"b":"{[,:\"]}"}"#), 6);
    }
}
