//! The methods suite's tables: `methods.csv` (one line per method and scene),
//! `methods_far.csv` (the `far` suite's error against distance), `methods_real.csv` (real
//! files against mt-f64, one line per method and scale), `methods.json` (everything, from
//! which docs/methods.md's tables are rendered: [`super::docs_methods`]) and the summary
//! printed at the end.

use anyhow::Result;
use tuvcast::lab::accuracy::FmaReport;

use super::methods::{MethodsArgs, Row};
use super::write_json;

/// Writes `methods.csv`, `methods_far.csv`, `methods_real.csv` and `methods.json` into `--out`
/// and prints the
/// summary table.
pub fn write(a: &MethodsArgs, rows: &[Row], adapter: &str, fma: &FmaReport) -> Result<()> {
    let mut csv = String::from("method,scene,triangles,mrays_per_s,kernel_ms,wall_ms,hole_rate,double_hit_rate,all_suites_hole_rate,t_rel_p50,t_rel_p99,t_rel_max,t_ulps_p50,t_ulps_p99,t_ulps_max,uv_abs_p50,uv_abs_p99,uv_abs_max,nonfinite,bytes_per_triangle,gpu_cpu_classification,gpu_cpu_bitwise,accel,adapter\n");
    for r in rows {
        for s in &r.speed {
            csv += &format!(
                "{},{},{},{:.6},{},{:.2},{:.6},{:.6},{:.6},{:.3e},{:.3e},{:.3e},{:.2},{:.2},{:.2},{:.3e},{:.3e},{:.3e},{},{},{:.6},{:.6},{},\"{}\"\n",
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
    let mut real = String::from(
        "method,scale_exp,files,pixels,reference_hits,mask_diff,lost,id_diff,files_with_mask_diff\n",
    );
    for r in rows {
        for x in &r.real {
            real += &format!(
                "{},{},{},{},{},{},{},{},{}\n",
                r.method,
                x.scale_exp,
                x.files,
                x.pixels,
                x.reference_hits,
                x.mask_diff,
                x.lost,
                x.id_diff,
                x.files_with_mask_diff
            );
        }
    }
    std::fs::write(a.out.join("methods_real.csv"), real)?;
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
        "{:<17} {:>10} {:>10} {:>9} {:>9} {:>10} {:>10} {:>10} {:>5} {:>5}  real files vs mt-f64 (scale: mask diff, lost, id diff)",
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
    );
    for r in rows {
        let sp: Vec<String> = r
            .speed
            .iter()
            .map(|s| format!("{:.5}", s.mrays_per_s))
            .collect();
        let real: Vec<String> = r
            .real
            .iter()
            .map(|x| {
                format!(
                    "2^{}: {} {} {}",
                    x.scale_exp, x.mask_diff, x.lost, x.id_diff
                )
            })
            .collect();
        println!(
            "{:<17} {:>10} {:>10} {:>8.3}% {:>8.3}% {:>10.2e} {:>10.2e} {:>10.2e} {:>5} {:>5}  {}",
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
            real.join("; ")
        );
    }
    println!(
        "adapter: {adapter}; fma: {fma:?}; wrote {}",
        a.out.display()
    );
    Ok(())
}
