//! The WGSL mirror of the BVH: naga must accept it, lay `BvhNode` out exactly as the Rust
//! `#[repr(C)]` struct, and hold the same constants bit for bit.

use naga::{Expression, Literal, TypeInner};
use tuvcast::accel::{ray_box, BvhNode, BVH_WGSL, MAX_STACK};

/// A traversal in the shape `Bvh::intersect_counted` has, with the triangle test stubbed: it
/// shows that the stack, the loop and the helpers compile and validate together.
const TRAVERSAL: &str = r#"
@group(0) @binding(0) var<storage, read> nodes: array<BvhNode>;
@group(0) @binding(1) var<storage, read_write> out: array<f32>;

fn test_leaf(first: u32, count: u32, t_best: f32) -> f32 {
    return min(t_best, f32(first + count));
}

fn traverse(o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32, scene_scale: f32) -> f32 {
    let ray = bvh_ray(o, d, scene_scale);
    var t_best = t_max;
    var stack_node: array<u32, BVH_MAX_STACK>;
    var stack_t: array<f32, BVH_MAX_STACK>;
    var sp = 0u;
    if (!bvh_overlaps(bvh_interval(ray, nodes[0]), t_min, t_best)) {
        return t_best;
    }
    var node = 0u;
    loop {
        let n = nodes[node];
        if (n.count != BVH_INNER) {
            t_best = test_leaf(n.index, n.count, t_best);
        } else {
            let a = node + 1u;
            let b = n.index;
            let ia = bvh_interval(ray, nodes[a]);
            let ib = bvh_interval(ray, nodes[b]);
            let ha = bvh_overlaps(ia, t_min, t_best);
            let hb = bvh_overlaps(ib, t_min, t_best);
            if (ha && hb) {
                if (ib.x < ia.x) {
                    stack_node[sp] = a;
                    stack_t[sp] = ia.x;
                    node = b;
                } else {
                    stack_node[sp] = b;
                    stack_t[sp] = ib.x;
                    node = a;
                }
                sp += 1u;
                continue;
            }
            if (ha) { node = a; continue; }
            if (hb) { node = b; continue; }
        }
        var found = false;
        loop {
            if (sp == 0u) { break; }
            sp -= 1u;
            if (stack_t[sp] <= t_best) {
                node = stack_node[sp];
                found = true;
                break;
            }
        }
        if (!found) { break; }
    }
    return t_best;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    out[id.x] = traverse(vec3<f32>(f32(id.x), 0.0, -5.0), vec3<f32>(0.0, 0.0, 1.0), 0.0, 1e30, 1.0);
}
"#;

fn module() -> naga::Module {
    let src = format!("{BVH_WGSL}\n{TRAVERSAL}");
    let module =
        naga::front::wgsl::parse_str(&src).unwrap_or_else(|e| panic!("{}", e.emit_to_string(&src)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&src)));
    module
}

#[test]
fn wgsl_node_layout_matches_rust() {
    let m = module();
    let (_, ty) = m
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some("BvhNode"))
        .expect("BvhNode in WGSL");
    let TypeInner::Struct { members, span } = &ty.inner else {
        panic!("BvhNode is not a struct");
    };
    assert_eq!(*span as usize, std::mem::size_of::<BvhNode>());
    let got: Vec<(&str, u32)> = members
        .iter()
        .map(|mb| (mb.name.as_deref().unwrap(), mb.offset))
        .collect();
    assert_eq!(
        got,
        [
            ("aabb_min", std::mem::offset_of!(BvhNode, aabb_min) as u32),
            ("index", std::mem::offset_of!(BvhNode, index) as u32),
            ("aabb_max", std::mem::offset_of!(BvhNode, aabb_max) as u32),
            ("count", std::mem::offset_of!(BvhNode, count) as u32),
        ]
    );
}

#[test]
fn wgsl_constants_match_rust() {
    let m = module();
    let lit = |name: &str| {
        let (_, c) = m
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("{name} missing"));
        match m.global_expressions[c.init] {
            Expression::Literal(l) => l,
            ref e => panic!("{name}: {e:?}"),
        }
    };
    assert_eq!(lit("BVH_MAX_STACK"), Literal::U32(MAX_STACK as u32));
    assert_eq!(lit("BVH_INNER"), Literal::U32(BvhNode::INNER));
    let f = |name: &str| match lit(name) {
        Literal::F32(v) => v.to_bits(),
        l => panic!("{name}: {l:?}"),
    };
    assert_eq!(f("BVH_DIR_MIN"), ray_box::DIR_MIN.to_bits());
    assert_eq!(f("BVH_PAD_REL"), ray_box::PAD_REL.to_bits());
    assert_eq!(f("BVH_GAMMA3_2"), ray_box::GAMMA3_2.to_bits());
}

/// The wide walk's constants (shaders/wide_bindings.wgsl, wide_walk.wgsl) are the host's: the
/// kind codes the collapse writes and the stack its bound is proven for.
#[test]
fn wide_constants_match_rust() {
    use tuvcast::accel::{wide, WIDE_STACK};
    let src = tuvcast::shaders::bvh_wide_module(tuvcast::Method::Mt);
    let m = naga::front::wgsl::parse_str(&src).unwrap();
    let lit = |name: &str| {
        let (_, c) = (m.constants.iter())
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("{name} missing"));
        m.global_expressions[c.init].clone()
    };
    assert!(
        matches!(lit("WIDE_INNER"), Expression::Literal(Literal::U32(v)) if v == wide::WIDE_INNER)
    );
    assert!(
        matches!(lit("WIDE_EMPTY"), Expression::Literal(Literal::U32(v)) if v == wide::WIDE_EMPTY)
    );
    let limit = tuvcast::accel::config::MAX_LEAF_LIMIT;
    assert!(
        matches!(lit("WIDE_MAX_LEAF"), Expression::Literal(Literal::U32(v)) if v as usize == limit)
    );
    let over = tuvcast::gpu::budget::WALK_OVERSHOOT;
    assert!(
        matches!(lit("WALK_OVERSHOOT_STEPS"), Expression::Literal(Literal::U32(v)) if v == over)
    );
    assert!(
        matches!(lit("WIDE_STACK"), Expression::Literal(Literal::U32(v)) if v as usize == WIDE_STACK),
        "{:?}",
        lit("WIDE_STACK")
    );
}
