//! The BVH validator ([`CheckedBvh::new`]) on built trees (all pass) and on hand-corrupted ones
//! (each refused with the fault it has). The GPU upload takes only a checked BVH, and the
//! traversal shaders run unchecked, so each fault here is a read out of bounds (or a walk that
//! never ends) on the GPU had it been uploaded; `tests/gpu/safety.rs` shows the upload refusing.

use glam::Vec3;
use tuvcast::accel::{BuildConfig, Bvh, BvhError, BvhNode, BvhParts, CheckedBvh, MAX_STACK};
use tuvcast::procedural::{icosphere, random_soup};
use tuvcast::Geometry;

fn built(g: &Geometry) -> BvhParts {
    Bvh::build(g, &BuildConfig::default()).unwrap().into_parts()
}

fn check(parts: BvhParts, g: &Geometry) -> Result<(), BvhError> {
    CheckedBvh::new(&Bvh::from_parts(parts), g).map(|_| ())
}

/// The first inner node of a built tree, and its second child.
fn first_inner(p: &BvhParts) -> (usize, u32) {
    let i = p.nodes.iter().position(|n| !n.is_leaf()).unwrap();
    (i, p.nodes[i].index)
}

#[test]
fn every_built_tree_passes() {
    for g in [
        Geometry::default(),
        random_soup(1, 1, 0.5),
        random_soup(100, 2, 0.3),
        random_soup(5000, 3, 0.05),
        icosphere(3),
    ] {
        for max_leaf in [1, 4, 16] {
            let mut cfg = BuildConfig::default();
            cfg.max_leaf = max_leaf;
            let bvh = Bvh::build(&g, &cfg).unwrap();
            let checked = CheckedBvh::new(&bvh, &g);
            assert!(
                checked.is_ok(),
                "{} triangles: {checked:?}",
                g.triangle_count()
            );
            // From parts and back is the same tree, and passes too.
            assert_eq!(check(bvh.into_parts(), &g), Ok(()));
        }
    }
}

#[test]
fn a_bvh_of_another_geometry_is_refused() {
    let g = random_soup(64, 7, 0.2);
    // As many triangles, but 30 more vertices in front: every index is 30 higher.
    let mut other = g.clone();
    other.positions.splice(0..0, vec![Vec3::ZERO; 30]);
    for t in &mut other.triangles {
        *t = t.map(|i| i + 30);
    }
    let err = check(built(&other), &g).unwrap_err();
    assert!(
        matches!(err, BvhError::VertexOutOfRange { vertices: 192, .. }),
        "{err}"
    );
    // As many triangles and vertices, other triangles.
    let mut shuffled = g.clone();
    shuffled.triangles.reverse();
    let err = check(built(&shuffled), &g).unwrap_err();
    assert!(matches!(err, BvhError::OtherTriangle { .. }), "{err}");
    // The same triangles, other positions: the boxes no longer hold them.
    let mut moved = g.clone();
    for p in &mut moved.positions {
        *p += Vec3::splat(5.0);
    }
    let err = check(built(&moved), &g).unwrap_err();
    assert!(matches!(err, BvhError::BoxNotContained { .. }), "{err}");
    // Fewer triangles.
    let err = check(built(&random_soup(63, 7, 0.2)), &g).unwrap_err();
    assert!(matches!(err, BvhError::TriangleCount { .. }), "{err}");
}

#[test]
fn a_bad_id_map_is_refused() {
    let g = random_soup(40, 3, 0.2);
    let mut p = built(&g);
    p.original_ids[5] = 40;
    assert!(matches!(
        check(p, &g),
        Err(BvhError::BadId { at: 5, id: 40 })
    ));
    let mut p = built(&g);
    p.original_ids[5] = p.original_ids[6];
    assert!(matches!(check(p, &g), Err(BvhError::BadId { .. })));
}

#[test]
fn a_child_out_of_range_is_refused() {
    let g = random_soup(40, 3, 0.2);
    let mut p = built(&g);
    let (i, _) = first_inner(&p);
    p.nodes[i].index = p.nodes.len() as u32;
    let err = check(p, &g).unwrap_err();
    assert!(matches!(err, BvhError::ChildOutOfRange { .. }), "{err}");
    // An inner node as the last node: its first child would be past the end.
    let mut p = built(&g);
    let last = p.nodes.len() - 1;
    p.nodes[last].count = BvhNode::INNER;
    let err = check(p, &g).unwrap_err();
    assert!(matches!(err, BvhError::ChildOutOfRange { .. }), "{err}");
}

#[test]
fn a_cycle_is_refused() {
    let g = random_soup(40, 3, 0.2);
    // The root's second child pointing back at the root: a walk that never ends.
    let mut p = built(&g);
    p.nodes[0].index = 0;
    assert_eq!(
        check(p, &g),
        Err(BvhError::ChildNotForward { node: 0, child: 0 })
    );
    // An inner node's second child pointing at an ancestor.
    let mut p = built(&g);
    let i = p.nodes.iter().rposition(|n| !n.is_leaf()).unwrap();
    p.nodes[i].index = 0;
    assert!(matches!(
        check(p, &g),
        Err(BvhError::ChildNotForward { .. })
    ));
}

