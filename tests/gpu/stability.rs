//! The stability suite on lavapipe and on the CPU mirrors: every method on every case, with
//! the assertions that follow from what each method promises (docs/methods.md). GPU tests
//! fail, not skip, without an adapter.

use tuvcast::lab::count::RayCounter;
use tuvcast::lab::stability::{self, CaseResult};
use tuvcast::{GpuContext, Method};

fn context() -> GpuContext {
    GpuContext::new().unwrap_or_else(|e| panic!("no GPU adapter (GPU tests fail, not skip): {e}"))
}

fn run_all() -> Vec<CaseResult> {
    let ctx = context();
    let cases = stability::all();
    let refs: Vec<_> = cases.iter().map(stability::reference).collect();
    // The mirror's rounding is chosen by the device's FMA probe, before any result is seen.
    let arith = stability::device_arith(&ctx.device, &ctx.queue).unwrap();
    eprintln!("mirror rounding for this device: {}", arith.name());
    let mut out = Vec::new();
    for &m in Method::ALL {
        if !m.available(&ctx.device) {
            eprintln!(
                "{}: not available on this device (needs SHADER_F64), skipped",
                m.name()
            );
            continue;
        }
        let counter = RayCounter::new(&ctx.device, m).unwrap();
        for (case, exact) in cases.iter().zip(&refs) {
            let r = stability::run_case(&ctx.device, &ctx.queue, &counter, case, exact).unwrap();
            assert_eq!(r.arith, arith, "the probe's choice changed between cases");
            out.push(r);
        }
    }
    out
}

#[test]
fn stability_suite_holds_each_methods_promises() {
    let results = run_all();
    let find = |m: &str, case: &str| results.iter().find(|r| r.method == m && r.case == case);
    for r in &results {
        // No method returns NaN or infinity, on the GPU or in its mirror.
        assert_eq!(
            r.gpu.nonfinite, 0,
            "{} {}: non-finite GPU output",
            r.method, r.case
        );
        assert_eq!(
            r.cpu.nonfinite, 0,
            "{} {}: non-finite CPU output",
            r.method, r.case
        );
        // Degenerate triangles are never hit.
        if r.case == "zero-area-collinear-repeated" {
            assert_eq!(
                r.gpu.false_hits + r.cpu.false_hits,
                0,
                "{}: hit a degenerate triangle",
                r.method
            );
        }
        // The watertight methods leave no holes on closed meshes or around a shared vertex.
        if r.suite == "watertight" && r.method.starts_with("watertight") {
            assert_eq!(
                r.gpu.holes, 0,
                "{} {}: {} holes on the GPU",
                r.method, r.case, r.gpu.holes
            );
            assert_eq!(
                r.cpu.holes, 0,
                "{} {}: {} holes in the mirror",
                r.method, r.case, r.cpu.holes
            );
        }
        // The GPU and the f32 mirror that rounds as the device does (its FMA probe chose it)
        // agree on classification (measured: 99.2% for mt97 and 100% for the others on Mesa
        // 25.0.7 lavapipe with the plain mirror; on Mesa 26.2.6 with the native-fma one; see
        // docs/methods.md). 2 % is left for near-edge rays where the orders of the device's
        // and the mirror's roundings are not the only difference (the mt97 residual on Mesa 25).
        assert!(
            r.gpu_vs_cpu_device.classification_rate() >= 0.98,
            "{} {}: GPU and {} mirror agree on only {:.4} of rays (plain mirror {:.4})",
            r.method,
            r.case,
            r.arith.name(),
            r.gpu_vs_cpu_device.classification_rate(),
            r.gpu_vs_cpu_plain.classification_rate()
        );
        // The watertight t bound refuses hits whose t may be ≤ 0: no self-intersection.
        if r.suite == "surface" && r.method.starts_with("watertight") {
            assert_eq!(r.self_hits, 0, "{}: self-intersections", r.method);
        }
    }
    // MT97's absolute epsilon drops a right triangle with legs 2e-4 hit dead centre
    // (det = 4e-8 < 1e-6); methods without a fixed epsilon hit it.
    let mt = find("mt97", "right-triangle-2e-4").unwrap();
    assert_eq!(
        (mt.gpu.holes, mt.cpu.holes),
        (1, 1),
        "mt97 should drop the 2e-4 triangle"
    );
    for m in ["mt", "watertight-nof64", "baldwin-weber", "havel-herout"] {
        let r = find(m, "right-triangle-2e-4").unwrap();
        assert_eq!(r.gpu.holes, 0, "{m} should hit the 2e-4 triangle");
    }
    // The default has no fixed epsilon: no scaled sphere (1e-6 … 1e6) loses a ray, where MT97
    // loses the 1e-6 and 1e-4 ones.
    let mt_scale_holes: usize = results
        .iter()
        .filter(|r| r.method == "mt" && r.suite == "scale")
        .map(|r| r.gpu.holes + r.cpu.holes)
        .sum();
    assert_eq!(mt_scale_holes, 0, "mt has holes in the scale suite");
    // MT97 is not watertight: rays aimed at shared edges and vertices find holes (a property
    // of the method; the count is reported in docs/methods.md).
    let mt_holes: usize = results
        .iter()
        .filter(|r| r.method == "mt97" && r.suite == "watertight")
        .map(|r| r.gpu.holes)
        .sum();
    assert!(mt_holes > 0, "mt97 unexpectedly watertight");
}

#[test]
fn lavapipe_fma_report_is_consistent_with_the_mirrors() {
    // Whatever the device does, plain `a*b - c` must not be contracted where the mirror
    // assumes it is not: the mirrors (methods::Plain) match the GPU bit for bit only then.
    let ctx = context();
    let r = tuvcast::lab::accuracy::probe_fma(&ctx.device, &ctx.queue).unwrap();
    eprintln!("{r:?}");
    assert!(
        !r.plain_mul_sub_is_contracted,
        "the device contracts a*b - c; the Plain mirrors assume it does not"
    );
}
