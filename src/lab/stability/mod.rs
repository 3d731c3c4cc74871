//! The stability suite: deterministic generated scenes and rays, each meant to break some
//! intersection method, scored against the exact reference ([`crate::lab::accuracy`]). The scenes and rays are
//! in [`suites`]; this file runs a case on the GPU and the CPU mirrors and scores both.
//!
//! 1. `watertight`: a closed icosphere, a cube split into many triangles and a fan of 64
//!    triangles around one vertex; rays aimed at shared edges and vertices (points computed in
//!    f32 from the vertices), from perspective origins and along exact axis directions.
//! 2. `grazing`: a split quad hit at 1e-1 … 1e-7 rad.
//! 3. `far`: an icosphere and its viewpoint translated by 1e2 … 1e7.
//! 4. `scale`: an icosphere scaled by 1e-6 … 1e6.
//! 5. `degenerate`: zero-area, collinear and repeated-vertex triangles (never hit, never NaN),
//!    and a right triangle with legs 2e-4 hit dead centre (MT97's fixed epsilon drops it).
//! 6. `surface`: rays that start on a surface (points computed in f32 on a triangle), with
//!    t_min = 0: a hit on the start triangle at tiny t is a self-intersection.

pub mod pool;
pub mod suites;

pub use pool::{Pool, Summary};

pub use suites::{
    degenerate, fan, far, grazing, scale, split_cube, surface, surface_start_triangle, watertight,
};

use crate::lab::accuracy;
use crate::lab::count::{CountOut, Ray32};
use crate::lab::mirror::DeviceArith;
use crate::scene::Geometry;

/// One scene with its rays.
#[derive(Clone, Debug)]
pub struct Case {
    pub suite: &'static str,
    pub name: String,
    /// The swept parameter (angle, offset, scale), 0 where there is none.
    pub param: f64,
    pub geometry: Geometry,
    pub rays: Vec<Ray32>,
    pub t_min: f32,
}

/// Every case of every suite.
pub fn all() -> Vec<Case> {
    let mut v = watertight();
    v.extend(grazing());
    v.extend(far());
    v.extend(scale());
    v.extend(degenerate());
    v.extend(surface());
    v
}

/// One method on one case: scored on the GPU and on the CPU mirror.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CaseResult {
    pub suite: &'static str,
    pub case: String,
    pub param: f64,
    pub method: &'static str,
    pub gpu: accuracy::Metrics,
    pub cpu: accuracy::Metrics,
    /// GPU against the plain (unfused) CPU mirror.
    pub gpu_vs_cpu_plain: accuracy::Agreement,
    /// GPU against the mirror with products contracted into FMAs.
    pub gpu_vs_cpu_fused: accuracy::Agreement,
    /// The rounding the device's FMA probe chose for its mirror.
    pub arith: DeviceArith,
    /// GPU against that mirror: what must agree (on Mesa 25 and 22.3 the plain mirror, on
    /// Mesa 26 the native-fma one).
    pub gpu_vs_cpu_device: accuracy::Agreement,
    /// Suite 6: rays whose GPU nearest hit is their start triangle (a self-intersection).
    pub self_hits: usize,
    /// The GPU's answer per ray, for callers that pool rays across cases (the methods bench).
    #[serde(skip)]
    pub gpu_out: Vec<CountOut>,
}

/// The exact reference of a case. In the `surface` suite the start triangle is left out:
/// whether the f32 start point lies a hair in front of or behind it is not what the suite
/// asks; a hit on it is counted as a self-intersection instead.
pub fn reference(case: &Case) -> Vec<Vec<accuracy::ExactHit>> {
    let mut r = accuracy::exact_all(&case.geometry, &case.rays, case.t_min as f64, f64::INFINITY);
    if case.suite == "surface" {
        for (i, hits) in r.iter_mut().enumerate() {
            let start = surface_start_triangle(case, i);
            hits.retain(|h| h.id != start);
        }
    }
    r
}

/// The mirror rounding `device` uses, from its FMA probe; an error where it fits none of the
/// mirrors (it contracts plain `a*b - c`).
pub fn device_arith(device: &wgpu::Device, queue: &wgpu::Queue) -> crate::Result<DeviceArith> {
    let report = accuracy::probe_fma(device, queue)?;
    DeviceArith::of(&report).ok_or_else(|| {
        crate::Error::Gpu(format!(
            "the device contracts plain a*b - c ({report:?}); no CPU mirror rounds that way"
        ))
    })
}

/// Runs `method` on `case` on the device and on the CPU mirrors, and scores both; the mirror
/// that must agree rounds as the device's FMA probe says ([`device_arith`], probed here: one
/// tiny pipeline, so that no caller can pair a device with another device's rounding).
pub fn run_case(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    counter: &crate::lab::count::RayCounter,
    case: &Case,
    exact: &[Vec<accuracy::ExactHit>],
) -> crate::Result<CaseResult> {
    let arith = device_arith(device, queue)?;
    use crate::lab::mirror::{count_cpu, Fused, Plain};
    use accuracy::{measure, Agreement};
    let method = crate::lab::mirror::Tested::from(counter.method());
    let scene = crate::GpuScene::upload_for(device, queue, &case.geometry, method.data_method())?;
    let gpu = counter.run(device, queue, &scene, &case.rays, case.t_min, f32::INFINITY)?;
    let plain = count_cpu::<Plain>(
        method,
        &case.geometry,
        &case.rays,
        case.t_min,
        f32::INFINITY,
    );
    let fused = count_cpu::<Fused>(
        method,
        &case.geometry,
        &case.rays,
        case.t_min,
        f32::INFINITY,
    );
    let device_mirror = if arith == DeviceArith::Plain {
        plain.clone()
    } else {
        arith.count_cpu()(
            method,
            &case.geometry,
            &case.rays,
            case.t_min,
            f32::INFINITY,
        )
    };
    let self_hits = if case.suite == "surface" {
        gpu.iter()
            .enumerate()
            // 1e-3 of the unit icosphere's radius: the surface suite has one fixed scale.
            .filter(|(i, o)| o.id == surface_start_triangle(case, *i) && o.t < 1e-3)
            .count()
    } else {
        0
    };
    Ok(CaseResult {
        suite: case.suite,
        case: case.name.clone(),
        param: case.param,
        method: method.name(),
        gpu: measure(&gpu, exact, method.culls()),
        cpu: measure(&plain, exact, method.culls()),
        gpu_vs_cpu_plain: Agreement::of(&gpu, &plain),
        gpu_vs_cpu_fused: Agreement::of(&gpu, &fused),
        arith,
        gpu_vs_cpu_device: Agreement::of(&gpu, &device_mirror),
        self_hits,
        gpu_out: gpu,
    })
}
