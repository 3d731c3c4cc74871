//! Arbitrary ray batches on the GPU (lavapipe in CI) against the f64 CPU reference.
//!
//! Tolerances, and why (as in tests/gpu_reference.rs):
//! - ids and hit/miss agree exactly, except for rays passing within
//!   `EDGE_REL × (t + |origin|)` of a triangle boundary (excluded: f32 may land either side);
//! - t: relative error ≤ 1e-5 after converting to units of the unit direction (t × |dir|): the
//!   GPU normalises the direction in f32 and divides t by |dir|, a few ulps;
//! - (u, v): absolute error ≤ 1e-4;
//! - normal: each component within 1e-5 of the f64 `normalize(cross(B − A, C − A))`.

use glam::Vec3;
use tuvcast::gpu::rays::{read_hits, RAY_BYTES, RAY_INVALID};
use tuvcast::lab::reference::{mt_f64, near_edge, nearest_f64};
use tuvcast::procedural::{icosphere, random_soup, SplitMix64};
use tuvcast::{
    Accel, Geometry, Method, Ray, RayBatch, RayCasterOptions, RayDesc, RayHit, Renderer,
    UploadOptions, MISS_ID,
};

const EDGE_REL: f64 = 2e-6;

/// The two paths a ray batch can take, pinned where a test means one: the chunked triangle
/// list (`cast_rays.wgsl` over `trace_list.wgsl`, carrying the best hit across chunks) and the
/// BVH (`trace_bvh.wgsl`).
const PATHS: [Accel; 2] = [Accel::None, Accel::Bvh];

fn renderer(opts: RayCasterOptions, accel: Accel) -> Renderer {
    Renderer::new(opts)
        .unwrap_or_else(|e| {
            panic!("cannot create the renderer (GPU tests fail, not skip, without an adapter): {e}")
        })
        .with_upload_options(UploadOptions::with_accel(accel))
}

fn bits(h: &[RayHit]) -> &[u32] {
    bytemuck::cast_slice(h)
}

/// Rays from random points on a sphere of radius 3 toward random points near the origin, with
/// direction lengths from 0.05 to 20 (t is in units of the given direction).
fn random_rays(n: usize, seed: u64) -> Vec<RayDesc> {
    let mut rng = SplitMix64(seed);
    let mut f = || rng.next_f32() * 2.0 - 1.0;
    (0..n)
        .map(|_| {
            let o = Vec3::new(f(), f(), f()).normalize_or(Vec3::Z) * 3.0;
            let target = Vec3::new(f(), f(), f()) * 0.8;
            let len = 0.05 * 400f32.powf(0.5 * (f() + 1.0));
            let d = (target - o).normalize() * len;
            RayDesc::new(o.to_array(), d.to_array())
        })
        .collect()
}

struct Stats {
    compared: usize,
    excluded: usize,
    hits: usize,
}

