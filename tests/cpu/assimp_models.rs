//! The loader against real-world glTF files: Debian's assimp-testmodels package
//! (/usr/share/assimp/models/glTF2/, installed by `scripts/setup-lavapipe.sh --test-models`).
//!
//! Every `.gltf`/`.glb` under that folder must appear in [`EXPECTATIONS`], and every entry must
//! exist, so a new package version cannot slip files past the test. Files that should load are
//! checked three ways: the loader's triangle count, the independent counter's
//! (tests/common/gltf_count.rs), and the count written in the table must agree. Broken ones
//! must fail with the named error variant, and the message must name the file.
//!
//! Each classification below was made by reading the file (they are JSON, or GLB with a JSON
//! chunk); the comment on each entry says what decided it.

use crate::common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use common::errors::{self, Fail};
use common::gltf_count;
use glam::DVec3;
use tuvcast::{load, GltfProjection, LoadOptions};

const ROOT: &str = "/usr/share/assimp/models/glTF2";

#[derive(Clone, Copy, Debug)]
enum Expect {
    /// Loads, and draws this many triangles.
    Loads(usize),
    /// Fails with this error.
    Fails(Fail),
}
use Expect::{Fails, Loads};

/// Path under [`ROOT`] → expected outcome.
const EXPECTATIONS: &[(&str, Expect)] = &[
    // 29 meshes, 82 nodes, one 1.8 MB GLB binary chunk; plain COLLADA2GLTF output.
    (
        "2CylinderEngine-glTF-Binary/2CylinderEngine.glb",
        Loads(121_496),
    ),
    // Some NORMALs are zero or not unit length; positions and indices are fine, and tuvcast
    // reads no normals.
    ("BoxBadNormals-glTF-Binary/BoxBadNormals.glb", Loads(12)),
    // Two TEXCOORD sets and a texture; geometry is a plain box.
    ("BoxTexcoords-glTF/boxTexcoords.gltf", Loads(12)),
    ("BoxTextured-glTF-Binary/BoxTextured.glb", Loads(12)),
    // Buffer as a base64 data URI.
    ("BoxTextured-glTF-Embedded/BoxTextured.gltf", Loads(12)),
    // KHR_materials_pbrSpecularGlossiness is in extensionsUsed only: a material extension that
    // may be ignored.
    (
        "BoxTextured-glTF-pbrSpecularGlossiness/BoxTextured.gltf",
        Loads(12),
    ),
    // KHR_technique_webgl is in extensionsRequired. It only describes shading, but it is not a
    // ratified extension and tuvcast does not know it; a required extension that a loader does
    // not implement must be refused, by name.
    (
        "BoxTextured-glTF-techniqueWebGL/BoxTextured.gltf",
        Fails(Fail::Unsupported("KHR_technique_webgl")),
    ),
    ("BoxTextured-glTF/BoxTextured.gltf", Loads(12)),
    // POSITION (accessor 2) holds ±inf in every x component, with no min/max: non-finite
    // positions.
    (
        "BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb",
        Fails(Fail::BadScene),
    ),
    // KHR_materials_clearcoat in extensionsUsed only; 27 meshes.
    ("ClearCoat-glTF/ClearCoatTest.gltf", Loads(37_116)),
    // Not broken for tuvcast. The "incorrect vertex arrays" are counts that do not fit the
    // mode: 35 vertices (non-indexed) and 35 indices as TRIANGLES, which the spec only warns
    // about: 11 triangles each, the last 2 corners ignored; and line meshes. Drawn: Cube 12 +
    // TruncatedCube 11 + IndexedCube 12 + TruncatedIndexedCube 11 = 46. The file does break a
    // rule elsewhere: bufferViews 2-4 (NORMAL, TANGENT, TEXCOORD_0 data) end at bytes 936,
    // 1512 and 1800 of a 514-byte buffer; but no accessor that a drawn primitive uses reads
    // them, and tuvcast checks what it reads (as it ignores meshes outside the scene).
    ("IncorrectVertexArrays/Cube.gltf", Loads(46)),
    // Every index is 65535 (also the forbidden primitive-restart value) for 24 vertices.
    (
        "IndexOutOfRange/AllIndicesOutOfRange.gltf",
        Fails(Fail::BadScene),
    ),
    // The first index is 255, for 24 vertices.
    (
        "IndexOutOfRange/IndexOutOfRange.gltf",
        Fails(Fail::BadScene),
    ),
    // BoxTextured0.bin is not in the folder.
    ("MissingBin/BoxTextured.gltf", Fails(Fail::Buffer)),
    // Node 0 → node 1 → node 0.
    ("RecursiveNodes/RecursiveNodes.gltf", Fails(Fail::BadScene)),
    // "scene": "hello" is not an index (its .bin is missing too, but the JSON fails first).
    (
        "SchemaFailures/sceneWrongType.gltf",
        Fails(Fail::InvalidGltf),
    ),
    // "scene": 0 with no `scenes` array: a reference to a scene that does not exist.
    ("TestNoRootNode/NoScene.gltf", Fails(Fail::InvalidGltf)),
    // A scene without `nodes`: valid (the field is optional), draws nothing. The gltf crate's
    // serde model rejects it; tuvcast must not.
    ("TestNoRootNode/SceneWithoutNodes.gltf", Loads(0)),
    // No `scene` field: scene 0. A perspective and an orthographic camera (checked below).
    ("cameras/Cameras.gltf", Loads(2)),
    // KHR_draco_mesh_compression in extensionsRequired.
    (
        "draco/2CylinderEngine.gltf",
        Fails(Fail::Unsupported("KHR_draco_mesh_compression")),
    ),
    // glTF-Asset-Generator Mesh_PrimitiveMode: 00-03 and 07-10 are POINTS, LINES, LINE_LOOP and
    // LINE_STRIP (skipped: 0 triangles); 04/11 TRIANGLE_STRIP, 05/12 TRIANGLE_FAN and
    // 06/13/14/15 TRIANGLES, all a 2-triangle quad (06 without `mode`; 13-15 with UNSIGNED_INT,
    // UNSIGNED_BYTE and UNSIGNED_SHORT indices).
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_00.gltf",
        Loads(0),
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_01.gltf",
        Loads(0),
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_02.gltf",
        Loads(0),
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_03.gltf",
        Loads(0),
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_04.gltf",
        Loads(2),
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_05.gltf",
        Loads(2),
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_06.gltf",
        Loads(2),
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_07.gltf",
        Loads(0),
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_08.gltf",
        Loads(0),
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_09.gltf",
        Loads(0),
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_10.gltf",
        Loads(0),
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_11.gltf",
        Loads(2),
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_12.gltf",
        Loads(2),
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_13.gltf",
        Loads(2),
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_14.gltf",
        Loads(2),
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_15.gltf",
        Loads(2),
    ),
    // Morph targets and animation: the base positions are drawn.
    (
        "glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf",
        Loads(12),
    ),
    // Materials point at TEXCOORD sets some primitives lack (the assimp crash); geometry is fine.
    ("issue_3269/texcoord_crash.gltf", Loads(10)),
    // Skin, joints and animation, four data-URI buffers with application/gltf-buffer; no
    // `scene` field: scene 0.
    ("simple_skin/simple_skin.gltf", Loads(8)),
    // KHR_texture_transform in extensionsUsed only; one mesh drawn by several nodes.
    ("textureTransform/TextureTransformTest.gltf", Loads(24)),
    // wrongTypes: each breaks the core schema with a value of the wrong JSON type.
    // `primitives` is an object, not an array.
    ("wrongTypes/badArray.gltf", Fails(Fail::InvalidGltf)),
    // textureInfo.extensions.KHR_texture_transform is a string; the core schema requires every
    // value of an `extensions` object to be an object (extension.schema.json), but the error is
    // in a material, which a ray caster never reads (issue 10: errors in unread parts do not
    // refuse a file). The box itself is intact.
    ("wrongTypes/badExtension.gltf", Loads(12)),
    // normalTexture.scale is a string (and normalTexture has no `index`): in a material, unread.
    ("wrongTypes/badNumber.gltf", Loads(12)),
    // pbrMetallicRoughness is an array: in a material, unread.
    ("wrongTypes/badObject.gltf", Loads(12)),
    // scenes[0].name is the number 42.
    ("wrongTypes/badString.gltf", Fails(Fail::InvalidGltf)),
    // baseColorTexture.index is -1: in a material, unread.
    ("wrongTypes/badUint.gltf", Loads(12)),
];

