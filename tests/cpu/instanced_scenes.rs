//! The lab's procedural instanced scenes (`tuvcast::lab::instanced`) and their two GLB forms:
//! one node per placement, and EXT_mesh_gpu_instancing. Both forms, loaded by `tuvcast::load`,
//! give the in-memory scene: the same instance ids, world transforms and flattened triangles.
//! The 10,000 × 81,920-triangle bench scene holds its sphere once and its flattened form is
//! refused by the triangle limit. No GPU: the two-level traversal's own tests use these scenes.

use std::path::Path;

use glam::{DMat4, DVec3};
use tuvcast::lab::instanced::{
    self, bench_10k, nested_field, shared_meshes, sphere_field, write_glb, Arrangement, FieldSpec,
    GlbForm, InstancedLayout,
};
use tuvcast::{Error, Limits, LoadOptions, Scene};

/// Writes `layout` in `form` (with its framing camera) to a temporary file and loads it with
/// `tuvcast::load`, as a user's file is loaded.
fn load(layout: &InstancedLayout, form: GlbForm) -> Scene {
    let camera = layout.camera(64, 48).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(format!("{}.glb", form.name()));
    std::fs::write(&path, write_glb(layout, form, Some(&camera))).unwrap();
    tuvcast::load(&path, &LoadOptions::default()).unwrap()
}

/// The layouts the tests cover: mirrored placements on the grid, overlapping random ones, a
/// nested (rotating, non-uniformly scaling) parent, and two meshes of which one has two
/// primitives.
fn layouts() -> Vec<(&'static str, InstancedLayout)> {
    let spec = FieldSpec::new(27, 320).with_mirror_every(4);
    vec![
        ("grid, mirrored", sphere_field(&spec)),
        (
            "random",
            sphere_field(&spec.clone().with_arrangement(Arrangement::Random)),
        ),
        ("nested", nested_field(&spec.clone().with_seed(9))),
        ("two meshes", shared_meshes(&spec.clone().with_seed(5))),
    ]
}

/// Largest entry difference of two transforms, relative to the larger one's largest entry.
fn rel_diff(a: &DMat4, b: &DMat4) -> f64 {
    let (a, b) = (a.to_cols_array(), b.to_cols_array());
    let scale = a.iter().chain(&b).fold(0f64, |m, x| m.max(x.abs()));
    let diff = a
        .iter()
        .zip(&b)
        .fold(0f64, |m, (x, y)| m.max((x - y).abs()));
    diff / scale
}

/// The two scenes place the same meshes the same way: instance ids, meshes (by glTF mesh and
/// primitive), world transforms, mirrored flags, and the flattened triangles.
///
/// Tolerance of the transforms: 1e-12 relative. The files hold the f32 T·R·S components the
/// layout rounded them to before composing (`Trs::new`), so reading them back loses nothing;
/// what is left is the f64 composition (parent × local, the quaternion's normalisation), which
/// both sides do in the same order, so they agree to a few f64 ulps, far below the 6e-8 of an
/// f32 round trip that would show a component written or read with the wrong precision.
/// Flattened positions are then equal to within one f32 ulp of the scene's extent: each is the
/// f32 rounding of nearly the same f64 point.
fn assert_same_scene(what: &str, a: &Scene, b: &Scene) {
    assert_eq!(
        a.instance_count(),
        b.instance_count(),
        "{what}: instance count"
    );
    assert_eq!(a.instances().len(), b.instances().len(), "{what}: entries");
    for (k, (x, y)) in a.instances().iter().zip(b.instances()).enumerate() {
        assert_eq!(x.id, y.id, "{what}: entry {k}'s instance id");
        let (mx, my) = (&a.meshes()[x.mesh], &b.meshes()[y.mesh]);
        assert_eq!(
            (mx.gltf_mesh, mx.primitive),
            (my.gltf_mesh, my.primitive),
            "{what}: entry {k}'s mesh"
        );
        assert_eq!(mx.triangles, my.triangles, "{what}: entry {k}'s triangles");
        assert_eq!(mx.positions, my.positions, "{what}: entry {k}'s positions");
        let d = rel_diff(&x.world, &y.world);
        assert!(d <= 1e-12, "{what}: entry {k}'s world differs by {d:e}");
        assert_eq!(x.mirrored(), y.mirrored(), "{what}: entry {k} mirrored");
    }
    // Each mesh is held once, however many placements draw it.
    let held = |s: &Scene| s.meshes().iter().map(|m| m.triangles.len()).sum::<usize>();
    assert_eq!(held(a), held(b), "{what}: held triangles");
    let (ga, gb) = (a.geometry(), b.geometry());
    assert_eq!(ga.triangles, gb.triangles, "{what}: flattened triangles");
    assert_eq!(ga.mirrored, gb.mirrored, "{what}: flattened mirrored flags");
    let extent = ga.bounds().diagonal() as f32;
    let ulp = extent * f32::EPSILON;
    for (i, (p, q)) in ga.positions.iter().zip(&gb.positions).enumerate() {
        let d = (*p - *q).abs().max_element();
        assert!(d <= ulp, "{what}: flattened vertex {i}: {p} vs {q}");
    }
    for id in (0..ga.triangle_count() as u32).step_by(37) {
        let (sa, sb) = (
            a.triangle_source(id).unwrap(),
            b.triangle_source(id).unwrap(),
        );
        assert_eq!(sa.instance_id, sb.instance_id, "{what}: triangle {id}");
        assert_eq!(
            (sa.mesh, sa.primitive, sa.triangle),
            (sb.mesh, sb.primitive, sb.triangle),
            "{what}: triangle {id}"
        );
    }
}