/// Checks every hit against `nearest_f64`.
fn check(g: &Geometry, rays: &[RayDesc], hits: &[RayHit]) -> Stats {
    assert_eq!(rays.len(), hits.len());
    let mut s = Stats {
        compared: 0,
        excluded: 0,
        hits: 0,
    };
    for (i, (r, h)) in rays.iter().zip(hits).enumerate() {
        let d = Vec3::from(r.dir).as_dvec3();
        let len = d.length();
        let ray = Ray {
            origin: Vec3::from(r.origin).as_dvec3(),
            dir: d / len,
        };
        let (t_min, t_max) = (r.t_min as f64 * len, r.t_max as f64 * len);
        let scale = ray.origin.length();
        if near_edge(g, &ray, t_min, t_max, |t| EDGE_REL * (t + scale)) {
            s.excluded += 1;
            continue;
        }
        let nearest = nearest_f64(g, &ray, t_min, t_max);
        if let Some(best) = nearest {
            if depth_ambiguous(g, &ray, t_min, t_max, best.id, best.t) {
                s.excluded += 1;
                continue;
            }
        }
        s.compared += 1;
        assert_eq!(h.flags, 0, "ray {i}: flags");
        match nearest {
            None => {
                assert_eq!(
                    h.id, MISS_ID,
                    "ray {i}: GPU hit {} but the reference misses",
                    h.id
                );
                assert_eq!(h.t, f32::INFINITY, "ray {i}: t on a miss");
                assert_eq!(
                    (h.u, h.v, h.normal),
                    (0.0, 0.0, [0.0; 3]),
                    "ray {i}: miss values"
                );
            }
            Some(want) => {
                s.hits += 1;
                assert_eq!(h.id, want.id, "ray {i}: id");
                let t_unit = h.t as f64 * len;
                let rel = (t_unit - want.t).abs() / want.t.abs().max(1e-30);
                assert!(
                    rel <= 1e-5,
                    "ray {i}: t·|d| {t_unit} vs {} (rel {rel:e})",
                    want.t
                );
                assert!(
                    (h.u as f64 - want.u).abs() <= 1e-4 && (h.v as f64 - want.v).abs() <= 1e-4,
                    "ray {i}: uv ({}, {}) vs ({}, {})",
                    h.u,
                    h.v,
                    want.u,
                    want.v
                );
                let [a, b, c] = g.triangle(want.id as usize).map(|p| p.as_dvec3());
                let n = (b - a).cross(c - a).normalize();
                let got = Vec3::from(h.normal).as_dvec3();
                assert!(
                    (got - n).abs().max_element() <= 1e-5,
                    "ray {i}: normal {got} vs {n}"
                );
            }
        }
    }
    s
}

/// Whether another triangle is hit within a relative 1e-5 of the nearest hit's t (objects that
/// touch, such as a sphere resting on the ground): f32 may order those two either way.
fn depth_ambiguous(
    g: &Geometry,
    ray: &Ray,
    t_min: f64,
    t_max: f64,
    best_id: u32,
    best_t: f64,
) -> bool {
    (0..g.triangle_count()).any(|id| {
        let [a, b, c] = g.triangle(id).map(|p| p.as_dvec3());
        id as u32 != best_id
            && mt_f64(ray, a, b, c).is_some_and(|(t, _, _)| {
                t > t_min && t < t_max && (t - best_t).abs() <= 1e-5 * best_t.abs()
            })
    })
}

#[test]
fn every_method_on_list_and_bvh_matches_the_f64_reference() {
    let scenes = [
        ("icosphere", icosphere(2)),
        ("soup", random_soup(300, 11, 0.6)),
    ];
    for &method in Method::ALL {
        // The double-sided reference does not apply to back-face culling; tests/methods.rs
        // checks mt97-cull against its own culling mirror.
        if method == Method::Mt97Cull {
            continue;
        }
        let opts = RayCasterOptions::default().with_method(method);
        let mut list = renderer(opts, Accel::None);
        let mut bvh = renderer(opts, Accel::Bvh);
        for (name, g) in &scenes {
            let rays = random_rays(3000, 5);
            let s = list.upload(g).unwrap();
            let res = list.cast_rays(&s, &rays).unwrap();
            let s = bvh.upload(g).unwrap();
            let through_bvh = bvh.cast_rays(&s, &rays).unwrap();
            assert_eq!(
                bits(&res.hits),
                bits(&through_bvh.hits),
                "{name} / {}: the BVH differs from the list",
                method.name()
            );
            assert_eq!(res.invalid_rays, 0);
            let st = check(g, &rays, &res.hits);
            assert!(
                st.excluded * 50 < rays.len(),
                "{name}: {} rays excluded",
                st.excluded
            );
            assert!(
                st.hits > 1000,
                "{name} / {}: only {} hits",
                method.name(),
                st.hits
            );
            eprintln!(
                "{} {name}: {} compared, {} excluded near edges, {} hits",
                method.name(),
                st.compared,
                st.excluded,
                st.hits
            );
        }
    }
}

