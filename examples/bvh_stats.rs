//! BVH build and traversal figures on generated scenes.
//!
//! `cargo run --release --example bvh_stats [-- STEP]`: a 1M-triangle UV sphere and a 100k
//! random soup, seen by a 1024×768 framing camera; every STEP-th pixel in each direction is
//! cast (default 4, so 256×192 rays) on the CPU with the same traversal the shader runs.
//! A few rays are also checked against the brute-force loop.

use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;
use tuvcast::accel::{brute_force, BuildConfig, Bvh, TraversalStats};
// Möller–Trumbore, f32, double-sided; rejects a det below its own rounding error.
use tuvcast::lab::mirror::mt_det_rel as mt;
use tuvcast::{Camera, Geometry};

fn uv_sphere(rings: u32, segments: u32) -> Geometry {
    let mut pos = Vec::with_capacity(((rings + 1) * segments) as usize);
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            pos.push(Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            ));
        }
    }
    let idx = |r: u32, s: u32| r * segments + s % segments;
    let mut tris = Vec::with_capacity((2 * rings * segments) as usize);
    for r in 0..rings {
        for s in 0..segments {
            tris.push([idx(r, s), idx(r + 1, s), idx(r + 1, s + 1)]);
            tris.push([idx(r, s), idx(r + 1, s + 1), idx(r, s + 1)]);
        }
    }
    Geometry::new(pos, tris)
}

fn soup(n: usize, seed: u64) -> Geometry {
    let mut state = seed;
    let mut f = move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
    };
    let mut pos = Vec::with_capacity(3 * n);
    for _ in 0..n {
        let c = Vec3::new(f(), f(), f()) * 10.0;
        for _ in 0..3 {
            pos.push(c + Vec3::new(f(), f(), f()) * 0.4);
        }
    }
    let tris = (0..n as u32)
        .map(|i| [3 * i, 3 * i + 1, 3 * i + 2])
        .collect();
    Geometry::new(pos, tris)
}

fn report(name: &str, g: &Geometry, step: u32) {
    println!("== {name}: {} triangles", g.triangle_count());
    for parallel in [true, false] {
        let cfg = BuildConfig::default().with_parallel(parallel);
        let t = Instant::now();
        let bvh = Bvh::build(g, &cfg).unwrap();
        let outer = t.elapsed();
        let s = bvh.stats();
        println!(
            "  build ({}): {:.1} ms (in build: {:.1} ms)",
            if parallel {
                format!("rayon, {} threads", rayon::current_num_threads())
            } else {
                "1 thread".into()
            },
            outer.as_secs_f64() * 1e3,
            s.build_time.as_secs_f64() * 1e3
        );
        if !parallel {
            continue;
        }
        println!(
            "  nodes {} (leaves {}), depth {} (stack {}), depth fallbacks {}, SAH cost {:.2}",
            s.node_count,
            s.leaf_count,
            s.depth,
            tuvcast::accel::MAX_STACK,
            s.depth_fallbacks,
            s.sah_cost
        );
        println!(
            "  GPU bytes {} ({:.1} MiB, {:.2} B/triangle; positions not counted)",
            bvh.gpu_bytes(),
            bvh.gpu_bytes() as f64 / (1 << 20) as f64,
            bvh.bytes_per_triangle()
        );

        // The framing camera fits the bounding box's sphere, so a sphere fills only part of
        // the view; the close camera puts the eye at 1.6 bounding radii, where it fills it.
        for close in [false, true] {
            println!("  camera: {}", if close { "close" } else { "framing" });
            cast(g, &bvh, step, close);
        }
    }
}

fn cast(g: &Geometry, bvh: &Bvh, step: u32, close: bool) {
    let b = g.bounds();
    let cam = if close {
        let c = b.center();
        let r = 0.5 * (b.max - b.min).min_element();
        let eye = c + glam::DVec3::new(0.55, 0.45, 1.0).normalize() * r * 1.6;
        let c2w = tuvcast::look_at(eye, c, glam::DVec3::Y).unwrap();
        Camera::perspective_vfov(1024, 768, 60.0, c2w).unwrap()
    } else {
        Camera::framing(&b, 1024, 768).unwrap()
    };
    let rg = cam.ray_gen();
    let rays: Vec<(Vec3, Vec3)> = (0..768)
        .step_by(step as usize)
        .flat_map(|row| (0..1024).step_by(step as usize).map(move |col| (col, row)))
        .map(|(col, row)| {
            let (x, y) = (col as f32, row as f32);
            let o = rg.o0 + rg.o_dx * x + rg.o_dy * y;
            let d = (rg.d0 + rg.d_dx * x + rg.d_dy * y).normalize();
            (o, d)
        })
        .collect();
    let t = Instant::now();
    // (all rays, hitting rays only, hit count)
    let zero = || (TraversalStats::default(), TraversalStats::default(), 0u64);
    let (all, hit, hits) = rays
        .par_iter()
        .map(|&(o, d)| {
            let mut st = TraversalStats::default();
            let h = bvh.intersect_counted(&g.positions, o, d, 0.0, f32::INFINITY, mt, &mut st);
            match h {
                Some(_) => (st, st, 1),
                None => (st, TraversalStats::default(), 0),
            }
        })
        .reduce(zero, |mut a, b| {
            a.0 += b.0;
            a.1 += b.1;
            (a.0, a.1, a.2 + b.2)
        });
    let dt = t.elapsed().as_secs_f64();
    let n = rays.len() as f64;
    let per = |s: &TraversalStats, n: f64| {
        format!(
            "{:.1} nodes visited, {:.1} boxes, {:.2} triangles tested",
            s.nodes_visited as f64 / n,
            s.boxes_tested as f64 / n,
            s.triangles_tested as f64 / n
        )
    };
    println!(
        "  {} rays ({}×{} of 1024×768), {:.1}% hit; CPU {:.2} Mrays/s",
        rays.len(),
        1024 / step,
        768 / step,
        100.0 * hits as f64 / n,
        n / dt / 1e6
    );
    println!("    per ray, all rays:  {}", per(&all, n));
    println!(
        "    per ray, hits only: {}",
        per(&hit, (hits as f64).max(1.0))
    );

    // Spot check against the brute-force loop (1M tests a ray, so only a few).
    let check: Vec<_> = rays.iter().step_by(rays.len() / 48).collect();
    let mismatches = check
        .par_iter()
        .filter(|&&&(o, d)| {
            let a = brute_force(g, o, d, 0.0, f32::INFINITY, mt);
            let b = bvh.intersect(&g.positions, o, d, 0.0, f32::INFINITY, mt);
            a.map(|h| (h.t.to_bits(), h.u.to_bits(), h.v.to_bits(), h.id))
                != b.map(|h| (h.t.to_bits(), h.u.to_bits(), h.v.to_bits(), h.id))
        })
        .count();
    println!(
        "  brute-force check: {} rays, {mismatches} mismatches",
        check.len()
    );
}

fn main() {
    let step: u32 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(4)
        .max(1);
    report("UV sphere", &uv_sphere(500, 1000), step);
    report("random soup", &soup(100_000, 0x5EED), step);
}
