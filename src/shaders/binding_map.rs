//! The binding map of the cast passes (group 0) as data, so that the host's bind groups and
//! every composed module can be checked against one table (the tests below parse each module
//! with naga). See the module docs of [`crate::shaders`] for the table in prose.

/// The pass's parameters (uniform), declared by each entry point.
pub const PARAMS: u32 = 0;
/// Vertex positions (`vec4<f32>` each), from `scene_bindings.wgsl`.
pub const POSITIONS: u32 = 1;
/// Triangles (`vec4<u32>`: three indices and flags), from `scene_bindings.wgsl`.
pub const TRIANGLES: u32 = 2;
/// The pass's output (`read_write`), declared by each entry point.
pub const OUTPUT: u32 = 3;
/// The method's per-triangle data, from `scene_bindings.wgsl`.
pub const TRI_DATA: u32 = 4;
/// The input rays of `cast_rays` and `cast_count`.
pub const RAYS: u32 = 5;
/// The first of the BVH's bindings 6..=12 (`bvh_bindings.wgsl`, in the order of [`CAST`]).
pub const BVH_FIRST: u32 = 6;
/// The last of the BVH scene's split-array bindings.
pub const BVH_LAST: u32 = 12;
/// The escape indices of the BVH's nodes (`escapes`), for the stackless continuation.
pub const ESCAPES: u32 = 13;
/// The pass's resume state (`resume`, `read_write`): a BVH pass's own buffer.
pub const RESUME: u32 = 14;
/// A two-level scene's instances (`instances`, `tlas_bindings.wgsl`); a one-level BVH scene
/// binds a dummy that no module reads, so both share one layout.
pub const INSTANCES: u32 = 15;
/// The BVH's inline vertices past their first two bindings (`positions2`..`positions5`,
/// `bvh_bindings.wgsl`): three vertices per triangle need six bindings where the triangles
/// need two.
pub const MORE_POSITIONS: [u32; 4] = [16, 17, 18, 19];
/// An all-hits query's per-ray state (`carry`, `read_write`, `hits_common.wgsl`).
pub const QUERY_CARRY: u32 = 20;
/// A list fill's per-ray segment offsets (`offsets`, `hits_fill.wgsl`).
pub const LIST_OFFSETS: u32 = 21;
/// The scene's instance table for a list fill (`instance_first`, `hits_fill.wgsl`).
pub const LIST_INSTANCES: u32 = 22;
/// The 4-wide quantized nodes (`wide_nodes`, `wide_nodes1`, `wide_bindings.wgsl`), split over
/// two bindings; every BVH pass binds them, only the wide kernels declare them. After the
/// queries' own (20..=22), which a query's BVH layout holds beside these.
pub const WIDE_NODES: [u32; 2] = [23, 24];

/// Every binding of a cast module: the name its global has in every module, or `None` where
/// each entry point names its own (parameters and output).
pub const CAST: [(u32, Option<&str>); 25] = [
    (PARAMS, None),
    (POSITIONS, Some("positions")),
    (TRIANGLES, Some("triangles")),
    (OUTPUT, None),
    (TRI_DATA, Some("tri_data")),
    (RAYS, Some("rays")),
    (BVH_FIRST, Some("bvh")),
    (7, Some("tri_ids")),
    (8, Some("nodes")),
    (9, Some("nodes1")),
    (10, Some("nodes2")),
    (11, Some("triangles1")),
    (12, Some("positions1")),
    (ESCAPES, Some("escapes")),
    (RESUME, Some("resume")),
    (INSTANCES, Some("instances")),
    (MORE_POSITIONS[0], Some("positions2")),
    (MORE_POSITIONS[1], Some("positions3")),
    (MORE_POSITIONS[2], Some("positions4")),
    (MORE_POSITIONS[3], Some("positions5")),
    (QUERY_CARRY, Some("carry")),
    (LIST_OFFSETS, Some("offsets")),
    (LIST_INSTANCES, Some("instance_first")),
    (WIDE_NODES[0], Some("wide_nodes")),
    (WIDE_NODES[1], Some("wide_nodes1")),
];

