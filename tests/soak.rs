//! Soak: 1,000 renders in one process over a mix of scenes and image sizes, alternating fresh
//! uploads with `GpuScene::update` of one long-lived scene. Identical inputs must give
//! bit-identical outputs, and the resident set must not grow: RSS after the last iteration is
//! within `RSS_BOUND_MIB` of RSS after iteration 100 (by then every buffer size has been seen
//! and the allocators have warmed up). Fails, never skips, without an adapter.
//!
//! A test binary of its own, not a module of `tests/gpu`: RSS is the whole process's, so any
//! test running beside it in the same process (the harness runs tests in parallel threads)
//! would add its own allocations to the measurement and could fail the bound.

use std::collections::HashMap;
use std::hash::{Hash, Hasher};
use std::path::Path;
use std::time::Instant;

use glam::{DVec3, Vec3};
use tuvcast::{Camera, Geometry, GpuScene, LoadOptions, RenderOptions, Renderer};

const ITERATIONS: usize = 1000;
const RSS_BOUND_MIB: f64 = 8.0;

fn rss_kib() -> u64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = s
        .lines()
        .find(|l| l.starts_with("VmRSS:"))
        .expect("VmRSS in /proc/self/status");
    line.split_whitespace().nth(1).unwrap().parse().unwrap()
}

fn soup(n: usize, seed: u64) -> Geometry {
    let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 40) as f32 / (1u64 << 24) as f32 - 0.5
    };
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for i in 0..n as u32 {
        let c = Vec3::new(next(), next(), next() * 0.5);
        for _ in 0..3 {
            positions.push(c + Vec3::new(next(), next(), next()) * 0.4);
        }
        triangles.push([3 * i, 3 * i + 1, 3 * i + 2]);
    }
    Geometry::new(positions, triangles)
}

fn asset(name: &str) -> Geometry {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets")
        .join(name);
    tuvcast::load(&p, &LoadOptions::default())
        .unwrap()
        .geometry()
}

fn digest(f: &tuvcast::Frame) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    (f.width, f.height).hash(&mut h);
    f.ids.hash(&mut h);
    for (t, uv) in f.t.iter().zip(&f.uv) {
        (t.to_bits(), uv[0].to_bits(), uv[1].to_bits()).hash(&mut h);
    }
    h.finish()
}

#[test]
fn a_thousand_renders_keep_memory_flat_and_outputs_identical() {
    let mut r = Renderer::new(Default::default()).unwrap_or_else(|e| {
        panic!("cannot create the renderer (GPU tests fail, not skip, without an adapter): {e}")
    });
    let scenes = [
        soup(1, 1),
        soup(40, 2),
        soup(300, 3),
        asset("triangle_asym.gltf"),
        asset("fan.gltf"),
        asset("transforms.gltf"),
        Geometry::default(),
    ];
    let sizes = [(32, 24), (24, 32), (40, 30), (16, 16), (33, 7)];
    let cameras: Vec<Vec<Camera>> = scenes
        .iter()
        .map(|g| {
            sizes
                .iter()
                .map(|&(w, h)| {
                    let b = g.bounds();
                    let (c, d) = if b.is_empty() {
                        (DVec3::ZERO, 1.0)
                    } else {
                        (b.center(), b.diagonal().max(1e-3))
                    };
                    let c2w =
                        tuvcast::look_at(c + DVec3::new(0.3, 0.2, 1.0) * d * 1.5, c, DVec3::Y)
                            .unwrap();
                    Camera::perspective_vfov(w, h, 50.0, c2w).unwrap()
                })
                .collect()
        })
        .collect();

    let mut long_lived = GpuScene::upload(r.device(), r.queue(), &scenes[0]).unwrap();
    let mut expected: HashMap<(usize, usize), u64> = HashMap::new();
    let mut hits = 0usize;
    let (mut rss_100, mut rss_peak) = (0, 0);
    let start = Instant::now();
    for i in 0..ITERATIONS {
        let s = i % scenes.len();
        let z = (i / scenes.len()) % sizes.len();
        let frame = if i % 2 == 0 {
            let fresh = r.upload(&scenes[s]).unwrap();
            r.render(&fresh, &cameras[s][z], &RenderOptions::default())
                .unwrap()
        } else {
            long_lived
                .update(r.device(), r.queue(), &scenes[s])
                .unwrap();
            r.render(&long_lived, &cameras[s][z], &RenderOptions::default())
                .unwrap()
        };
        assert_eq!((frame.width, frame.height), sizes[z]);
        hits += frame.hit_count();
        let d = digest(&frame);
        let want = *expected.entry((s, z)).or_insert(d);
        assert_eq!(
            d, want,
            "iteration {i}: scene {s} at {:?} differs from its first render",
            sizes[z]
        );
        let rss = rss_kib();
        rss_peak = rss_peak.max(rss);
        if i + 1 == 100 {
            rss_100 = rss;
        }
    }
    let rss_end = rss_kib();
    let secs = start.elapsed().as_secs_f64();
    let growth = (rss_end as f64 - rss_100 as f64) / 1024.0;
    eprintln!(
        "soak: {ITERATIONS} renders in {secs:.1} s ({} scene/size pairs); VmRSS after 100: {:.1} MiB, \
         after {ITERATIONS}: {:.1} MiB (growth {growth:+.2} MiB, bound {RSS_BOUND_MIB} MiB), peak {:.1} MiB",
        expected.len(),
        rss_100 as f64 / 1024.0,
        rss_end as f64 / 1024.0,
        rss_peak as f64 / 1024.0
    );
    assert_eq!(expected.len(), scenes.len() * sizes.len());
    assert!(hits > 0);
    assert!(
        growth <= RSS_BOUND_MIB,
        "RSS grew by {growth:.2} MiB between iterations 100 and {ITERATIONS}"
    );
}
