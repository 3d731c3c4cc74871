//! Every composed WGSL module parses and validates with naga (`ValidationFlags::all()`), and
//! the host structs match naga's layout of the WGSL structs (size and every field offset).

use naga::valid::{Capabilities, ValidationFlags, Validator};

fn parse(label: &str, src: &str) -> naga::Module {
    naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{label}: {}", e.emit_to_string(src)))
}

#[test]
fn every_shader_module_validates() {
    let mut modules = tuvcast::shaders::all_modules();
    // Sixteen per-method modules for each method (five of them two-level) and nine all-hits
    // queries (three kinds over the list, one and two levels), then resolve, resume_arm,
    // hits_sort and ray_query.
    assert_eq!(modules.len(), 25 * tuvcast::Method::ALL.len() + 4);
    // The lab's candidates for the default (shaders/lab/), the same 25 modules each.
    let candidates = tuvcast::lab::candidates::all_modules();
    assert_eq!(
        candidates.len(),
        25 * tuvcast::lab::candidates::Candidate::ALL.len()
    );
    modules.extend(candidates);
    let mut labels: Vec<&str> = modules.iter().map(|(l, _)| l.as_str()).collect();
    labels.sort_unstable();
    labels.dedup();
    assert_eq!(labels.len(), modules.len(), "labels must be unique");
    for (label, src) in &modules {
        let module = parse(label, src);
        Validator::new(ValidationFlags::all(), Capabilities::all())
            .validate(&module)
            .unwrap_or_else(|e| panic!("{label}: {}", e.emit_to_string(src)));
        // The entry points the host asks for, by the names it uses.
        let entry: &[&str] = match label.split('+').next().unwrap() {
            "cast_brute" => &["cast_primary"],
            "cast_bvh_resume" => &["resume_bvh"],
            "cast_rays_bvh" => &["cast_rays_bvh", "resume_rays"],
            // The two-level modules reuse the one-level entry points over their traversal.
            "cast_tlas" => &["cast_bvh"],
            // So do the wide ones, over the wide walk.
            "cast_bvh_wide" => &["cast_bvh"],
            "cast_bvh_wide_quad" => &["cast_bvh_quad"],
            "cast_tlas_quad" => &["cast_bvh_quad"],
            "cast_tlas_packet" => &["cast_bvh_packet"],
            "cast_tlas_resume" => &["resume_bvh"],
            "cast_rays_tlas" => &["cast_rays_bvh", "resume_rays"],
            "resume_arm" => &["arm_resume"],
            "hits_sort" => &["sort_round"],
            "ray_query" => &["cast_ray_query"],
            q if q.starts_with("hits_") && q.ends_with("_list") => &["hits_list"],
            q if q.starts_with("hits_") => &["hits_bvh"],
            other => &[other],
        };
        let names: Vec<&str> = module
            .entry_points
            .iter()
            .map(|e| e.name.as_str())
            .collect();
        assert_eq!(names, entry, "{label}: entry points");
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

/// Checks one registered host mirror against naga's layout of its WGSL struct: the same size,
/// and the same fields (padding, named with a leading `_`, left out) at the same offsets.
fn check(module: &naga::Module, m: &tuvcast::layout::Mirror) {
    let name = m.name;
    let (span, members) = wgsl_struct(module, name);
    assert_eq!(
        span as usize, m.size,
        "{name}: WGSL size {span} vs host {}",
        m.size
    );
    let wgsl: Vec<(String, u32)> = members
        .into_iter()
        .filter(|(n, _)| !n.starts_with('_'))
        .collect();
    assert_eq!(
        wgsl.len(),
        m.fields.len(),
        "{name}: field count, WGSL {wgsl:?} vs host {:?}",
        m.fields
    );
    for ((wn, wo), (hn, ho)) in wgsl.iter().zip(&m.fields) {
        assert_eq!(wn, hn, "{name}: field order");
        assert_eq!(
            *wo as usize, *ho,
            "{name}.{wn}: WGSL offset {wo} vs host {ho}"
        );
    }
}

/// Every host mirror of a WGSL struct (`tuvcast::layout::mirrors`) against naga's layout of
/// the composed module that declares it.
#[test]
fn host_mirrors_match_wgsl_layout() {
    use tuvcast::layout::Module;
    use tuvcast::shaders;
    let m = tuvcast::Method::Mt97;
    let mirrors = tuvcast::layout::mirrors();
    assert!(mirrors.len() >= 7);
    for module in [
        Module::Resolve,
        Module::Bvh,
        Module::Rays,
        Module::Count,
        Module::TwoLevel,
        Module::Hits,
        Module::HitsSort,
        Module::Points,
        Module::Wide,
    ] {
        let here: Vec<_> = mirrors.iter().filter(|x| x.module == module).collect();
        if here.is_empty() {
            continue;
        }
        let src = match module {
            Module::Resolve => shaders::resolve_module(),
            Module::Bvh => shaders::bvh_module(m),
            Module::Rays => shaders::rays_module(m),
            Module::Count => shaders::compose(m, shaders::CAST_COUNT),
            Module::TwoLevel => shaders::tlas_module(m),
            Module::Hits => {
                let (fill, list) = (shaders::HitsKind::Fill, shaders::Traversal::List);
                shaders::hits_module(m, fill, list)
            }
            Module::HitsSort => shaders::hits_sort_module(),
            Module::Points => shaders::points_bvh_module(),
            Module::Wide => shaders::bvh_wide_module(m),
        };
        let parsed = parse(&format!("{module:?}"), &src);
        for mirror in here {
            check(&parsed, mirror);
        }
    }
}

/// The packet kernel's block bound in the WGSL (`PACKET_MAX`, which sizes its arrays and
/// its budget's overshoot) is the host's `PACKET_MAX_RAYS`, which the loop-budget argument
/// (src/gpu/budget.rs) uses; and the block side's default fits it.
#[test]
fn packet_block_bound_matches_the_host() {
    let src = tuvcast::shaders::bvh_packet_module(tuvcast::Method::Mt);
    let module = parse("cast_bvh_packet", &src);
    let value = |name: &str| -> u32 {
        let init = module
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .map(|(_, c)| c.init)
            .or_else(|| {
                module
                    .overrides
                    .iter()
                    .find(|(_, o)| o.name.as_deref() == Some(name))
                    .and_then(|(_, o)| o.init)
            })
            .unwrap_or_else(|| panic!("no {name}"));
        match module.global_expressions[init] {
            naga::Expression::Literal(naga::Literal::U32(v)) => v,
            ref e => panic!("{name}: {e:?}"),
        }
    };
    let max = value("PACKET_MAX");
    assert_eq!(max, tuvcast::gpu::budget::PACKET_MAX_RAYS);
    let side = value("PACKET_SIDE");
    assert_eq!(side * side, max);
    assert_eq!(
        side,
        tuvcast::RayCasterOptions::default().packet_side,
        "the override's default is the host's"
    );
    assert_eq!(tuvcast::gpu::pass::PACKET_SIDES.iter().max(), Some(&side));
}

/// The point-query modules (src/gpu/points/) validate, with the entry points the host asks
/// for.
#[test]
fn point_modules_validate() {
    for (label, src) in tuvcast::shaders::point_modules() {
        let module = parse(&label, &src);
        Validator::new(ValidationFlags::all(), Capabilities::all())
            .validate(&module)
            .unwrap_or_else(|e| panic!("{label}: {}", e.emit_to_string(&src)));
        let names: Vec<&str> = (module.entry_points.iter())
            .map(|e| e.name.as_str())
            .collect();
        let want: &[&str] = match label.as_str() {
            "cast_points" => &["cast_points"],
            _ => &["cast_points_bvh", "resume_points"],
        };
        assert_eq!(names, want, "{label}");
    }
}
