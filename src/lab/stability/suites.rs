//! The six suites' scenes and rays (see [`super`] for what each is meant to break): all
//! deterministic, generated from fixed seeds.

use glam::{DVec3, Vec3};

use super::Case;
use crate::lab::accuracy::{ray, ray_to};
use crate::lab::count::Ray32;
use crate::procedural::{icosphere, SplitMix64};
use crate::scene::Geometry;

fn unit(rng: &mut SplitMix64) -> DVec3 {
    loop {
        let v = DVec3::new(
            rng.next_f32() as f64,
            rng.next_f32() as f64,
            rng.next_f32() as f64,
        ) * 2.0
            - 1.0;
        let l = v.length();
        if l > 0.1 && l <= 1.0 {
            return v / l;
        }
    }
}

/// Every edge shared by two triangles (its two vertex indices, in first-seen order), and
/// the vertices all of whose edges are shared.
fn interior(g: &Geometry) -> (Vec<(u32, u32)>, Vec<u32>) {
    let mut uses: std::collections::HashMap<(u32, u32), u32> = std::collections::HashMap::new();
    let mut order = Vec::new();
    for t in &g.triangles {
        for k in 0..3 {
            let e = (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3]));
            let n = uses.entry(e).or_default();
            if *n == 0 {
                order.push(e);
            }
            *n += 1;
        }
    }
    let mut boundary = vec![false; g.positions.len()];
    for (&(a, b), &n) in &uses {
        if n != 2 {
            boundary[a as usize] = true;
            boundary[b as usize] = true;
        }
    }
    let edges = order.into_iter().filter(|e| uses[e] == 2).collect();
    let verts = (0..g.positions.len() as u32)
        .filter(|&v| !boundary[v as usize])
        .collect();
    (edges, verts)
}

/// Rays from `eyes` at every vertex and at points 1/2 and 1/3 along every edge (computed in
/// f32 from the vertices), at most `max` rays.
fn edge_and_vertex_rays(g: &Geometry, eyes: &[DVec3], max: usize) -> Vec<Ray32> {
    let (edges, verts) = interior(g);
    let mut targets: Vec<Vec3> = verts.iter().map(|&v| g.positions[v as usize]).collect();
    for (a, b) in edges {
        let (pa, pb) = (g.positions[a as usize], g.positions[b as usize]);
        targets.push((pa + pb) * 0.5);
        targets.push(pa + (pb - pa) * (1.0 / 3.0));
    }
    let mut rays = Vec::new();
    for (i, t) in targets.iter().enumerate() {
        let eye = eyes[i % eyes.len()];
        rays.push(ray_to(eye, t.as_dvec3()));
    }
    let step = rays.len().div_ceil(max).max(1);
    rays.into_iter().step_by(step).collect()
}

/// A cube [-1, 1]³ with each face split into n×n quads of 2 triangles (shared vertices).
pub fn split_cube(n: u32) -> Geometry {
    let mut pos = Vec::new();
    let mut tris = Vec::new();
    let mut index = std::collections::HashMap::new();
    let mut vid = |p: [i32; 3], pos: &mut Vec<Vec3>| {
        *index.entry(p).or_insert_with(|| {
            pos.push(Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32) * (2.0 / n as f32) - 1.0);
            pos.len() as u32 - 1
        })
    };
    let n = n as i32;
    for axis in 0..3 {
        for side in [0, n] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            for i in 0..n {
                for j in 0..n {
                    let mut q = [[0i32; 3]; 4];
                    for (k, (di, dj)) in [(0, 0), (1, 0), (1, 1), (0, 1)].into_iter().enumerate() {
                        q[k][axis] = side;
                        q[k][u] = i + di;
                        q[k][v] = j + dj;
                    }
                    let ids: Vec<u32> = q.iter().map(|&p| vid(p, &mut pos)).collect();
                    let (a, b, c, d) = (ids[0], ids[1], ids[2], ids[3]);
                    if side == 0 {
                        tris.extend([[a, c, b], [a, d, c]]);
                    } else {
                        tris.extend([[a, b, c], [a, c, d]]);
                    }
                }
            }
        }
    }
    Geometry::new(pos, tris)
}

/// 64 triangles around the vertex at the origin, a slightly non-planar fan in z ≈ 0.
pub fn fan(n: u32) -> Geometry {
    let mut pos = vec![Vec3::ZERO];
    for i in 0..n {
        let th = std::f64::consts::TAU * i as f64 / n as f64;
        let z = 0.05 * (3.0 * th).sin();
        pos.push(DVec3::new(th.cos(), th.sin(), z).as_vec3());
    }
    let tris = (0..n).map(|i| [0, 1 + i, 1 + (i + 1) % n]).collect();
    Geometry::new(pos, tris)
}