fn root() -> &'static Path {
    let root = Path::new(ROOT);
    assert!(
        root.is_dir(),
        "{ROOT} is missing: install the assimp test models with \
         `sudo scripts/setup-lavapipe.sh --test-models` (Debian package assimp-testmodels)"
    );
    root
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let p = e.unwrap().path();
        if p.is_dir() {
            walk(&p, out);
        } else if matches!(
            p.extension().and_then(|e| e.to_str()),
            Some("gltf") | Some("glb")
        ) {
            out.push(p);
        }
    }
}

#[test]
fn every_model_is_classified() {
    let root = root();
    let mut files = Vec::new();
    walk(root, &mut files);
    let found: BTreeSet<String> = files
        .iter()
        .map(|p| p.strip_prefix(root).unwrap().to_string_lossy().into_owned())
        .collect();
    let listed: BTreeSet<String> = EXPECTATIONS.iter().map(|(p, _)| p.to_string()).collect();
    let unlisted: Vec<_> = found.difference(&listed).collect();
    let absent: Vec<_> = listed.difference(&found).collect();
    assert!(
        unlisted.is_empty() && absent.is_empty(),
        "files without an expectation: {unlisted:?}; expectations without a file: {absent:?}"
    );
}

#[test]
fn models_load_or_fail_as_expected() {
    let root = root();
    let mut failures = Vec::new();
    for &(rel, expect) in EXPECTATIONS {
        let path = root.join(rel);
        if !path.exists() {
            continue; // reported by every_model_is_classified
        }
        let result = load(&path, &LoadOptions::default());
        match (expect, result) {
            (Loads(tris), Ok(scene)) => {
                let counted = match gltf_count::count_file(&path) {
                    Ok(c) => c.triangles,
                    Err(e) => {
                        failures.push(format!("{rel}: the counter failed: {e}"));
                        continue;
                    }
                };
                if counted != tris {
                    failures.push(format!(
                        "{rel}: the independent counter says {counted}, the table {tris}"
                    ));
                }
                if scene.triangle_count() != counted {
                    failures.push(format!(
                        "{rel}: loader draws {} triangles, the counter {counted}",
                        scene.triangle_count()
                    ));
                }
            }
            (Loads(_), Err(e)) => failures.push(format!(
                "{rel}: expected to load, failed with {}: {e}",
                errors::kind(&e)
            )),
            (Fails(want), Ok(scene)) => failures.push(format!(
                "{rel}: expected {want:?}, but it loaded ({} triangles)",
                scene.triangle_count()
            )),
            (Fails(want), Err(e)) => {
                if let Err(msg) = errors::check(&path, &e, want) {
                    failures.push(msg);
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} models:\n{}",
        failures.len(),
        EXPECTATIONS.len(),
        failures.join("\n")
    );
}

#[test]
fn assimp_cameras_are_read() {
    let path = root().join("cameras/Cameras.gltf");
    let scene = load(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.cameras().len(), 2);
    let (p, o) = (&scene.cameras()[0], &scene.cameras()[1]);
    assert_eq!((p.camera, p.node, o.camera, o.node), (0, 1, 1, 2));
    assert_eq!(
        p.projection,
        GltfProjection::Perspective {
            yfov: 0.7f32 as f64,
            aspect_ratio: Some(1.0)
        }
    );
    assert_eq!(
        o.projection,
        GltfProjection::Orthographic {
            xmag: 1.0,
            ymag: 1.0
        }
    );
    for c in [p, o] {
        assert_eq!(
            c.name, None,
            "neither the cameras nor their nodes are named"
        );
        let eye = c.cam_to_world.w_axis.truncate();
        assert!(
            (eye - DVec3::new(0.5, 0.5, 3.0)).abs().max_element() < 1e-9,
            "{eye}"
        );
    }
}
