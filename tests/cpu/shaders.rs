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
    assert!(modules.len() >= 2);
    for (label, src) in &modules {
        let module = parse(label, src);
        Validator::new(ValidationFlags::all(), Capabilities::all())
            .validate(&module)
            .unwrap_or_else(|e| panic!("{label}: {}", e.emit_to_string(src)));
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