#[test]
fn t_is_in_units_of_the_given_direction() {
    // The plane z = 0 (two triangles), rays from z = 3 straight down with |d| = 0.5, 1, 2.
    let g = Geometry::new(
        vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    );
    let mut r = renderer(Default::default(), Accel::Auto);
    let s = r.upload(&g).unwrap();
    let rays: Vec<RayDesc> = [0.5f32, 1.0, 2.0]
        .iter()
        .map(|&l| RayDesc::new([0.25, -0.5, 3.0], [0.0, 0.0, -l]))
        .collect();
    let res = r.cast_rays(&s, &rays).unwrap();
    for (h, want) in res.hits.iter().zip([6.0f32, 3.0, 1.5]) {
        assert_eq!(h.id, 0);
        assert!((h.t - want).abs() <= 1e-6 * want, "t {} vs {want}", h.t);
        assert_eq!(h.normal, [0.0, 0.0, 1.0]);
    }
    // t_min / t_max are in the same units: |d| = 2 puts the plane at t = 1.5.
    let mut ray = RayDesc::new([0.25, -0.5, 3.0], [0.0, 0.0, -2.0]);
    ray.t_max = 1.4;
    let miss = r.cast_rays(&s, &[ray]).unwrap();
    assert_eq!(miss.hits[0].id, MISS_ID);
    ray.t_max = 1.6;
    ray.t_min = 1.45;
    assert_eq!(r.cast_rays(&s, &[ray]).unwrap().hits[0].id, 0);
    ray.t_min = 1.55;
    assert_eq!(r.cast_rays(&s, &[ray]).unwrap().hits[0].id, MISS_ID);
}

#[test]
fn invalid_rays_are_counted_misses_without_nan() {
    let g = icosphere(1);
    let mut r = renderer(Default::default(), Accel::Auto);
    let s = r.upload(&g).unwrap();
    let good = RayDesc::new([0.0, 0.0, 3.0], [0.0, 0.0, -1.0]);
    let nan = f32::NAN;
    let inf = f32::INFINITY;
    let rays = vec![
        good,
        RayDesc::new([0.0, 0.0, 3.0], [0.0, 0.0, 0.0]),
        RayDesc::new([0.0, 0.0, 3.0], [0.0, nan, -1.0]),
        RayDesc::new([0.0, 0.0, 3.0], [inf, 0.0, -1.0]),
        RayDesc::new([nan, 0.0, 3.0], [0.0, 0.0, -1.0]),
        RayDesc::new([0.0, -inf, 3.0], [0.0, 0.0, -1.0]),
        RayDesc { t_min: nan, ..good },
        RayDesc { t_max: nan, ..good },
        // Valid: an empty range, a tiny direction, -0.0 components and an infinite t_min.
        RayDesc {
            t_min: 5.0,
            t_max: 1.0,
            ..good
        },
        RayDesc::new([0.0, 0.0, 3.0], [0.0, -0.0, -1e-20]),
        RayDesc {
            t_min: -inf,
            ..good
        },
        good,
    ];
    let res = r.cast_rays(&s, &rays).unwrap();
    assert_eq!(res.invalid_rays, 7);
    for (i, (ray, h)) in rays.iter().zip(&res.hits).enumerate() {
        assert_eq!(
            ray.is_invalid(),
            h.is_invalid(),
            "ray {i}: host and GPU disagree"
        );
        assert!(
            !h.t.is_nan() && !h.u.is_nan() && !h.v.is_nan() && h.normal.iter().all(|x| !x.is_nan()),
            "ray {i}: NaN in {h:?}"
        );
        if h.is_invalid() {
            assert_eq!(h.flags, RAY_INVALID);
            assert_eq!(
                (h.t, h.id, h.u, h.v, h.normal),
                (f32::INFINITY, MISS_ID, 0.0, 0.0, [0.0; 3]),
                "ray {i}"
            );
        }
    }
    assert_eq!(res.hits[0].id, res.hits[11].id);
    assert!(res.hits[0].is_hit());
    assert!(
        !res.hits[8].is_hit() && !res.hits[8].is_invalid(),
        "an empty t range is a plain miss"
    );
    // The tiny direction hits the same triangle, at t = 2 / 1e-20 (units of the direction).
    assert_eq!(res.hits[9].id, res.hits[0].id);
    assert!(
        (res.hits[9].t as f64 * 1e-20 - res.hits[0].t as f64).abs() < 1e-5,
        "{}",
        res.hits[9].t
    );
    assert_eq!(res.hits[10].id, res.hits[0].id);
    // No rays at all.
    assert_eq!(r.cast_rays(&s, &[]).unwrap().hits.len(), 0);
}

