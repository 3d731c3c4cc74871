//! The exact reference and the accuracy metrics of the intersection methods.
//!
//! The reference takes the f32 rays and vertices the GPU receives as exact inputs. Inside or
//! outside is decided with exact predicates (the `robust` crate): the sign of
//! `d · ((P − o) × (Q − o))` for each edge PQ, as `orient3d(d, P − o, Q − o, 0)` (the f64
//! differences of f32 values are exact while their exponents lie within 29 bits of each other,
//! which every suite keeps). A ray hits a triangle where the three signs agree, zeros counting
//! as inside (so a ray through a shared edge hits both neighbours, and through a shared vertex
//! all of them); a zero-area triangle, or a ray in the triangle's plane, never hits. Whether
//! t > 0 is exact too (`orient3d(A, B, C, o)`); t, u and v themselves come from f64.
//!
//! Per method ([`Metrics`]): holes (the method reports fewer triangles than the reference has
//! surface crossings, or misses a ray the reference hits), false hits, double hits (more than
//! one triangle reported for one crossing), t relative error and (u, v) absolute error (p50,
//! p99, max; t also in f32 ulps), and non-finite outputs.

use glam::{DVec3, Vec3};
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::frame::MISS_ID;
use crate::lab::count::{CountOut, Ray32};
use crate::methods::Method;
use crate::methods::{self, Arith, TriInput};
use crate::scene::Geometry;

/// One triangle the exact reference says the ray hits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactHit {
    pub id: u32,
    /// The ray meets the triangle's front face (counter-clockwise seen from the origin; the
    /// other way for a mirrored instance), which is what a culling method keeps.
    pub front: bool,
    pub t: f64,
    pub u: f64,
    pub v: f64,
}

