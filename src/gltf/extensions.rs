//! Which required extensions a file may have: the spec says a loader must refuse a file whose
//! `extensionsRequired` names an extension it does not support, but a ray caster reads only
//! geometry, so an extension that changes nothing it reads is "supported" by ignoring it.
//!
//! Three kinds: those that change geometry and are implemented here ([`IMPLEMENTED`]), those
//! known not to change which triangles are drawn or where ([`NOT_GEOMETRY`]: accepted, with one
//! info line per file), and every other one, refused by name: the known geometry extensions
//! this loader does not implement (Draco, meshopt, node visibility, ...) and unknown ones,
//! which may change anything.

use std::path::Path;

use crate::error::{Error, Result};

/// Required extensions that change geometry and that this loader implements.
const IMPLEMENTED: &[&str] = &["KHR_mesh_quantization", "EXT_mesh_gpu_instancing"];

/// Ratified or widely used extensions that touch only materials, textures, lights, animation,
/// or metadata: none changes a vertex position, an index or the node hierarchy's transforms.
const NOT_GEOMETRY: &[&str] = &[
    "KHR_animation_pointer",
    "KHR_lights_punctual",
    "KHR_materials_anisotropy",
    "KHR_materials_clearcoat",
    "KHR_materials_diffuse_transmission",
    "KHR_materials_dispersion",
    "KHR_materials_emissive_strength",
    "KHR_materials_ior",
    "KHR_materials_iridescence",
    "KHR_materials_pbrSpecularGlossiness",
    "KHR_materials_sheen",
    "KHR_materials_specular",
    "KHR_materials_transmission",
    "KHR_materials_unlit",
    "KHR_materials_variants",
    "KHR_materials_volume",
    "KHR_texture_basisu",
    "KHR_texture_transform",
    "KHR_xmp",
    "KHR_xmp_json_ld",
    "EXT_lights_image_based",
    "EXT_texture_avif",
    "EXT_texture_webp",
    "MSFT_packing_normalRoughnessMetallic",
    "MSFT_packing_occlusionRoughnessMetallic",
    "MSFT_texture_dds",
];

/// Refuses the first required extension that is neither implemented nor known to leave
/// geometry alone; logs one line naming the ignored ones.
pub(super) fn check_required(doc: &serde_json::Value, name: &Path) -> Result<()> {
    let Some(req) = doc.get("extensionsRequired").and_then(|r| r.as_array()) else {
        return Ok(());
    };
    let mut ignored = Vec::new();
    for ext in req.iter().filter_map(|e| e.as_str()) {
        if NOT_GEOMETRY.contains(&ext) {
            ignored.push(ext);
        } else if !IMPLEMENTED.contains(&ext) {
            return Err(Error::UnsupportedExtension {
                path: name.to_path_buf(),
                extension: ext.to_string(),
            });
        }
    }
    if !ignored.is_empty() {
        log::info!(
            "{}: required extension(s) {} ignored: they do not change geometry",
            name.display(),
            ignored.join(", ")
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn required(exts: &[&str]) -> Result<()> {
        check_required(
            &serde_json::json!({ "extensionsRequired": exts }),
            Path::new("t.gltf"),
        )
    }

    #[test]
    fn only_extensions_that_leave_geometry_alone_or_are_implemented_pass() {
        assert!(required(&["KHR_materials_unlit", "KHR_texture_transform"]).is_ok());
        assert!(required(&["KHR_mesh_quantization", "EXT_mesh_gpu_instancing"]).is_ok());
        for refused in [
            "KHR_draco_mesh_compression",
            "EXT_meshopt_compression",
            "KHR_node_visibility",
            "VENDOR_unknown",
        ] {
            match required(&["KHR_materials_unlit", refused]) {
                Err(Error::UnsupportedExtension { extension, .. }) => {
                    assert_eq!(extension, refused)
                }
                other => panic!("{refused}: {other:?}"),
            }
        }
    }
}
