//! Renderers of docs/methods.md's measured tables from `docs/methods.json` (what `tuvcast
//! bench methods --out docs` writes): speed against accuracy per method, the per-suite counts,
//! and the default's before/after (`mt97` against `mt`).

use anyhow::{Context, Result};
use serde_json::Value;

fn rows(v: &[Value]) -> Result<&Vec<Value>> {
    v.first()
        .and_then(|v| v["rows"].as_array())
        .context("methods.json has no rows")
}

/// The rows and the first of them (whose columns set the table's header).
fn rows_and_first(v: &[Value]) -> Result<(&Vec<Value>, &Value)> {
    let rows = rows(v)?;
    Ok((rows, rows.first().context("methods.json has no rows")?))
}

fn f(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or(f64::NAN)
}

fn u(v: &Value, k: &str) -> u64 {
    v[k].as_u64().unwrap_or(0)
}

/// A suite's metrics of a row, by name.
fn suite<'a>(r: &'a Value, name: &str) -> Option<&'a Value> {
    r["per_suite"]
        .as_array()?
        .iter()
        .find(|p| p[0] == name)
        .map(|p| &p[1])
}

/// The `far` suite's t relative error p99 at the largest offset, and that offset.
fn far_worst(r: &Value) -> Option<(f64, f64)> {
    let last = r["far"].as_array()?.last()?;
    Some((last[0].as_f64()?, last[1]["t_rel"]["p99"].as_f64()?))
}

/// Speed on the default path against accuracy, synthetic and real, one line per method.
pub fn results(_: &str, v: &[Value]) -> Result<String> {
    let (rows, first) = rows_and_first(v)?;
    let mut head = String::from("| method | B/tri |");
    let mut rule = String::from("|---|---|");
    for s in first["speed"].as_array().context("speed")? {
        head += &format!(
            " Mrays/s {} ({}, {} tris) |",
            s["scene"].as_str().unwrap_or("?"),
            s["accel"].as_str().unwrap_or("?"),
            s["triangles"]
        );
        rule += "---|";
    }
    let off = far_worst(first).map_or(0.0, |x| x.0);
    head += &format!(
        " holes, suite 1 | grazing holes | far: t rel p99 at {off:.0e} | t rel p99 (suites 1–5) |"
    );
    rule += "---|---|---|---|";
    let real = first["real"].as_array().cloned().unwrap_or_default();
    for x in &real {
        head += &format!(
            " real files at 2^{}: mask diff / lost / id diff (of {} hit px, {} files) |",
            x["scale_exp"], x["reference_hits"], x["files"]
        );
        rule += "---|";
    }
    let mut out = format!("{head}\n{rule}\n");
    for r in rows {
        out += &format!(
            "| `{}` | {} |",
            r["method"].as_str().unwrap_or("?"),
            r["bytes_per_triangle"]
        );
        for s in r["speed"].as_array().context("speed")? {
            out += &format!(" {:.3} |", f(s, "mrays_per_s"));
        }
        let grazing = suite(r, "grazing").map_or("–".into(), |m| {
            format!("{} of {}", u(m, "holes"), u(m, "ref_hit_rays"))
        });
        let far = far_worst(r).map_or("–".into(), |(_, p)| format!("{p:.1e}"));
        out += &format!(
            " {:.3}% | {grazing} | {far} | {:.1e} |",
            100.0 * f(r, "hole_rate"),
            f(&r["t_rel"], "p99")
        );
        for x in r["real"].as_array().cloned().unwrap_or_default() {
            out += &format!(
                " {} ({:.2}%) / {} / {} |",
                u(&x, "mask_diff"),
                100.0 * u(&x, "mask_diff") as f64 / u(&x, "reference_hits").max(1) as f64,
                u(&x, "lost"),
                u(&x, "id_diff")
            );
        }
        out += "\n";
    }
    Ok(out)
}

/// Holes / double hits / other-triangle hits (of the rays the reference hits) per suite.
pub fn per_suite(_: &str, v: &[Value]) -> Result<String> {
    let (rows, first) = rows_and_first(v)?;
    let heads: Vec<String> = first["per_suite"]
        .as_array()
        .context("per_suite")?
        .iter()
        .map(|p| {
            format!(
                "{}: holes / doubles / other-tri",
                p[0].as_str().unwrap_or("?")
            )
        })
        .collect();
    let mut out = format!(
        "| method | {} |\n|---|{}\n",
        heads.join(" | "),
        "---|".repeat(heads.len())
    );
    for r in rows {
        out += &format!("| `{}` |", r["method"].as_str().unwrap_or("?"));
        for p in r["per_suite"].as_array().context("per_suite")? {
            let m = &p[1];
            out += &format!(
                " {} / {} / {} (of {}) |",
                u(m, "holes"),
                u(m, "double_hits"),
                u(m, "other_triangle"),
                u(m, "ref_hit_rays")
            );
        }
        out += "\n";
    }
    Ok(out)
}

/// `mt97` (the default before issue 10) against `mt` (after), from the same run.
pub fn before_after(_: &str, v: &[Value]) -> Result<String> {
    let rows = rows(v)?;
    let by = |name: &str| {
        rows.iter()
            .find(|r| r["method"] == name)
            .with_context(|| format!("methods.json has no {name} row"))
    };
    let (before, after) = (by("mt97")?, by("mt")?);
    let real = |r: &Value, exp: i64| -> Option<Value> {
        r["real"]
            .as_array()?
            .iter()
            .find(|x| x["scale_exp"].as_i64() == Some(exp))
            .cloned()
    };
    let mask = |r: &Value, exp| {
        real(r, exp).map_or("–".into(), |x| {
            let (d, n) = (u(&x, "mask_diff"), u(&x, "reference_hits"));
            if d == 0 {
                "0 px".to_string()
            } else {
                format!(
                    "{d} of {n} hit px ({:.1} %), {} files",
                    100.0 * d as f64 / n.max(1) as f64,
                    u(&x, "files_with_mask_diff")
                )
            }
        })
    };
    let ids = |r: &Value| {
        let id = |e| real(r, e).map_or("–".into(), |x| u(&x, "id_diff").to_string());
        format!("{} / {}", id(0), id(-10))
    };
    let holes = |r: &Value, s: &str| {
        suite(r, s).map_or("–".into(), |m| {
            format!("{} of {}", u(m, "holes"), u(m, "ref_hit_rays"))
        })
    };
    let files = real(after, 0).map_or(0, |x| u(&x, "files"));
    let rows: Vec<[String; 3]> = vec![
        [
            format!("real files ({files}), mask diff vs `mt-f64`, as they are"),
            mask(before, 0),
            mask(after, 0),
        ],
        [
            "the same files scaled by 2^-10".into(),
            mask(before, -10),
            mask(after, -10),
        ],
        [
            "triangle id diff vs `mt-f64` (2^0 / 2^-10)".into(),
            ids(before),
            ids(after),
        ],
        [
            "stability `scale` suite holes (1e-6 … 1e6)".into(),
            holes(before, "scale"),
            holes(after, "scale"),
        ],
        [
            "grazing holes (1e-1 … 1e-7 rad)".into(),
            holes(before, "grazing"),
            holes(after, "grazing"),
        ],
        [
            "`degenerate` suite holes (the 2e-4 right triangle hit dead centre)".into(),
            holes(before, "degenerate"),
            holes(after, "degenerate"),
        ],
    ];
    let mut out =
        String::from("| | before (`mt97` default) | after (`mt` default) |\n|---|---|---|\n");
    for [a, b, c] in rows {
        out += &format!("| {a} | {b} | {c} |\n");
    }
    Ok(out)
}