fn c3(v: DVec3) -> robust::Coord3D<f64> {
    robust::Coord3D {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn degenerate(a: DVec3, b: DVec3, c: DVec3) -> bool {
    let o2 = |p: DVec3, q: DVec3, r: DVec3, i: usize, j: usize| {
        robust::orient2d(
            robust::Coord { x: p[i], y: p[j] },
            robust::Coord { x: q[i], y: q[j] },
            robust::Coord { x: r[i], y: r[j] },
        )
    };
    o2(a, b, c, 0, 1) == 0.0 && o2(a, b, c, 1, 2) == 0.0 && o2(a, b, c, 2, 0) == 0.0
}

/// Every triangle of `geom` that `ray` hits with `t_min < t < t_max`, by exact predicates
/// (see the module docs).
pub fn exact_hits(geom: &Geometry, ray: &Ray32, t_min: f64, t_max: f64) -> Vec<ExactHit> {
    let o = ray.orig.as_dvec3();
    let d = ray.dir.as_dvec3();
    let zero = c3(DVec3::ZERO);
    let mut out = Vec::new();
    for id in 0..geom.triangle_count() {
        let [a, b, c] = geom.triangle(id).map(|p| p.as_dvec3());
        let (pa, pb, pc) = (a - o, b - o, c - o);
        let s = [
            robust::orient3d(c3(d), c3(pa), c3(pb), zero),
            robust::orient3d(c3(d), c3(pb), c3(pc), zero),
            robust::orient3d(c3(d), c3(pc), c3(pa), zero),
        ];
        let inside = (s.iter().all(|&x| x >= 0.0) || s.iter().all(|&x| x <= 0.0))
            && s.iter().any(|&x| x != 0.0);
        if !inside || degenerate(a, b, c) {
            continue;
        }
        // Exact sign of t: sign((A − o)·n) · sign(d·n), and d·n = Σ s has the sign of any
        // nonzero s.
        let side = robust::orient3d(c3(a), c3(b), c3(c), c3(o));
        let dn = s.iter().copied().find(|&x| x != 0.0).unwrap();
        let t_sign = side * dn;
        // f64 t, u, v (Möller–Trumbore without bounds tests).
        let e1 = b - a;
        let e2 = c - a;
        let pv = d.cross(e2);
        let inv = 1.0 / e1.dot(pv);
        let tv = o - a;
        let qv = tv.cross(e1);
        let (t, u, v) = (e2.dot(qv) * inv, tv.dot(pv) * inv, d.dot(qv) * inv);
        // robust's orient3d(p, q, r, s) is (p − s)·((q − s) × (r − s)), so `side` = (A − o)·n
        // and t = side / (d·n) has the exact sign `t_sign`. With t_min = 0 that sign decides;
        // otherwise the f64 t is compared.
        let t_ok = if t_min == 0.0 {
            t_sign > 0.0
        } else {
            t > t_min
        };
        if t_ok && t < t_max {
            let mirrored = geom.mirrored.get(id).copied().unwrap_or(false);
            // Σ s = d·n; front face where d·n < 0.
            out.push(ExactHit {
                id: id as u32,
                front: (dn < 0.0) != mirrored,
                t,
                u,
                v,
            });
        }
    }
    out
}

/// Distinct surface crossings among `hits`: hits whose t agree to 1e-9 (relative) are one
/// crossing (a shared edge or vertex).
pub fn crossings(hits: &[ExactHit]) -> usize {
    let mut t: Vec<f64> = hits.iter().map(|h| h.t).collect();
    t.sort_by(f64::total_cmp);
    let mut n = 0;
    let mut start = f64::NAN;
    for x in t {
        if !(n > 0 && (x - start).abs() <= 1e-9 * x.abs().max(start.abs()).max(1e-30)) {
            n += 1;
            start = x;
        }
    }
    n
}

/// The CPU mirror of `shaders/cast_count.wgsl` for `method`, rounding as `A` says.
pub fn count_cpu<A: Arith + Sync>(
    method: Method,
    geom: &Geometry,
    rays: &[Ray32],
    t_min: f32,
    t_max: f32,
) -> Vec<CountOut> {
    let data = method.precompute(geom);
    let k = method.vec4s_per_triangle();
    rays.par_iter()
        .map(|r| {
            let mut best = CountOut {
                t: t_max,
                id: MISS_ID,
                ..Default::default()
            };
            for i in 0..geom.triangle_count() {
                let [a, b, c] = geom.triangle(i);
                let tri = TriInput {
                    a,
                    b,
                    c,
                    mirrored: geom.mirrored.get(i).copied().unwrap_or(false),
                    data: if k == 0 { &[] } else { &data[k * i..k * i + k] },
                };
                let Some(h) = methods::intersect::<A>(method, r.orig, r.dir, &tri) else {
                    continue;
                };
                if !(h.t.is_finite() && h.u.is_finite() && h.v.is_finite()) {
                    best.nonfinite += 1;
                    continue;
                }
                if h.t > t_min && h.t < t_max {
                    best.count += 1;
                    if h.t < best.t || (h.t == best.t && (i as u32) < best.id) {
                        (best.t, best.u, best.v, best.id) = (h.t, h.u, h.v, i as u32);
                    }
                }
            }
            best
        })
        .collect()
}

/// p50, p99 and max of a sample (zeros where it is empty).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Dist {
    pub p50: f64,
    pub p99: f64,
    pub max: f64,
    pub n: usize,
}

impl Dist {
    pub fn of(mut v: Vec<f64>) -> Dist {
        if v.is_empty() {
            return Dist::default();
        }
        v.sort_by(f64::total_cmp);
        let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
        Dist {
            p50: q(0.5),
            p99: q(0.99),
            max: *v.last().unwrap(),
            n: v.len(),
        }
    }
}

/// One method's figures on one set of rays.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Metrics {
    pub rays: usize,
    /// Rays left out of the hole and double-hit counts because two of their reference
    /// crossings lie within 1e-4·t of each other: the ray grazes a silhouette edge, entering
    /// and leaving at almost one point, and any f32 rounding may turn that into a miss.
    pub silhouette: usize,
    /// Rays the reference says hit something.
    pub ref_hit_rays: usize,
    /// Rays where the method reports fewer triangles than the reference has crossings, or
    /// no hit at all where the reference has one.
    pub holes: usize,
    /// Rays the reference says miss everything that the method reports a hit on.
    pub false_hits: usize,
    /// Rays where the method reports more triangles than the reference has crossings.
    pub double_hits: usize,
    /// Rays whose nearest hit is a triangle the reference does not hit (mostly the edge
    /// neighbour of the right one); t errors are then taken against the nearest crossing.
    pub other_triangle: usize,
    /// Tests that returned a hit with non-finite t, u or v (must be 0).
    pub nonfinite: u64,
    pub t_rel: Dist,
    pub t_ulps: Dist,
    pub t_abs: Dist,
    pub uv_abs: Dist,
}

