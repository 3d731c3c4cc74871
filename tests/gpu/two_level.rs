//! Two levels (`Accel::TwoLevel`) against the flattened BVH (`Accel::Bvh`), per pixel, for
//! every method, on every instanced file of the conformance sets and of assimp's glTF2 models
//! (Debian's `assimp-testmodels`, which the test command installs): the same hit masks and ids,
//! except where the ray passes within [`EDGE`] of an edge, and the same t to [`T_REL`].
//!
//! Why they may differ at all: two levels test each triangle against the ray moved into the
//! instance's object space, which the GPU computes in f32 from the world ray; the flattened
//! scene tests the same triangle with its vertices moved to world space in f64 and rounded.
//! Both are within a few ulps of the exact intersection, but not the same ulps, so a ray that
//! grazes an edge may land on either side of it, and t may differ by rounding. GPU tests fail,
//! not skip, without an adapter.

use std::path::{Path, PathBuf};

use tuvcast::{Accel, Camera, Frame, Method, RenderOptions, Scene, MISS_ID};

use crate::common::gpu::renderer;

const W: u32 = 64;
const H: u32 = 48;

/// Barycentric distance from an edge within which the two may disagree on which triangle (or
/// whether any) a ray hits. The object-space ray differs from the world ray by a few ulps of the
/// scene's magnitude times the transform's condition number; on these files (triangles at
/// least ~1/1000 of the view) that moves a barycentric coordinate by well under 2^-12.
pub const EDGE: f32 = 1.0 / 4096.0;

/// Relative t difference allowed where both hit the same triangle: the same few ulps, scaled by
/// 1/cos of the angle between the ray and the triangle (a grazing hit's t moves most) and by the
/// transform's condition number, so 2^-16 rather than a few 2^-24. Measured: at most 1.7e-6
/// here (64×48, every method), 9.6e-6 on 2CylinderEngine at 640×640.
pub const T_REL: f32 = 1.0 / 65536.0;

/// Every file of the conformance `Positive/` sets, the glTF-Sample-Models set and assimp's
/// glTF2 models whose scene has at least two instances, loaded.
pub fn instanced_files() -> Vec<(PathBuf, Scene)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/conformance");
    let mut dirs = vec![
        root.join("asset-generator/Positive"),
        root.join("validator"),
    ];
    dirs.push(PathBuf::from("/usr/share/assimp/models/glTF2"));
    let mut files = Vec::new();
    for d in dirs {
        walk(&d, &mut files);
    }
    files.sort();
    (files.into_iter())
        .filter_map(|f| {
            let s = tuvcast::load(&f, &Default::default()).ok()?;
            (s.instance_count() >= 2 && s.triangle_count() > 0).then_some((f, s))
        })
        .collect()
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            walk(&p, out);
        } else if matches!(p.extension().and_then(|e| e.to_str()), Some("gltf" | "glb")) {
            out.push(p);
        }
    }
}

/// How two renders of one view differ.
#[derive(Debug, Default, Clone, Copy)]
pub struct Diff {
    pub pixels: usize,
    /// Pixels whose mask or id differ, with neither hit within [`EDGE`] of an edge.
    pub far_from_edges: usize,
    /// Pixels whose mask or id differ near an edge (allowed).
    pub near_edges: usize,
    /// Largest relative t difference where both hit the same triangle.
    pub t_rel: f32,
}

fn near_edge(uv: [f32; 2]) -> bool {
    let w = 1.0 - uv[0] - uv[1];
    uv[0].min(uv[1]).min(w) < EDGE
}