/// Suite 1.
pub fn watertight() -> Vec<Case> {
    let eyes = [
        DVec3::new(0.31, 0.47, 3.1),
        DVec3::new(-2.3, 1.7, 1.9),
        DVec3::new(1.3, -2.9, -0.7),
    ];
    let mut out = Vec::new();
    let ico = icosphere(3);
    out.push(Case {
        suite: "watertight",
        name: "icosphere-1280".into(),
        param: 0.0,
        rays: edge_and_vertex_rays(&ico, &eyes, 4000),
        geometry: ico,
        t_min: 0.0,
    });
    let cube = split_cube(8);
    let mut rays = edge_and_vertex_rays(&cube, &eyes, 3000);
    // Axis-aligned rays along the grid lines: exact ties in the reference.
    for i in 0..=16 {
        for j in 0..=16 {
            let (x, y) = (i as f32 / 8.0 - 1.0, j as f32 / 8.0 - 1.0);
            rays.push(ray(Vec3::new(x * 0.999, y, 5.0), Vec3::new(0.0, 0.0, -1.0)));
            rays.push(ray(Vec3::new(x, y * 0.999, 5.0), Vec3::new(0.0, 0.0, -1.0)));
            rays.push(ray(
                Vec3::new(x * 0.75, 5.0, y * 0.75),
                Vec3::new(0.0, -1.0, 0.0),
            ));
        }
    }
    out.push(Case {
        suite: "watertight",
        name: "split-cube-768".into(),
        param: 0.0,
        rays,
        geometry: cube,
        t_min: 0.0,
    });
    let f = fan(64);
    let fan_eyes = [
        DVec3::new(0.11, 0.07, 2.0),
        DVec3::new(-0.4, 0.3, 1.5),
        DVec3::new(0.2, -0.1, -1.8),
    ];
    let mut rays = edge_and_vertex_rays(&f, &fan_eyes, 2000);
    for k in 0..16 {
        // The centre vertex, straight down and from many sides.
        let eye = DVec3::new(
            (k as f64 * 0.7).cos(),
            (k as f64 * 0.7).sin(),
            1.0 + k as f64 * 0.1,
        );
        rays.push(ray_to(eye, DVec3::ZERO));
    }
    rays.push(ray(Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.0, -1.0)));
    out.push(Case {
        suite: "watertight",
        name: "fan-64".into(),
        param: 0.0,
        rays,
        geometry: f,
        t_min: 0.0,
    });
    out
}

/// Suite 2: a quad in z = 0 split along its diagonal, hit at angle θ from its plane.
pub fn grazing() -> Vec<Case> {
    let g = Geometry::new(
        vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    );
    let mut out = Vec::new();
    for e in 1..=7 {
        let th = 10f64.powi(-e);
        let mut rng = SplitMix64(e as u64);
        let mut rays = Vec::new();
        for k in 0..400 {
            let p = DVec3::new(
                rng.next_f32() as f64 * 1.6 - 0.8,
                rng.next_f32() as f64 * 1.6 - 0.8,
                0.0,
            );
            // Every fourth ray aims at the shared diagonal.
            let p = if k % 4 == 0 {
                DVec3::new(p.x, p.x, 0.0)
            } else {
                p
            };
            let az = rng.next_f32() as f64 * std::f64::consts::TAU;
            let d = DVec3::new(th.cos() * az.cos(), th.cos() * az.sin(), -th.sin());
            rays.push(ray((p - d * 0.5).as_vec3(), d.as_vec3()));
        }
        out.push(Case {
            suite: "grazing",
            name: format!("theta-1e-{e}"),
            param: th,
            geometry: g.clone(),
            rays,
            t_min: 0.0,
        });
    }
    out
}

fn sphere_rays(g: &Geometry, centre: DVec3, radius: f64, n: usize, seed: u64) -> Vec<Ray32> {
    let mut rng = SplitMix64(seed);
    let eye = centre + DVec3::new(0.3, 0.4, 3.0) * radius;
    let _ = g;
    (0..n)
        .map(|_| ray_to(eye, centre + unit(&mut rng) * radius * 0.9))
        .collect()
}

