//! Bytes → the `gltf` crate's validated document model: the GLB container, a cheap token count
//! before parsing, and the fix-ups and gates that run on the loose JSON before it is typed.
//!
//! Deviations from `gltf::Gltf::from_slice`, all where the crate is stricter than the spec or
//! looks at what a ray caster never reads: required extensions are judged by
//! [`extensions`](super::extensions); EXT_mesh_gpu_instancing is read from the loose JSON
//! ([`instancing`](super::instancing)); what the load never reads is pruned before typed
//! parsing ([`unread`](super::unread)); a scene without `nodes` gets an empty list (the field is
//! optional in the schema, but required by the crate's serde model); and the validator's
//! reports on parts that are not read are dropped ([`validate`](super::validate)). A file whose
//! `asset.minVersion` is above 2.0 is refused, as the spec asks of a 2.0 loader.

use std::borrow::Cow;
use std::collections::HashMap;
use std::path::Path;

use ::gltf::json;

use super::{extensions, instancing, invalid, unread, validate, within, Limits};
use crate::error::Result;

/// A parsed, validated document and what the load needs beside it.
pub(super) struct Document {
    pub root: json::Root,
    /// The GLB binary chunk, where the file is GLB and has one.
    pub blob: Option<Vec<u8>>,
    /// EXT_mesh_gpu_instancing attributes, by node.
    pub instancing: HashMap<usize, instancing::Attributes>,
}

/// Parses JSON (or GLB) into the crate's document model, less what is never read, and
/// validates it.
pub(super) fn parse(bytes: &[u8], name: &Path, limits: &Limits) -> Result<Document> {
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
    let min_version = value
        .pointer("/asset/minVersion")
        .and_then(|v| v.as_str())
        .unwrap_or("2.0");
    if !matches!(
        min_version.split_once('.'),
        Some(("2", "0")) | Some(("1" | "0", _))
    ) {
        return Err(invalid(
            name,
            format!("asset.minVersion is {min_version:?}; this loader implements glTF 2.0"),
        ));
    }
    extensions::check_required(&value, name)?;
    let instancing = instancing::attributes(&value, name)?;
    unread::prune(&mut value);
    integral_floats_as_integers(&mut value);
    validate::extension_objects(&value, name)?;
    let root: json::Root =
        serde_json::from_value(value).map_err(|e| invalid(name, format!("schema: {e}")))?;
    validate::attribute_accessors(&root, name)?;
    validate::schema(&root, name, &instancing)?;
    Ok(Document {
        root,
        blob,
        instancing,
    })
}

/// JSON has one number type, so `1.0` and `1e0` are valid spellings of an index or a count
/// (the validator accepts them); the crate's serde model wants integers there. A float with an
/// integral value, exactly representable, is written as an integer; float fields read either.
fn integral_floats_as_integers(v: &mut serde_json::Value) {
    use serde_json::Value;
    let mut stack = vec![v];
    while let Some(v) = stack.pop() {
        match v {
            Value::Number(n) if n.is_f64() => {
                let f = n.as_f64().unwrap_or(f64::NAN);
                if f.fract() == 0.0 && f.abs() <= (1u64 << 53) as f64 {
                    *v = if f >= 0.0 {
                        Value::from(f as u64)
                    } else {
                        Value::from(f as i64)
                    };
                }
            }
            Value::Array(items) => stack.extend(items.iter_mut()),
            Value::Object(map) => stack.extend(map.values_mut()),
            _ => {}
        }
    }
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
    // Bytes after the declared length are not part of the container (the validator warns of
    // them); the crate would try to read them as a chunk.
    let bytes = match declared {
        Some(n) if n < bytes.len() as u64 => &bytes[..n as usize],
        _ => bytes,
    };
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