pub fn diff(a: &Frame, b: &Frame) -> Diff {
    let mut d = Diff {
        pixels: a.ids.len(),
        ..Diff::default()
    };
    for i in 0..a.ids.len() {
        let (ia, ib) = (a.ids[i], b.ids[i]);
        if ia != ib {
            let edge =
                (ia != MISS_ID && near_edge(a.uv[i])) || (ib != MISS_ID && near_edge(b.uv[i]));
            if edge {
                d.near_edges += 1;
            } else {
                d.far_from_edges += 1;
            }
        } else if ia != MISS_ID {
            let r = (a.t[i] - b.t[i]).abs() / a.t[i].abs().max(f32::MIN_POSITIVE);
            d.t_rel = d.t_rel.max(r);
        }
    }
    d
}

/// `scene` through `cam` with `method` on `accel`.
pub fn render(method: Method, accel: Accel, scene: &Scene, cam: &Camera) -> Frame {
    let mut r = renderer(method, accel);
    let gpu = r.upload_scene(scene).unwrap();
    assert_eq!(gpu.accel(), accel, "the upload kept the accel asked for");
    r.render(&gpu, cam, &RenderOptions::default()).unwrap()
}

#[test]
fn two_level_matches_the_flat_bvh_for_every_method_on_instanced_files() {
    let files = instanced_files();
    assert!(
        files.len() >= 5,
        "only {} instanced files found: is assimp-testmodels installed?",
        files.len()
    );
    let mut worst = Diff::default();
    let mut total = (0usize, 0usize);
    for &method in Method::ALL {
        for (f, scene) in &files {
            let cam = Camera::framing(&scene.bounds(), W, H).unwrap();
            let flat = render(method, Accel::Bvh, scene, &cam);
            let two = render(method, Accel::TwoLevel, scene, &cam);
            let d = diff(&flat, &two);
            assert_eq!(
                d.far_from_edges,
                0,
                "{} with {}: {d:?}",
                f.display(),
                method.name()
            );
            assert!(
                d.t_rel <= T_REL,
                "{} with {}: {d:?}",
                f.display(),
                method.name()
            );
            total.0 += d.near_edges;
            total.1 += d.pixels;
            worst.t_rel = worst.t_rel.max(d.t_rel);
        }
    }
    eprintln!(
        "{} files x {} methods: {} of {} pixels differ, all near edges; t within {:e}",
        files.len(),
        Method::ALL.len(),
        total.0,
        total.1,
        worst.t_rel
    );
}

/// The lab's procedural instanced scenes (src/lab/instanced): mirrored placements, overlapping
/// spheres (the nearest hit often in another instance than the first entered), a nested
/// rotating and non-uniformly scaling parent (sheared placements), and instances sharing a
/// two-primitive mesh beside a second mesh; each at `scale`.
pub fn procedural(scale: f64) -> Vec<(String, tuvcast::lab::instanced::InstancedLayout)> {
    use tuvcast::lab::instanced::{
        nested_field, shared_meshes, sphere_field, Arrangement, FieldSpec,
    };
    let spec = |n| FieldSpec::new(n, 320).with_scale(scale);
    vec![
        (
            "mirrored grid".into(),
            sphere_field(&spec(27).with_mirror_every(3)),
        ),
        (
            "overlapping".into(),
            sphere_field(
                &spec(40)
                    .with_arrangement(Arrangement::Random)
                    .with_mirror_every(4),
            ),
        ),
        (
            "nested".into(),
            nested_field(&spec(27).with_mirror_every(5)),
        ),
        ("shared meshes".into(), shared_meshes(&spec(24))),
    ]
}

#[test]
fn two_level_matches_the_flat_bvh_for_every_method_on_procedural_scenes_at_three_scales() {
    for k in [0, -20, 20] {
        for (name, layout) in procedural(2f64.powi(k)) {
            let scene = layout.scene().unwrap();
            let cam = layout.camera(W, H).unwrap();
            for &method in Method::ALL {
                // MT97's fixed epsilon (|det| < 1e-6) makes it and its culling branch depend on
                // the triangles' scale, and two levels test in object space, whose scale is not
                // the world's: away from 2^0 the two forms rightly differ for them.
                if k != 0 && matches!(method, Method::Mt97 | Method::Mt97Cull) {
                    continue;
                }
                let flat = render(method, Accel::Bvh, &scene, &cam);
                let two = render(method, Accel::TwoLevel, &scene, &cam);
                let d = diff(&flat, &two);
                let what = format!("{name} at 2^{k} with {}: {d:?}", method.name());
                assert_eq!(d.far_from_edges, 0, "{what}");
                assert!(d.t_rel <= T_REL, "{what}");
                let hits = flat.hit_count();
                assert!(hits > (W * H / 20) as usize, "{what}: only {hits} hits");
            }
        }
    }
}