/// Suite 3: the icosphere and the viewpoint translated by 10^k, k = 0, 2 … 7.
pub fn far() -> Vec<Case> {
    let base = icosphere(2);
    [0, 2, 3, 4, 5, 6, 7]
        .into_iter()
        .map(|k| {
            let off = if k == 0 { 0.0 } else { 10f64.powi(k) };
            let shift = DVec3::new(1.0, 0.6, -0.8) * off;
            let mut g = base.clone();
            for p in &mut g.positions {
                *p = (p.as_dvec3() + shift).as_vec3();
            }
            let rays = sphere_rays(&g, shift, 1.0, 500, k as u64);
            Case {
                suite: "far",
                name: format!("offset-1e{k}"),
                param: off,
                geometry: g,
                rays,
                t_min: 0.0,
            }
        })
        .collect()
}

/// Suite 4: the icosphere scaled by 10^k, k = -6 … 6, viewed from 3 radii away.
pub fn scale() -> Vec<Case> {
    let base = icosphere(2);
    (-6..=6)
        .step_by(2)
        .map(|k| {
            let s = 10f64.powi(k);
            let mut g = base.clone();
            for p in &mut g.positions {
                *p = (p.as_dvec3() * s).as_vec3();
            }
            let rays = sphere_rays(&g, DVec3::ZERO, s, 500, (100 + k) as u64);
            Case {
                suite: "scale",
                name: format!("scale-1e{k}"),
                param: s,
                geometry: g,
                rays,
                t_min: 0.0,
            }
        })
        .collect()
}

/// Suite 5: degenerate triangles (ids 0–3) and the 2e-4 right triangle (id 4).
pub fn degenerate() -> Vec<Case> {
    let p = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    let pos = vec![
        // 0: zero area (one point three times)
        p(0.0, 0.0, 0.0),
        // 1: collinear
        p(-1.0, -1.0, 0.0),
        p(1.0, 1.0, 0.0),
        p(0.5, 0.5, 0.0),
        // 2: repeated vertex
        p(-1.0, 1.0, 0.0),
        p(1.0, -1.0, 0.0),
        // 4: legs of 2e-4, at x = 3
        p(3.0, 0.0, 0.0),
        p(3.0002, 0.0, 0.0),
        p(3.0, 0.0002, 0.0),
    ];
    let g = Geometry::new(
        pos,
        vec![[0, 0, 0], [1, 2, 3], [4, 5, 5], [4, 4, 5], [6, 7, 8]],
    );
    let mut rays = Vec::new();
    let down = Vec3::new(0.0, 0.0, -1.0);
    for k in 0..64 {
        let f = k as f32 / 63.0 * 2.0 - 1.0;
        // Along the degenerate segments, straight down and slanted.
        rays.push(ray(p(f, f, 1.0), down));
        rays.push(ray(p(-f, f, 1.0), down));
        rays.push(ray_to(
            DVec3::new(0.3, -0.2, 1.0),
            DVec3::new(f as f64, f as f64, 0.0),
        ));
    }
    rays.push(ray(p(0.0, 0.0, 1.0), down));
    let dead_centre = rays.len();
    let c = (g.positions[6] + g.positions[7] + g.positions[8]) / 3.0;
    rays.push(ray(c + Vec3::Z, down));
    let mut out = vec![Case {
        suite: "degenerate",
        name: "zero-area-collinear-repeated".into(),
        param: 0.0,
        geometry: g.clone(),
        rays: rays[..dead_centre].to_vec(),
        t_min: 0.0,
    }];
    out.push(Case {
        suite: "degenerate",
        name: "right-triangle-2e-4".into(),
        param: 2e-4,
        geometry: g,
        rays: rays[dead_centre..].to_vec(),
        t_min: 0.0,
    });
    out
}

/// Suite 6: rays from points on icosphere triangles (barycentric points in f32), leaving
/// outward (into empty space) and inward (to hit the far side). The start triangle's id is
/// [`surface_start_triangle`]'s.
pub fn surface() -> Vec<Case> {
    let g = icosphere(2);
    let mut rng = SplitMix64(6);
    let mut rays = Vec::new();
    for i in 0..600 {
        let tri = i % g.triangle_count();
        let [a, b, c] = g.triangle(tri);
        let (u, v) = (rng.next_f32() * 0.5, rng.next_f32() * 0.5);
        let pnt = a + (b - a) * u + (c - a) * v;
        let n = (b - a).cross(c - a).normalize().as_dvec3();
        let mut d = unit(&mut rng);
        if (d.dot(n) > 0.0) != (i % 2 == 0) {
            d = -d;
        }
        rays.push(ray(pnt, d.as_vec3()));
    }
    vec![Case {
        suite: "surface",
        name: "start-on-icosphere".into(),
        param: 0.0,
        geometry: g,
        rays,
        t_min: 0.0,
    }]
}

/// The triangle ray `i` of [`surface`] starts on.
pub fn surface_start_triangle(case: &Case, i: usize) -> u32 {
    (i % case.geometry.triangle_count()) as u32
}
