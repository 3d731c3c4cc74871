//! The checks on a parsed document that the `gltf` crate leaves out or gets wrong: extension
//! bodies that are not objects, attribute accessor indices its validator would index unchecked,
//! and its own validator run with the reports this loader deliberately accepts dropped: those
//! about accessors and buffer views that no primitive or instancing attribute reads, and the
//! few where the crate is stricter than the spec.

use std::collections::{BTreeSet, HashMap};
use std::path::Path;

use ::gltf::json::{self, validation::Checked};

use super::instancing::{self, Attributes};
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
/// are), less those this loader accepts (see the module docs).
pub(super) fn schema(
    root: &json::Root,
    name: &Path,
    instanced: &HashMap<usize, Attributes>,
) -> Result<()> {
    use json::validation::Validate;
    let read = Read::of(root, instanced);
    let mut errors = Vec::new();
    root.validate(root, json::Path::new, &mut |path, error| {
        let p = path().to_string();
        let allowed = match error {
            // Required extensions are judged by `extensions::check_required`.
            json::validation::Error::Unsupported => p.starts_with("extensionsRequired"),
            // The spec requires POSITION min/max, but bounds are computed here from the data,
            // and many exporters omit them. An accessor without a buffer view (and without
            // sparse) is all zeros in the spec; the crate wants a view or sparse storage.
            // POSITION itself is optional in the spec: a primitive the scene draws without
            // one is refused by the loader, one in a mesh no node draws is never read.
            json::validation::Error::Missing => {
                (p.contains("POSITION") && (p.ends_with(".min") || p.ends_with(".max")))
                    || (p.starts_with("accessors[") && p.ends_with("].bufferView"))
                    || p.ends_with(".attributes[\"POSITION\"]")
            }
            _ => false,
        };
        if !allowed && read.reads(&p) {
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

/// The accessors and buffer views the load reads: those of every primitive's POSITION and
/// indices, and of every instancing attribute (over all meshes and nodes, not only the chosen
/// scene's: the validator runs before the scene is chosen).
struct Read {
    accessors: BTreeSet<usize>,
    views: BTreeSet<usize>,
}

impl Read {
    fn of(root: &json::Root, instanced: &HashMap<usize, Attributes>) -> Read {
        let mut accessors: BTreeSet<usize> = instancing::accessors(instanced).collect();
        for prim in root.meshes.iter().flat_map(|m| &m.primitives) {
            accessors.extend(prim.indices.map(|i| i.value()));
            accessors.extend(prim.attributes.values().map(|a| a.value()));
        }
        let mut views = BTreeSet::new();
        for acc in accessors.iter().filter_map(|&a| root.accessors.get(a)) {
            views.extend(acc.buffer_view.map(|v| v.value()));
            if let Some(s) = &acc.sparse {
                views.insert(s.indices.buffer_view.value());
                views.insert(s.values.buffer_view.value());
            }
        }
        Read { accessors, views }
    }

    /// False for a validator path under an accessor or buffer view that is not read.
    fn reads(&self, path: &str) -> bool {
        let under = |prefix: &str, set: &BTreeSet<usize>| {
            path.strip_prefix(prefix)
                .and_then(|rest| rest.split(']').next())
                .and_then(|i| i.parse::<usize>().ok())
                .map(|i| set.contains(&i))
        };
        under("accessors[", &self.accessors)
            .or_else(|| under("bufferViews[", &self.views))
            .unwrap_or(true)
    }
}