/// The arm pass's bindings: the resume state, then the continuation's indirect arguments.
pub const RESUME_ARM: [(u32, &str); 2] = [(0, "resume"), (1, "resume_args")];

/// The list sort's bindings: parameters, the list, the offsets.
pub const HITS_SORT: [(u32, &str); 3] = [(0, "sparams"), (1, "list"), (2, "offsets")];

/// The resolve pass's bindings: parameters, the carried hits, the three textures, the scene's
/// instance table and the instance texture.
pub const RESOLVE: [(u32, &str); 7] = [
    (0, "params"),
    (1, "hits"),
    (2, "depth_out"),
    (3, "bary_out"),
    (4, "ids_out"),
    (5, "instance_first"),
    (6, "instance_out"),
];

/// The point queries' own bindings (src/gpu/points/, `point_common.wgsl`), past the cast map's:
/// the pseudo-normals, the scene's instance table and the two-level instances' world
/// transforms. The point modules also bind 0 (`pparams`), 3 (`point_out`) and 5 (`points`).
pub const PSEUDO_NORMALS: u32 = 20;
pub const POINT_INSTANCE_TABLE: u32 = 21;
pub const INSTANCE_WORLD: u32 = 22;
/// Every binding of a point module beyond the scene's (1, 2, 4 and, over a BVH, 6..=19).
pub const POINTS: [(u32, &str); 6] = [
    (PARAMS, "pparams"),
    (OUTPUT, "point_out"),
    (RAYS, "points"),
    (PSEUDO_NORMALS, "pseudo_normals"),
    (POINT_INSTANCE_TABLE, "point_instances"),
    (INSTANCE_WORLD, "inst_world"),
];

#[cfg(test)]
mod tests {
    use super::*;
    use naga::{AddressSpace, StorageAccess};

    /// (binding, name, address space) of every bound global, after checking that each is in
    /// group 0 and that no binding is declared twice.
    fn bindings(label: &str, src: &str) -> Vec<(u32, String, AddressSpace)> {
        let module = naga::front::wgsl::parse_str(src)
            .unwrap_or_else(|e| panic!("{label}: {}", e.emit_to_string(src)));
        let mut out: Vec<(u32, String, AddressSpace)> = Vec::new();
        for (_, var) in module.global_variables.iter() {
            let Some(rb) = &var.binding else { continue };
            let name = var.name.clone().unwrap_or_default();
            assert_eq!(rb.group, 0, "{label}: {name} in group {}", rb.group);
            if let Some((_, other, _)) = out.iter().find(|(b, _, _)| *b == rb.binding) {
                panic!(
                    "{label}: binding {} declared twice ({other}, {name})",
                    rb.binding
                );
            }
            out.push((rb.binding, name, var.space));
        }
        out.sort_by_key(|b| b.0);
        out
    }

    fn is_read_only_storage(space: AddressSpace) -> bool {
        matches!(space, AddressSpace::Storage { access } if !access.contains(StorageAccess::STORE))
    }