/// On the list path, tiny triangle chunks (so each ray's best hit is carried across 14 chunks:
/// `cast_rays.wgsl`'s multi-chunk carry), tiny ray blocks, and a batch split into host
/// submissions, change nothing.
#[test]
fn list_chunks_and_blocks_do_not_change_the_answer() {
    let g = random_soup(500, 3, 0.5);
    let rays = random_rays(5000, 9);
    // The plan really has middle chunks (neither first nor last), so the carry runs.
    let steps = tuvcast::gpu::plan::ray_steps(5000, 500, false, 37, 64 * 37, u32::MAX);
    assert!(steps.iter().any(|s| !s.first_chunk && !s.last_chunk));
    assert_eq!(steps.iter().filter(|s| s.ray_first == 0).count(), 14);
    let mut whole = renderer(
        RayCasterOptions::default().with_max_tests_per_dispatch(u64::MAX / 2),
        Accel::None,
    );
    let s = whole.upload(&g).unwrap();
    let a = whole.cast_rays(&s, &rays).unwrap();
    let mut split = renderer(
        RayCasterOptions::default()
            .with_max_chunk(37)
            .with_max_tests_per_dispatch(64 * 37),
        Accel::None,
    );
    split.set_tests_per_submit(200_000);
    let s2 = split.upload(&g).unwrap();
    let b = split.cast_rays(&s2, &rays).unwrap();
    assert_eq!(bits(&a.hits), bits(&b.hits));
    check(&g, &rays, &a.hits);
}

/// On the BVH path, small ray blocks and a batch split into host submissions change nothing,
/// and equal the list.
#[test]
fn bvh_blocks_do_not_change_the_answer() {
    let g = random_soup(500, 3, 0.5);
    let rays = random_rays(5000, 9);
    let mut list = renderer(Default::default(), Accel::None);
    let s = list.upload(&g).unwrap();
    let a = list.cast_rays(&s, &rays).unwrap();
    let mut split = renderer(
        RayCasterOptions::default().with_max_tests_per_dispatch(64 * 37),
        Accel::Bvh,
    );
    split.set_tests_per_submit(20_000);
    let s2 = split.upload(&g).unwrap();
    let b = split.cast_rays(&s2, &rays).unwrap();
    assert_eq!(bits(&a.hits), bits(&b.hits));
}

/// Mesa 22.3 lavapipe ends an invocation after 65,535 loop iterations: with 70,000 triangles
/// of which only the last is in the rays' way, an unchunked loop would miss.
#[test]
fn last_of_seventy_thousand_triangles_is_tested_on_list_and_bvh() {
    let n = 70_000u32;
    let g = tuvcast::procedural::last_one_visible(n);
    let rays: Vec<RayDesc> = (0..64)
        .map(|i| RayDesc::new([(i as f32 / 64.0 - 0.5) * 0.5, -0.2, 2.0], [0.0, 0.0, -1.0]))
        .collect();
    for accel in PATHS {
        let mut r = renderer(Default::default(), accel);
        let s = r.upload(&g).unwrap();
        let res = r.cast_rays(&s, &rays).unwrap();
        assert!(
            res.hits.iter().all(|h| h.id == n - 1),
            "{accel:?}: {:?}",
            res.hits.iter().map(|h| h.id).collect::<Vec<_>>()
        );
        // The normal is in the file's vertex order: (1,0,0)-(-1,0,0) × (0,2,0) → +z.
        assert_eq!(res.hits[0].normal, [0.0, 0.0, 1.0]);
    }
}