#[test]
fn both_glb_forms_load_to_the_layouts_scene() {
    for (what, layout) in layouts() {
        let mem = layout.scene().unwrap();
        assert_eq!(mem.instance_count(), layout.instance_count(), "{what}");
        let nodes = load(&layout, GlbForm::Nodes);
        let ext = load(&layout, GlbForm::Ext);
        assert_same_scene(&format!("{what}: nodes vs in memory"), &nodes, &mem);
        assert_same_scene(&format!("{what}: ext vs nodes"), &ext, &nodes);
        // The node form numbers nodes as the in-memory scene does (parent 0, placement k at
        // 1 + k, named `instance k`); the EXT form places group g's j-th instance at node
        // 1 + g, instance Some(j).
        for (x, y) in nodes.instances().iter().zip(mem.instances()) {
            assert_eq!((x.node, x.instance), (y.node, None), "{what}");
        }
        let k = nodes.instance_count() - 1;
        assert_eq!(
            nodes.node_name(k + 1),
            Some(format!("instance {k}").as_str())
        );
        assert!(
            ext.instances().iter().all(|i| i.instance.is_some()),
            "{what}"
        );
    }
}

#[test]
fn the_layouts_cover_mirrors_nesting_and_shared_multi_primitive_meshes() {
    let all = layouts();
    let (_, grid) = &all[0];
    let mirrored = grid.scene().unwrap();
    let m = mirrored.instances().iter().filter(|i| i.mirrored()).count();
    // Every 4th of 27 placements mirrors: placements 3, 7, ..., 23.
    assert_eq!(m, 6);
    // The nested parent makes rotated placements sheared: the world's columns are not
    // orthogonal, which no single T·R·S could give.
    let (_, nested) = &all[2];
    let w = nested.scene().unwrap().instances()[0].world;
    let (x, y) = (w.x_axis.truncate(), w.y_axis.truncate());
    assert!(x.dot(y).abs() > 1e-3 * x.length() * y.length(), "{w}");
    // Two meshes: the first half's placements are two entries (mesh 0 has two primitives),
    // the rest one (mesh 1); the sphere and head are held once each.
    let (_, two) = &all[3];
    let scene = two.scene().unwrap();
    let ranges = scene.instance_ranges();
    assert_eq!(ranges.len(), 27);
    assert!(ranges[..13].iter().all(|r| r.len() == 2));
    assert!(ranges[13..].iter().all(|r| r.len() == 1));
    assert_eq!(scene.meshes().len(), 3);
    let gltf_meshes: Vec<_> = scene
        .meshes()
        .iter()
        .map(|m| (m.gltf_mesh, m.primitive))
        .collect();
    assert_eq!(gltf_meshes, vec![(0, 0), (0, 1), (1, 0)]);
}

#[test]
fn the_written_camera_loads_back_as_the_files_camera() {
    let layout = nested_field(&FieldSpec::new(8, 80));
    let want = layout.camera(64, 48).unwrap();
    for form in [GlbForm::Nodes, GlbForm::Ext] {
        let scene = load(&layout, form);
        let cam = &scene.cameras()[0];
        // The pose went through f32 (translation and quaternion): 1e-6 of the layout's size.
        let d = rel_diff(&cam.cam_to_world, &want.cam_to_world());
        assert!(d < 1e-6, "{form:?}: camera pose differs by {d:e}");
        let fitted = cam.projection.fit(64, 48);
        let (
            tuvcast::Projection::Perspective { fy: a, .. },
            tuvcast::Projection::Perspective { fy: b, .. },
        ) = (fitted, want.projection())
        else {
            panic!("{form:?}: not a perspective camera");
        };
        assert!((a / b - 1.0).abs() < 1e-6, "{form:?}: fy {a} vs {b}");
    }
}