impl Metrics {
    pub fn hole_rate(&self) -> f64 {
        self.holes as f64 / self.ref_hit_rays.max(1) as f64
    }
    pub fn double_hit_rate(&self) -> f64 {
        self.double_hits as f64 / self.ref_hit_rays.max(1) as f64
    }
}

/// The f32 ulp at |x|.
pub fn ulp(x: f64) -> f64 {
    let x = (x.abs() as f32).max(f32::MIN_POSITIVE);
    (f32::from_bits(x.to_bits() + 1) - x) as f64
}

/// Scores `out` (one per ray) against the exact reference `exact` (one hit list per ray).
/// With `cull`, only the reference's front-face hits count (for culling methods).
pub fn measure(out: &[CountOut], exact: &[Vec<ExactHit>], cull: bool) -> Metrics {
    let mut m = Metrics {
        rays: out.len(),
        ..Default::default()
    };
    let (mut t_rel, mut t_ulps, mut t_abs, mut uv) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (o, ex) in out.iter().zip(exact) {
        m.nonfinite += o.nonfinite as u64;
        let ex: Vec<ExactHit> = ex.iter().copied().filter(|h| !cull || h.front).collect();
        let cross = crossings(&ex);
        let hit = o.id != MISS_ID;
        if cross == 0 {
            m.false_hits += usize::from(hit);
            continue;
        }
        m.ref_hit_rays += 1;
        let mut ts: Vec<f64> = ex.iter().map(|h| h.t).collect();
        ts.sort_by(f64::total_cmp);
        let silhouette = ts
            .windows(2)
            .any(|w| w[1] - w[0] > 1e-9 * w[1].abs() && w[1] - w[0] < 1e-4 * w[1].abs());
        if silhouette {
            m.silhouette += 1;
        } else if !hit || (o.count as usize) < cross {
            m.holes += 1;
        } else if o.count as usize > cross {
            m.double_hits += 1;
        }
        if hit {
            let (t_ref, uv_ref) = match ex.iter().find(|h| h.id == o.id) {
                Some(h) => (h.t, Some((h.u, h.v))),
                None => {
                    m.other_triangle += 1;
                    (ts[0], None)
                }
            };
            let e = (o.t as f64 - t_ref).abs();
            t_abs.push(e);
            t_rel.push(e / t_ref.abs().max(1e-30));
            t_ulps.push(e / ulp(t_ref));
            if let Some((u, v)) = uv_ref {
                uv.push((o.u as f64 - u).abs().max((o.v as f64 - v).abs()));
            }
        }
    }
    m.t_rel = Dist::of(t_rel);
    m.t_ulps = Dist::of(t_ulps);
    m.t_abs = Dist::of(t_abs);
    m.uv_abs = Dist::of(uv);
    m
}

/// The reference for every ray, in parallel.
pub fn exact_all(geom: &Geometry, rays: &[Ray32], t_min: f64, t_max: f64) -> Vec<Vec<ExactHit>> {
    rays.par_iter()
        .map(|r| exact_hits(geom, r, t_min, t_max))
        .collect()
}

