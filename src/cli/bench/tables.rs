//! The methods suite's tables: `methods.csv` (one line per method and scene),
//! `methods_far.csv` (the `far` suite's error against distance), `methods_real.csv` (real
//! files against mt-f64, one line per method and scale), `methods_results.md` (the chart's
//! figures as a table for docs/methods.md), `methods.json` (everything)
//! and the summary printed at the end.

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
    std::fs::write(a.out.join("methods_results.md"), markdown(rows))?;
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

/// Speed on the default path against accuracy, synthetic and real, one line per method: the
/// table docs/methods.md quotes.
fn markdown(rows: &[Row]) -> String {
    let Some(first) = rows.first() else {
        return String::new();
    };
    let mut head = String::from("| method | B/tri |");
    let mut rule = String::from("|---|---|");
    for s in &first.speed {
        head += &format!(" Mrays/s {} ({}, {} tris) |", s.scene, s.accel, s.triangles);
        rule += "---|";
    }
    head += " holes, suite 1 | t rel p99 |";
    rule += "---|---|";
    for x in &first.real {
        head += &format!(
            " real files at 2^{}: mask diff / lost / id diff (of {} hit px, {} files) |",
            x.scale_exp, x.reference_hits, x.files
        );
        rule += "---|";
    }
    let mut out = format!("{head}\n{rule}\n");
    for r in rows {
        out += &format!("| `{}` | {} |", r.method, r.bytes_per_triangle);
        for s in &r.speed {
            out += &format!(" {:.3} |", s.mrays_per_s);
        }
        out += &format!(" {:.3}% | {:.1e} |", 100.0 * r.hole_rate, r.t_rel.p99);
        for x in &r.real {
            out += &format!(
                " {} ({:.2}%) / {} / {} |",
                x.mask_diff,
                100.0 * x.mask_rate(),
                x.lost,
                x.id_diff
            );
        }
        out += "\n";
    }
    out += "\n";
    out += &per_suite_markdown(rows);
    out
}

/// Holes / double hits / other-triangle hits (of the rays the reference hits) per suite.
fn per_suite_markdown(rows: &[Row]) -> String {
    let Some(first) = rows.first() else {
        return String::new();
    };
    let mut out = String::from("| method |");
    let mut rule = String::from("|---|");
    for (suite, _) in &first.per_suite {
        out += &format!(" {suite}: holes / doubles / other-tri |");
        rule += "---|";
    }
    out += &format!("\n{rule}\n");
    for r in rows {
        out += &format!("| `{}` |", r.method);
        for (_, m) in &r.per_suite {
            out += &format!(
                " {} / {} / {} (of {}) |",
                m.holes, m.double_hits, m.other_triangle, m.ref_hit_rays
            );
        }
        out += "\n";
    }
    out
}