/// The encode-style path with the caller's own buffers equals the slice path bit for bit.
#[test]
fn buffer_path_equals_slice_path() {
    let g = icosphere(2);
    let mut rays = random_rays(777, 21);
    rays[5].dir = [0.0; 3]; // one invalid ray
    let mut r = renderer(Default::default(), Accel::Auto);
    let s = r.upload(&g).unwrap();
    let from_slice = r.cast_rays(&s, &rays).unwrap();
    assert_eq!(from_slice.invalid_rays, 1);

    let (device, queue) = (r.device().clone(), r.queue().clone());
    use wgpu::BufferUsages as U;
    let rays_buf = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("my rays"),
        size: rays.len() as u64 * RAY_BYTES,
        usage: U::STORAGE | U::COPY_DST,
        mapped_at_creation: false,
    });
    queue.write_buffer(&rays_buf, 0, bytemuck::cast_slice(&rays));
    let hits_buf = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("my hits"),
        size: rays.len() as u64 * 32,
        usage: U::STORAGE | U::COPY_SRC,
        mapped_at_creation: false,
    });
    let back = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("my readback"),
        size: hits_buf.size(),
        usage: U::MAP_READ | U::COPY_DST,
        mapped_at_creation: false,
    });
    let mut batch = RayBatch::new(&device, Default::default()).unwrap();
    batch
        .prepare(&device, &queue, &s, &rays_buf, rays.len() as u32, &hits_buf)
        .unwrap();
    let mut enc = device.create_command_encoder(&Default::default());
    batch.encode(&mut enc).unwrap();
    enc.copy_buffer_to_buffer(&hits_buf, 0, &back, 0, hits_buf.size());
    queue.submit([enc.finish()]);
    let from_buffer = read_hits(&device, &back, rays.len()).unwrap();
    assert_eq!(
        bytemuck::cast_slice::<RayHit, u32>(&from_buffer),
        bytemuck::cast_slice::<RayHit, u32>(&from_slice.hits)
    );
    assert_eq!(from_buffer.iter().filter(|h| h.is_invalid()).count(), 1);

    // Re-preparing the same batch size does not grow the parameter buffer.
    let before = batch.scratch_bytes();
    for _ in 0..3 {
        batch
            .prepare(&device, &queue, &s, &rays_buf, rays.len() as u32, &hits_buf)
            .unwrap();
    }
    assert_eq!(batch.scratch_bytes(), before);
    let slice_scratch = r.ray_scratch_bytes();
    r.cast_rays(&s, &rays).unwrap();
    r.cast_rays(&s, &rays[..100]).unwrap();
    assert_eq!(
        r.ray_scratch_bytes(),
        slice_scratch,
        "the slice path reuses its buffers"
    );

    // Wrong buffers are errors, not panics.
    let no_storage = device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: rays_buf.size(),
        usage: U::COPY_DST,
        mapped_at_creation: false,
    });
    let e = batch
        .prepare(
            &device,
            &queue,
            &s,
            &no_storage,
            rays.len() as u32,
            &hits_buf,
        )
        .unwrap_err();
    assert!(e.to_string().contains("STORAGE"), "{e}");
    let e = batch
        .prepare(
            &device,
            &queue,
            &s,
            &rays_buf,
            rays.len() as u32 + 1,
            &hits_buf,
        )
        .unwrap_err();
    assert!(e.to_string().contains("bytes"), "{e}");
    let e = batch
        .prepare(
            &device,
            &queue,
            &s,
            &rays_buf,
            rays.len() as u32,
            &no_storage,
        )
        .unwrap_err();
    assert!(e.to_string().contains("hits"), "{e}");
    let fresh = RayBatch::new(&device, Default::default()).unwrap();
    let mut enc = device.create_command_encoder(&Default::default());
    assert!(fresh.encode(&mut enc).is_err(), "encode before prepare");
}