/// How two runs of the same method compare, ray by ray.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Agreement {
    pub rays: usize,
    /// Same nearest id and count.
    pub classification: usize,
    /// Same id and count and bit-identical t, u, v.
    pub bitwise: usize,
}

impl Agreement {
    pub fn of(x: &[CountOut], y: &[CountOut]) -> Agreement {
        let mut a = Agreement {
            rays: x.len(),
            ..Default::default()
        };
        for (p, q) in x.iter().zip(y) {
            if p.id == q.id && p.count == q.count {
                a.classification += 1;
                if p.t.to_bits() == q.t.to_bits()
                    && p.u.to_bits() == q.u.to_bits()
                    && p.v.to_bits() == q.v.to_bits()
                {
                    a.bitwise += 1;
                }
            }
        }
        a
    }
    pub fn classification_rate(&self) -> f64 {
        self.classification as f64 / self.rays.max(1) as f64
    }
    pub fn bitwise_rate(&self) -> f64 {
        self.bitwise as f64 / self.rays.max(1) as f64
    }
}

/// What the device does with multiply-adds, from `shaders/fma_probe.wgsl`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct FmaReport {
    /// WGSL `fma(a, b, c)` rounds once (is a true fused multiply-add).
    pub fma_is_fused: bool,
    /// A plain `a * b - c` is contracted into a fused multiply-add by the compiler.
    pub plain_mul_sub_is_contracted: bool,
    /// `dot(a, b)` of vec3 rounds like a chain of fused multiply-adds.
    pub dot_is_fused: bool,
}

/// Runs `shaders/fma_probe.wgsl` on `device`.
pub fn probe_fma(device: &wgpu::Device, queue: &wgpu::Queue) -> Result<FmaReport> {
    // a = 1 + 2^-12: a·a = 1 + 2^-11 + 2^-24 exactly, and rounds to 1 + 2^-11 in f32.
    let a = 1.0f32 + 2f32.powi(-12);
    let p = a * a;
    let input: [f32; 4] = [a, a, p, 0.0];
    let src = include_str!("../shaders/fma_probe.wgsl");
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("tuvcast fma probe"),
        source: wgpu::ShaderSource::Wgsl(src.into()),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("tuvcast fma probe"),
        layout: None,
        module: &module,
        entry_point: Some("fma_probe"),
        compilation_options: Default::default(),
        cache: None,
    });
    let buf = |usage, size| {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("tuvcast fma probe"),
            size,
            usage,
            mapped_at_creation: false,
        })
    };
    let inb = buf(
        wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        16,
    );
    queue.write_buffer(&inb, 0, bytemuck::cast_slice(&input));
    let outb = buf(
        wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        16,
    );
    let rb = buf(
        wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        16,
    );
    let bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: inb.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: outb.as_entire_binding(),
            },
        ],
    });
    let mut enc = device.create_command_encoder(&Default::default());
    {
        let mut pass = enc.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bg, &[]);
        pass.dispatch_workgroups(1, 1, 1);
    }
    enc.copy_buffer_to_buffer(&outb, 0, &rb, 0, 16);
    queue.submit([enc.finish()]);
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(Error::Gpu(format!("fma probe: {e}")));
    }
    let out: Vec<f32> = bytemuck::pod_collect_to_vec(&crate::gpu::kit::read_buffer(device, &rb)?);
    Ok(FmaReport {
        fma_is_fused: out[0] != 0.0,
        plain_mul_sub_is_contracted: out[1] != 0.0,
        dot_is_fused: out[2] != 0.0,
    })
}

/// Convenience: f32 ray from f64 origin and target (direction normalised in f64, rounded).
pub fn ray_to(orig: DVec3, target: DVec3) -> Ray32 {
    Ray32 {
        orig: orig.as_vec3(),
        dir: (target - orig).normalize().as_vec3(),
    }
}

/// Convenience: an f32 ray from f32 parts.
pub fn ray(orig: Vec3, dir: Vec3) -> Ray32 {
    Ray32 { orig, dir }
}