    /// A cast module's bindings follow [`CAST`]: names, uniform params, a read_write output,
    /// read-only inputs, and the sets each kind of pass needs.
    fn check_cast(label: &str, got: &[(u32, String, AddressSpace)]) {
        for (binding, name, space) in got {
            let Some((_, want)) = CAST.iter().find(|(b, _)| b == binding) else {
                panic!("{label}: binding {binding} ({name}) is not in the map");
            };
            if let Some(want) = want {
                assert_eq!(name, want, "{label}: binding {binding}");
            }
            match *binding {
                OUTPUT | RESUME | QUERY_CARRY => assert!(
                    matches!(space, AddressSpace::Storage { access } if access.contains(StorageAccess::STORE)),
                    "{label}: {name} must be read_write storage"
                ),
                PARAMS | BVH_FIRST => {
                    assert_eq!(*space, AddressSpace::Uniform, "{label}: {name}")
                }
                _ => assert!(
                    is_read_only_storage(*space),
                    "{label}: {name} must be read-only"
                ),
            }
        }
        let has = |b: u32| got.iter().any(|g| g.0 == b);
        for b in [PARAMS, POSITIONS, TRIANGLES, OUTPUT, TRI_DATA] {
            assert!(has(b), "{label}: binding {b} missing");
        }
        let entry = label.split('+').next().unwrap();
        let query = entry.starts_with("hits_");
        let wants_rays = query
            || matches!(
                entry,
                "cast_rays" | "cast_rays_bvh" | "cast_rays_tlas" | "cast_count"
            );
        assert_eq!(has(RAYS), wants_rays, "{label}: binding {RAYS}");
        let two_level = entry.contains("tlas");
        let wants_bvh = entry.contains("bvh") || two_level;
        for b in (BVH_FIRST..=RESUME).chain(MORE_POSITIONS) {
            assert_eq!(has(b), wants_bvh, "{label}: binding {b}");
        }
        assert_eq!(has(INSTANCES), two_level, "{label}: binding {INSTANCES}");
        assert_eq!(has(QUERY_CARRY), query, "{label}: binding {QUERY_CARRY}");
        let fill = entry.starts_with("hits_fill");
        assert_eq!(has(LIST_OFFSETS), fill, "{label}: binding {LIST_OFFSETS}");
        assert_eq!(
            has(LIST_INSTANCES),
            fill,
            "{label}: binding {LIST_INSTANCES}"
        );
        for b in WIDE_NODES {
            assert_eq!(has(b), entry.contains("wide"), "{label}: binding {b}");
        }
    }

    #[test]
    fn every_module_follows_the_binding_map() {
        let modules = crate::shaders::all_modules();
        for (label, src) in &modules {
            let got = bindings(label, src);
            match label.as_str() {
                // The two passes with their own small maps.
                "resolve" | "resume_arm" | "hits_sort" => {
                    let want: &[(u32, &str)] = match label.as_str() {
                        "resolve" => &RESOLVE,
                        "resume_arm" => &RESUME_ARM,
                        _ => &HITS_SORT,
                    };
                    let names: Vec<(u32, &str)> =
                        got.iter().map(|(b, n, _)| (*b, n.as_str())).collect();
                    assert_eq!(names, want, "{label}");
                }
                // Self-contained, for the ray-query bench; its own three bindings.
                "ray_query" => assert_eq!(got.len(), 3, "ray_query"),
                _ => check_cast(label, &got),
            }
        }
    }

    #[test]
    fn a_binding_declared_twice_is_caught() {
        let src = format!(
            "{}\n@group(0) @binding(2) var<storage, read> again: array<u32>;\n",
            crate::shaders::SCENE_BINDINGS
        );
        let caught = std::panic::catch_unwind(|| bindings("twice", &src));
        assert!(caught.is_err());
    }
    #[test]
    fn point_modules_follow_the_binding_map() {
        for (label, src) in crate::shaders::point_modules() {
            let got = bindings(&label, &src);
            let bvh = label.contains("bvh");
            for (b, name, _) in &got {
                let own = POINTS.iter().find(|(pb, _)| pb == b);
                let cast = CAST.iter().find(|(cb, _)| cb == b);
                match (own, cast) {
                    (Some((_, want)), _) => assert_eq!(name, want, "{label}: {b}"),
                    (None, Some((_, Some(want)))) => assert_eq!(name, want, "{label}: {b}"),
                    _ => panic!("{label}: binding {b} ({name}) is not in the map"),
                }
            }
            let has = |b: u32| got.iter().any(|g| g.0 == b);
            for (b, _) in POINTS {
                assert!(has(b), "{label}: binding {b} missing");
            }
            for b in (BVH_FIRST..=INSTANCES).chain(MORE_POSITIONS) {
                assert_eq!(has(b), bvh, "{label}: binding {b}");
            }
        }
    }
}
