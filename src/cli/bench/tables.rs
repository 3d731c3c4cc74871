//! The methods suite's tables: `methods.csv` (one line per method and scene),
//! `methods_far.csv` (the `far` suite's error against distance), `methods.json` (everything)
//! and the summary printed at the end.

use anyhow::Result;
use tuvcast::lab::accuracy::FmaReport;

use super::methods::{MethodsArgs, Row};
use super::write_json;

/// Writes `methods.csv`, `methods_far.csv` and `methods.json` into `--out` and prints the
/// summary table.
pub fn write(a: &MethodsArgs, rows: &[Row], adapter: &str, fma: &FmaReport) -> Result<()> {
    let mut csv = String::from("method,scene,triangles,mrays_per_s,kernel_ms,wall_ms,hole_rate,double_hit_rate,all_suites_hole_rate,t_rel_p50,t_rel_p99,t_rel_max,t_ulps_p50,t_ulps_p99,t_ulps_max,uv_abs_p50,uv_abs_p99,uv_abs_max,nonfinite,bytes_per_triangle,gpu_cpu_classification,gpu_cpu_bitwise,accel,real_files,real_pixels,real_reference_hits,real_mask_diff,real_lost,real_id_diff,adapter\n");
    for r in rows {
        let real = r.real.as_ref().map_or(",,,,,".to_string(), |x| {
            format!(
                "{},{},{},{},{},{}",
                x.files, x.pixels, x.reference_hits, x.mask_diff, x.lost, x.id_diff
            )
        });
        for s in &r.speed {
            csv += &format!(
                "{},{},{},{:.6},{},{:.2},{:.6},{:.6},{:.6},{:.3e},{:.3e},{:.3e},{:.2},{:.2},{:.2},{:.3e},{:.3e},{:.3e},{},{},{:.6},{:.6},{},{real},\"{}\"\n",
                r.method, s.scene, s.triangles, s.mrays_per_s, s.kernel_ms.map_or("".into(), |k| format!("{k:.2}")), s.wall_ms, r.hole_rate, r.double_hit_rate, r.all_hole_rate,
                r.t_rel.p50, r.t_rel.p99, r.t_rel.max, r.t_ulps.p50, r.t_ulps.p99, r.t_ulps.max, r.uv_abs.p50, r.uv_abs.p99, r.uv_abs.max, r.nonfinite, r.bytes_per_triangle,
                r.gpu_cpu_classification, r.gpu_cpu_bitwise_plain, s.accel, adapter
            );
        }
    }
    std::fs::write(a.out.join("methods.csv"), csv)?;
    let mut far =
        String::from("method,offset,t_rel_p50,t_rel_p99,t_rel_max,hole_rate,other_triangle\n");
    for r in rows {
        for (off, m) in &r.far {
            far += &format!(
                "{},{:e},{:.3e},{:.3e},{:.3e},{:.6},{}\n",
                r.method,
                off,
                m.t_rel.p50,
                m.t_rel.p99,
                m.t_rel.max,
                m.hole_rate(),
                m.other_triangle
            );
        }
    }
    std::fs::write(a.out.join("methods_far.csv"), far)?;
    let v = serde_json::json!({
        "adapter": adapter,
        "image": [a.view.width, a.view.height],
        "repeat": a.view.repeat,
        "fma": fma,
        "command": std::env::args().collect::<Vec<_>>().join(" "),
        "rows": rows,
    });
    write_json(&a.out.join("methods.json"), &v)?;
    println!(
        "{:<17} {:>10} {:>10} {:>9} {:>9} {:>10} {:>10} {:>10} {:>5} {:>5} {:>9} {:>9} {:>8}",
        "method",
        "Mrays/s[0]",
        "Mrays/s[1]",
        "holes",
        "doubles",
        "t p50",
        "t p99",
        "t max",
        "B/tri",
        "self",
        "real mask",
        "real lost",
        "real ids"
    );
    for r in rows {
        let sp: Vec<String> = r
            .speed
            .iter()
            .map(|s| format!("{:.5}", s.mrays_per_s))
            .collect();
        let (mask, lost, ids) = r.real.as_ref().map_or(Default::default(), |x| {
            (
                x.mask_diff.to_string(),
                x.lost.to_string(),
                x.id_diff.to_string(),
            )
        });
        println!(
            "{:<17} {:>10} {:>10} {:>8.3}% {:>8.3}% {:>10.2e} {:>10.2e} {:>10.2e} {:>5} {:>5} {:>9} {:>9} {:>8}",
            r.method,
            sp.first().cloned().unwrap_or_default(),
            sp.get(1).cloned().unwrap_or_default(),
            100.0 * r.hole_rate,
            100.0 * r.double_hit_rate,
            r.t_rel.p50,
            r.t_rel.p99,
            r.t_rel.max,
            r.bytes_per_triangle,
            r.self_hits,
            mask,
            lost,
            ids
        );
    }
    println!(
        "adapter: {adapter}; fma: {fma:?}; wrote {}",
        a.out.display()
    );
    Ok(())
}