/// The same scene written with one node per instance and with one EXT_mesh_gpu_instancing
/// node (the lab's GLB writer, transforms rounded to f32 before either is written) loads to the
/// same instances, and two levels give bit-identical t and the same instance ids: the object-
/// space ray depends only on the world transform, which is the same f64 matrix either way.
#[test]
fn node_and_ext_instancing_forms_give_the_same_two_level_render() {
    use tuvcast::lab::instanced::{write_glb, GlbForm};
    let (_, layout) = procedural(1.0).remove(0);
    let cam = layout.camera(W, H).unwrap();
    let load = |form| {
        let glb = write_glb(&layout, form, None);
        tuvcast::load_slice(&glb, None, Path::new("scene.glb"), &Default::default()).unwrap()
    };
    let (nodes, ext) = (load(GlbForm::Nodes), load(GlbForm::Ext));
    assert_eq!(nodes.instance_count(), ext.instance_count());
    let a = render(Method::default(), Accel::TwoLevel, &nodes, &cam);
    let b = render(Method::default(), Accel::TwoLevel, &ext, &cam);
    assert_eq!(
        bytemuck::cast_slice::<f32, u32>(&a.t),
        bytemuck::cast_slice::<f32, u32>(&b.t)
    );
    let ia = tuvcast::ids::SourceIds::of(&nodes, &a.ids);
    let ib = tuvcast::ids::SourceIds::of(&ext, &b.ids);
    assert_eq!(ia.instance, ib.instance);
    assert!(a.hit_count() > 300, "{} hits", a.hit_count());
}

/// The two-level first pass through each kernel (`quad`, the default; `plain`; `subgroup`,
/// which runs the one-ray kernel in two levels; `packet` at each block side) gives the same
/// image bit for bit: a packet's rays visit a superset of each one's nodes under the same
/// acceptance rule. The image's sides are not multiples of 4 (blocks cut at the edges).
#[test]
fn two_level_kernels_agree_bit_for_bit() {
    use tuvcast::{BvhKernel, RayCasterOptions, Renderer, UploadOptions};
    let (_, layout) = procedural(1.0).remove(1);
    let scene = layout.scene().unwrap();
    let cam = layout.camera(W + 3, H + 1).unwrap();
    let kernels = [
        (BvhKernel::Quad, 4),
        (BvhKernel::Plain, 4),
        (BvhKernel::Subgroup, 4),
        (BvhKernel::Packet, 4),
        (BvhKernel::Packet, 2),
        (BvhKernel::Packet, 1),
    ];
    let frames: Vec<Frame> = kernels
        .iter()
        .map(|&(k, side)| {
            let opts = RayCasterOptions::default()
                .with_bvh_kernel(k)
                .with_packet_side(side);
            let mut r = Renderer::new(opts)
                .unwrap()
                .with_upload_options(UploadOptions::with_accel(Accel::TwoLevel));
            let gpu = r.upload_scene(&scene).unwrap();
            r.render(&gpu, &cam, &RenderOptions::default()).unwrap()
        })
        .collect();
    for f in &frames[1..] {
        assert_eq!(
            bytemuck::cast_slice::<f32, u32>(&f.t),
            bytemuck::cast_slice::<f32, u32>(&frames[0].t)
        );
        assert_eq!(f.ids, frames[0].ids);
    }
    assert!(frames[0].hit_count() > 200);
}