/// A box holding all of `g`, for hand-built nodes.
fn boxes(g: &Geometry) -> (Vec3, Vec3) {
    let b = g.bounds();
    (b.min.as_vec3(), b.max.as_vec3())
}

#[test]
fn a_node_reached_twice_or_never_is_refused() {
    let g = random_soup(4, 3, 0.2);
    let (lo, hi) = boxes(&g);
    let parts = |nodes| BvhParts {
        nodes,
        triangles: g.triangles.clone(),
        original_ids: (0..4).collect(),
        scene_scale: 2.0,
        depth: 2,
    };
    // 0 → (1, 3); 1 → (2, 3): node 3 is shared.
    let shared = vec![
        BvhNode::inner(lo, hi, 3),
        BvhNode::inner(lo, hi, 3),
        BvhNode::leaf(lo, hi, 0, 2),
        BvhNode::leaf(lo, hi, 2, 2),
    ];
    assert_eq!(
        check(parts(shared), &g),
        Err(BvhError::ReachedTwice { node: 3 })
    );
    // 0 → (1, 3): node 2 is never reached, and 3 comes where 2 should.
    let gap = vec![
        BvhNode::inner(lo, hi, 3),
        BvhNode::leaf(lo, hi, 0, 2),
        BvhNode::leaf(lo, hi, 2, 2),
        BvhNode::leaf(lo, hi, 2, 2),
    ];
    assert_eq!(
        check(parts(gap), &g),
        Err(BvhError::NotDepthFirst {
            node: 3,
            expected: 2
        })
    );
    // A trailing node nothing points at.
    let mut tail = built(&g);
    tail.nodes.push(BvhNode::leaf(lo, hi, 0, 0));
    assert!(matches!(check(tail, &g), Err(BvhError::Unreached { .. })));
}

#[test]
fn a_leaf_past_the_end_is_refused() {
    let g = random_soup(40, 3, 0.2);
    let mut p = built(&g);
    let leaf = p.nodes.iter().rposition(|n| n.is_leaf()).unwrap();
    p.nodes[leaf].count += 1;
    let err = check(p, &g).unwrap_err();
    assert!(matches!(err, BvhError::LeafPastEnd { .. }), "{err}");
    // A first index near u32::MAX: the end must not wrap.
    let mut p = built(&g);
    p.nodes[leaf].index = u32::MAX - 1;
    let err = check(p, &g).unwrap_err();
    assert!(matches!(err, BvhError::LeafPastEnd { .. }), "{err}");
}

#[test]
fn a_lying_depth_is_refused() {
    let g = random_soup(40, 3, 0.2);
    let mut p = built(&g);
    let actual = p.depth as usize;
    p.depth += 1;
    assert_eq!(
        check(p, &g),
        Err(BvhError::WrongDepth {
            stored: actual as u32 + 1,
            actual
        })
    );
    // A chain deeper than the shader's stack that claims depth 1: the walk recomputes it.
    let n = MAX_STACK + 2;
    let g = random_soup(n, 4, 0.2);
    let (lo, hi) = boxes(&g);
    let mut nodes = Vec::new();
    for k in 0..n as u32 {
        // Inner node at 2k: first child 2k + 1 (a one-triangle leaf), second 2k + 2.
        nodes.push(BvhNode::inner(lo, hi, 2 * k + 2));
        nodes.push(BvhNode::leaf(lo, hi, k, 1));
    }
    nodes.push(BvhNode::leaf(lo, hi, 0, 0));
    let deep = BvhParts {
        nodes,
        triangles: g.triangles.clone(),
        original_ids: (0..n as u32).collect(),
        scene_scale: 2.0,
        depth: 1,
    };
    assert_eq!(
        check(deep, &g),
        Err(BvhError::TooDeep {
            depth: MAX_STACK + 1,
            max: MAX_STACK
        })
    );
}

#[test]
fn a_small_scene_scale_is_refused() {
    let g = random_soup(40, 3, 0.2);
    let mut p = built(&g);
    p.scene_scale *= 0.5;
    assert!(matches!(check(p, &g), Err(BvhError::SceneScale { .. })));
    let mut p = built(&g);
    p.scene_scale = f32::NAN;
    assert!(matches!(check(p, &g), Err(BvhError::SceneScale { .. })));
}

#[test]
fn reorder_refuses_short_data() {
    // A hand-built geometry with a short `mirrored` (the case that panicked).
    let mut g = random_soup(10, 3, 0.2);
    g.mirrored.truncate(3);
    let bvh = Bvh::build(&g, &BuildConfig::default()).unwrap();
    let err = bvh.reorder(&g.mirrored).unwrap_err();
    assert!(matches!(err, tuvcast::Error::InvalidArgument(_)), "{err}");
    assert_eq!(bvh.reorder(&[1u8; 10]).unwrap(), vec![1u8; 10]);
    // Where a flag is absent it is false, as the upload packs it.
    assert!(!g.is_mirrored(7));
}
