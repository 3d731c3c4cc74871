//! The checks on a parsed document that the `gltf` crate leaves out or gets wrong: extension
//! bodies that are not objects, attribute accessor indices its validator would index unchecked,
//! and its own validator run with the reports this loader deliberately accepts dropped.

use std::path::Path;

use ::gltf::json::{self, validation::Checked};

use super::invalid;
use crate::error::Result;

/// The core schema requires every value of an `extensions` object to be a JSON object, known
/// extension or not; the crate keeps unknown ones as loose values, so this is checked here.
pub(super) fn extension_objects(v: &serde_json::Value, name: &Path) -> Result<()> {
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
pub(super) fn attribute_accessors(root: &json::Root, name: &Path) -> Result<()> {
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

/// Runs the crate's validator and fails with the first five reports (and how many more there
/// are), less the two kinds this loader accepts.
pub(super) fn schema(root: &json::Root, name: &Path) -> Result<()> {
    use json::validation::Validate;
    let mut errors = Vec::new();
    root.validate(root, json::Path::new, &mut |path, error| {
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
    if errors.is_empty() {
        return Ok(());
    }
    let n = errors.len();
    errors.truncate(5);
    let more = if n > 5 {
        format!(" (and {} more)", n - 5)
    } else {
        String::new()
    };
    Err(invalid(name, format!("{}{more}", errors.join("; "))))
}
