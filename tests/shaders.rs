//! Every composed WGSL module parses and validates with naga (`ValidationFlags::all()`), and
//! the host structs match naga's layout of the WGSL structs (size and every field offset).

use naga::valid::{Capabilities, ValidationFlags, Validator};

fn parse(label: &str, src: &str) -> naga::Module {
    naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{label}: {}", e.emit_to_string(src)))
}

#[test]
fn every_shader_module_validates() {
    let modules = tuvcast::shaders::all_modules();
    // Seven per-method modules for each method, then resolve and ray_query.
    assert_eq!(modules.len(), 7 * tuvcast::Method::ALL.len() + 2);
    let mut labels: Vec<&str> = modules.iter().map(|(l, _)| l.as_str()).collect();
    labels.sort_unstable();
    labels.dedup();
    assert_eq!(labels.len(), modules.len(), "labels must be unique");
    for (label, src) in &modules {
        let module = parse(label, src);
        Validator::new(ValidationFlags::all(), Capabilities::all())
            .validate(&module)
            .unwrap_or_else(|e| panic!("{label}: {}", e.emit_to_string(src)));
        // The entry point the host asks for, by the name it uses.
        let entry = match label.split('+').next().unwrap() {
            "cast_brute" => "cast_primary",
            "cast_rays_bvh" => "cast_rays",
            "ray_query" => "cast_ray_query",
            other => other,
        };
        let names: Vec<&str> = module
            .entry_points
            .iter()
            .map(|e| e.name.as_str())
            .collect();
        assert_eq!(names, [entry], "{label}: entry points");
    }
}

fn wgsl_struct(module: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
    for (_, ty) in module.types.iter() {
        if ty.name.as_deref() == Some(name) {
            if let naga::TypeInner::Struct { members, span } = &ty.inner {
                return (
                    *span,
                    members
                        .iter()
                        .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                        .collect(),
                );
            }
        }
    }
    panic!("struct {name} not found in WGSL");
}

fn check(module: &naga::Module, name: &str, host_size: usize, host_fields: Vec<(&str, usize)>) {
    let (span, members) = wgsl_struct(module, name);
    assert_eq!(
        span as usize, host_size,
        "{name}: WGSL size {span} vs host {host_size}"
    );
    // Padding fields on the host side have no WGSL twin only if named with a leading '_'.
    let wgsl: Vec<(String, u32)> = members
        .into_iter()
        .filter(|(n, _)| !n.starts_with('_'))
        .collect();
    assert_eq!(
        wgsl.len(),
        host_fields.len(),
        "{name}: field count, WGSL {wgsl:?} vs host {host_fields:?}"
    );
    for ((wn, wo), (hn, ho)) in wgsl.iter().zip(&host_fields) {
        assert_eq!(wn, hn, "{name}: field order");
        assert_eq!(
            *wo as usize, *ho,
            "{name}.{wn}: WGSL offset {wo} vs host {ho}"
        );
    }
}

#[test]
fn host_structs_match_wgsl_layout() {
    use tuvcast::gpu::layout::*;
    let module = parse("common", &tuvcast::shaders::resolve_module());
    check(
        &module,
        "CastParams",
        std::mem::size_of::<CastParams>(),
        cast_params_fields(),
    );
    check(&module, "Hit", std::mem::size_of::<Hit>(), hit_fields());
}

#[test]
fn bvh_params_match_wgsl_layout() {
    use tuvcast::gpu::bvh_scene::{bvh_params_fields, BvhParams};
    let module = parse(
        "cast_bvh",
        &tuvcast::shaders::bvh_module(tuvcast::Method::Mt97),
    );
    check(
        &module,
        "BvhParams",
        std::mem::size_of::<BvhParams>(),
        bvh_params_fields(),
    );
    check(
        &module,
        "BvhNode",
        std::mem::size_of::<tuvcast::accel::BvhNode>(),
        vec![
            ("aabb_min", 0),
            ("index", 12),
            ("aabb_max", 16),
            ("count", 28),
        ],
    );
}