#[test]
fn a_power_of_two_scale_scales_scene_and_camera_exactly() {
    let spec = FieldSpec::new(20, 320).with_mirror_every(3);
    for k in [-3i32, 5] {
        let s = 2f64.powi(k);
        for (a, b) in [
            (
                nested_field(&spec),
                nested_field(&spec.clone().with_scale(s)),
            ),
            (
                shared_meshes(&spec),
                shared_meshes(&spec.clone().with_scale(s)),
            ),
        ] {
            let (sa, sb) = (a.scene().unwrap(), b.scene().unwrap());
            for (x, y) in sa.instances().iter().zip(sb.instances()) {
                let want = DMat4::from_scale(DVec3::splat(s)) * x.world;
                assert_eq!(y.world, want, "scale 2^{k}");
            }
            let (ca, cb) = (a.camera(64, 48).unwrap(), b.camera(64, 48).unwrap());
            let (ea, eb) = (ca.cam_to_world().w_axis, cb.cam_to_world().w_axis);
            assert_eq!(eb.truncate(), ea.truncate() * s, "scale 2^{k}: eye");
            assert_eq!(cb.projection(), ca.projection(), "scale 2^{k}: intrinsics");
        }
    }
}

#[test]
fn the_layouts_are_deterministic_and_seeded() {
    let spec = FieldSpec::new(30, 500).with_arrangement(Arrangement::Random);
    assert_eq!(sphere_field(&spec), sphere_field(&spec));
    assert_ne!(
        sphere_field(&spec).groups,
        sphere_field(&spec.clone().with_seed(2)).groups
    );
    let a = write_glb(&sphere_field(&spec), GlbForm::Ext, None);
    assert_eq!(a, write_glb(&sphere_field(&spec), GlbForm::Ext, None));
    // The sphere sizes the issue names: 20k and 82k come out as icospheres.
    assert_eq!(instanced::sphere(20_000).triangle_count(), 20_480);
    assert_eq!(instanced::sphere(82_000).triangle_count(), 81_920);
    let uv = instanced::sphere(10_000).triangle_count();
    assert!((9_000..11_000).contains(&uv), "{uv}");
}

/// The 10,000 × 81,920-triangle scene (819,200,000 drawn), as the lab builds it and as
/// the loader reads its EXT_mesh_gpu_instancing GLB: the sphere is held once, and the
/// flattened form is refused by the default triangle limit, with an error that names the
/// counts and the two-level alternative.
#[test]
fn ten_thousand_instances_hold_one_sphere_and_refuse_flattening() {
    let layout = bench_10k();
    assert_eq!(layout.drawn_triangles(), 819_200_000);
    let glb = write_glb(&layout, GlbForm::Ext, None);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bench_10k.glb");
    std::fs::write(&path, &glb).unwrap();
    let loaded = tuvcast::load(&path, &LoadOptions::default()).unwrap();
    let limits = Limits::default();
    for (what, scene) in [("built", layout.scene().unwrap()), ("loaded", loaded)] {
        assert_eq!(scene.instance_count(), 10_000, "{what}");
        let held: usize = scene.meshes().iter().map(|m| m.triangles.len()).sum();
        assert_eq!(held, 81_920, "{what}: held triangles");
        assert_eq!(scene.triangle_count(), 819_200_000, "{what}: drawn");
        let err = scene
            .geometry_within(limits.max_triangles, limits.max_vertices)
            .unwrap_err();
        let m = err.to_string();
        assert!(
            matches!(
                err,
                Error::LimitExceeded {
                    value: 819_200_000,
                    ..
                }
            ),
            "{what}: {m}"
        );
        assert!(
            m.contains("two-level") && m.contains("10000 instances"),
            "{what}: {m}"
        );
        if what == "loaded" {
            assert!(m.starts_with(&path.display().to_string()), "{m}");
        }
    }
    // The file itself is small: one sphere and 40 bytes per instance.
    assert!(glb.len() < 3 << 20, "{} bytes", glb.len());
    assert!(Path::new(&path).exists());
}