fn npy_f32(path: &std::path::Path) -> (Vec<usize>, Vec<f32>) {
    let bytes = std::fs::read(path).unwrap();
    let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
    let shape = npy.shape().iter().map(|&s| s as usize).collect();
    (shape, npy.into_vec::<f32>().unwrap())
}

fn npy_u32(path: &std::path::Path) -> (Vec<usize>, Vec<u32>) {
    let bytes = std::fs::read(path).unwrap();
    let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
    let shape = npy.shape().iter().map(|&s| s as usize).collect();
    (shape, npy.into_vec::<u32>().unwrap())
}

#[test]
fn cli_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let scene_path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/default.glb");
    let scene = tuvcast::load(&scene_path, &Default::default()).unwrap();
    let g = scene.geometry();
    let b = g.bounds();
    let c = b.center().as_vec3();
    // Rays from outside the bounds toward the centre, plus one invalid ray.
    let mut rays = random_rays(400, 2);
    let radius = (0.5 * b.diagonal()) as f32;
    for r in &mut rays {
        r.origin = (Vec3::from(r.origin) * radius + c).to_array();
    }
    rays[3].dir = [f32::NAN, 0.0, 0.0];

    for cols in [6usize, 8] {
        let mut flat = Vec::new();
        for r in &rays {
            flat.extend(r.origin);
            flat.extend(r.dir);
            if cols == 8 {
                flat.extend([0.0, 1e30]);
            }
        }
        let rays_path = dir.path().join(format!("rays{cols}.npy"));
        std::fs::write(
            &rays_path,
            tuvcast::io::encode_npy(&[rays.len(), cols], &flat).unwrap(),
        )
        .unwrap();
        let out = dir.path().join(format!("hits{cols}.npy"));
        let o = crate::common::cli::tuvcast()
            .arg("rays")
            .arg(&scene_path)
            .arg(&rays_path)
            .arg("-o")
            .arg(&out)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "{stdout}{}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(stdout.contains("invalid rays: 1"), "{stdout}");
        let (shape, data) = npy_f32(&out);
        assert_eq!(shape, [rays.len(), 6]);
        let (ishape, ids) = npy_u32(&dir.path().join(format!("hits{cols}_ids.npy")));
        assert_eq!(ishape, [rays.len()]);
        let hits: Vec<RayHit> = ids
            .iter()
            .zip(data.chunks_exact(6))
            .enumerate()
            .map(|(i, (&id, d))| RayHit {
                t: d[0],
                u: d[1],
                v: d[2],
                id,
                normal: [d[3], d[4], d[5]],
                flags: u32::from(i == 3),
            })
            .collect();
        let mut valid_rays = rays.clone();
        valid_rays.remove(3);
        let mut valid_hits = hits.clone();
        assert_eq!(valid_hits.remove(3).id, MISS_ID);
        if cols == 8 {
            for r in &mut valid_rays {
                r.t_max = 1e30;
            }
        }
        let st = check(&g, &valid_rays, &valid_hits);
        assert!(
            st.hits > 100 && st.excluded * 20 < valid_rays.len(),
            "hits {}, excluded {}",
            st.hits,
            st.excluded
        );
    }

    // Bad input: wrong shape is an error (exit 2), and no output is written.
    let bad = dir.path().join("bad.npy");
    std::fs::write(&bad, tuvcast::io::encode_npy(&[2, 5], &[0f32; 10]).unwrap()).unwrap();
    let out = dir.path().join("never.npy");
    let o = crate::common::cli::tuvcast()
        .args([
            "rays".as_ref(),
            scene_path.as_os_str(),
            bad.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("(N, 6)"));
    assert!(!out.exists());
}
