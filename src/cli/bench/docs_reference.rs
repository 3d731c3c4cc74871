//! Renderers of the reference tables: the method list and the BVH's binding split from the
//! code's own metadata (so a column such as "bytes" can only hold what the code says), and
//! the prose tables (camera options, file lists, flags, ...) from `docs/tables.json`, where
//! their text is edited.

use anyhow::{Context, Result};
use serde_json::Value;
use tuvcast::gpu::scene::{NODE_BINDINGS, TRIANGLE_BINDINGS, VERTEX_BINDINGS, WIDE_BINDINGS};
use tuvcast::gpu::scene::{TRIANGLE_BYTES, VERTEX_BYTES};
use tuvcast::shaders::binding_map::CAST;
use tuvcast::Method;

/// A Markdown table of `header` (with its delimiter row `rule`) and `rows`.
pub fn table(header: &[&str], rule: &[&str], rows: &[Vec<String>]) -> String {
    let line = |cells: &[&str]| format!("| {} |\n", cells.join(" | "));
    let mut out = line(header);
    out += &format!("|{}|\n", rule.join("|"));
    for r in rows {
        out += &line(&r.iter().map(String::as_str).collect::<Vec<_>>());
    }
    out
}

/// The method table: needs, GPU bytes per triangle, precomputation and promise, from
/// [`Method`]'s functions (also `tuvcast info --methods`).
pub fn methods_markdown() -> String {
    let rows: Vec<Vec<String>> = Method::ALL
        .iter()
        .map(|&m| {
            let default = if m == Method::default() {
                " (default)"
            } else {
                ""
            };
            vec![
                format!("`{}`{default}", m.name()),
                if m.requires_f64() {
                    "SHADER_F64"
                } else {
                    "–"
                }
                .into(),
                format!(
                    "{} ({})",
                    TRIANGLE_BYTES + m.extra_bytes_per_triangle() as u64,
                    m.extra_bytes_per_triangle()
                ),
                m.precomputes().into(),
                m.promise().into(),
            ]
        })
        .collect();
    table(
        &[
            "method",
            "needs",
            "GPU bytes / triangle (extra)",
            "precomputes",
            "promise",
        ],
        &["---"; 5],
        &rows,
    )
}

pub fn methods(_: &str, _: &[Value]) -> Result<String> {
    Ok(methods_markdown())
}

/// Lavapipe's storage binding size, `min(max_storage_buffer_binding_size, max_buffer_size)`
/// at the adapter's maxima (Mesa 25.0.7), which the table's last column is computed for.
const LAVAPIPE_BINDING_BYTES: u64 = 128 << 20;

/// The BVH path's split arrays: element size, bindings (from the binding map) and the most
/// elements that fit lavapipe's bindings.
pub fn bvh_bindings(_: &str, _: &[Value]) -> Result<String> {
    let slots = |names: &[&str]| -> Result<String> {
        let mut v = Vec::new();
        for n in names {
            let (b, _) = CAST
                .iter()
                .find(|(_, g)| *g == Some(*n))
                .with_context(|| format!("no binding named {n}"))?;
            v.push(b.to_string());
        }
        Ok(format!("{} ({})", names.len(), v.join(", ")))
    };
    let node = std::mem::size_of::<tuvcast::accel::BvhNode>() as u64;
    let data = 16 * 3u64;
    let wide = std::mem::size_of::<tuvcast::accel::WideNode>() as u64;
    let arrays: [(&str, u64, u64, &[&str], &str); 6] = [
        (
            "nodes",
            node,
            NODE_BINDINGS,
            &["nodes", "nodes1", "nodes2"],
            "nodes",
        ),
        (
            "reordered triangles",
            TRIANGLE_BYTES,
            TRIANGLE_BINDINGS,
            &["triangles", "triangles1"],
            "triangles",
        ),
        (
            "inline vertices (3 per triangle, leaf order)",
            VERTEX_BYTES,
            VERTEX_BINDINGS,
            &[
                "positions",
                "positions1",
                "positions2",
                "positions3",
                "positions4",
                "positions5",
            ],
            "vertices",
        ),
        (
            "4-wide quantized nodes (`wide` kernels)",
            wide,
            WIDE_BINDINGS,
            &["wide_nodes", "wide_nodes1"],
            "wide nodes",
        ),
        ("id map", 4, 1, &["tri_ids"], "triangles"),
        (
            "method data (BW, HH: 48 B)",
            data,
            1,
            &["tri_data"],
            "triangles for baldwin-weber / havel-herout",
        ),
    ];
    let mut rows = Vec::new();
    for (what, bytes, n, names, unit) in arrays {
        assert_eq!(names.len() as u64, n, "{what}: bindings and names disagree");
        rows.push(vec![
            what.to_string(),
            format!("{bytes} B"),
            slots(names)?,
            format!("{} {unit}", thousands(n * LAVAPIPE_BINDING_BYTES / bytes)),
        ]);
    }
    Ok(table(
        &[
            "array",
            "element",
            "bindings",
            "max on lavapipe (128 MiB each)",
        ],
        &["---", "---:", "---:", "---:"],
        &rows,
    ))
}

/// `n` with commas between thousands.
pub fn thousands(n: u64) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// A prose table from `docs/tables.json`: `{NAME: {"columns": [...], "align": [...],
/// "rows": [[...]]}}` (`align`: one delimiter cell per column, `---` where left out).
/// The conformance table from `docs/gltf_conformance.json`, which `tests/cpu/conformance.rs`
/// checks against what it counts (and writes with `TUVCAST_BLESS=1`).
pub fn conformance(_: &str, v: &[Value]) -> Result<String> {
    let j = v.first().context("no source")?;
    let n = |k: &str| -> Result<String> {
        Ok(thousands(j[k].as_u64().with_context(|| format!("no {k}"))?))
    };
    let rows = vec![
        vec![
            "valid (validator + Positive)".into(),
            n("valid")?,
            n("valid_loaded")?,
            n("valid_mismatch")?,
            n("valid_refused")?,
        ],
        vec![
            "invalid (validator + Positive)".into(),
            n("invalid")?,
            n("invalid_loaded")?,
            n("invalid_mismatch")?,
            n("invalid_refused")?,
        ],
        vec![
            "Negative/".into(),
            n("negative")?,
            thousands(
                j["negative"].as_u64().context("no negative")?
                    - j["negative_refused"]
                        .as_u64()
                        .context("no negative_refused")?,
            ),
            String::new(),
            n("negative_refused")?,
        ],
    ];
    let mut t = table(
        &["files", "count", "loaded", "count mismatches", "refused"],
        &["---", "---:", "---:", "---:", "---:"],
        &rows,
    );
    t += &format!("\npanics: {}\n", n("panics")?);
    Ok(t)
}

/// A count in binary units where it is a whole number of them (2 GiB, 64 Mi, as the CLI's
/// K/M/G suffixes read), else in digits (50,000,000).
fn binary(n: u64, bytes: bool) -> String {
    let unit = if bytes { "iB" } else { "i" };
    for (shift, p) in [(40, "T"), (30, "G"), (20, "M"), (10, "K")] {
        if n >= 1 << shift && n % (1 << shift) == 0 && n >> shift < 1024 {
            return format!("{} {p}{unit}", n >> shift);
        }
    }
    thousands(n) + if bytes { " bytes" } else { "" }
}

/// The loader's resource bounds: the defaults from `Limits::default()` and
/// `DEFAULT_MAX_IMAGE_PIXELS`, the other columns from `docs/tables.json`'s `fuzz_limits`
/// (which has no default column, so it cannot go stale).
pub fn limits(name: &str, v: &[Value]) -> Result<String> {
    let l = tuvcast::Limits::default();
    let default = |limit: &str| -> Result<String> {
        Ok(match limit {
            "`max_file_bytes`" => binary(l.max_file_bytes, true),
            "`max_buffer_bytes`" => binary(l.max_buffer_bytes, true),
            "`max_json_tokens`" => binary(l.max_json_tokens, false),
            "`max_triangles`" => binary(l.max_triangles, false),
            "`max_drawn_triangles`" => binary(l.max_drawn_triangles, false),
            "`max_vertices`" => binary(l.max_vertices, false),
            "`max_nodes`" => binary(l.max_nodes, false),
            "`max_depth`" => l.max_depth.to_string(),
            "image pixels" => format!(
                "{} (`DEFAULT_MAX_IMAGE_PIXELS`)",
                binary(tuvcast::DEFAULT_MAX_IMAGE_PIXELS, false)
            ),
            other => anyhow::bail!("{name}: no default known for {other}"),
        })
    };
    let t = &v.first().context("no source")?[name];
    let mut rows = Vec::new();
    for r in t["rows"].as_array().context("rows")? {
        let cells: Vec<String> = r
            .as_array()
            .context("a row")?
            .iter()
            .map(|c| c.as_str().unwrap_or_default().to_string())
            .collect();
        anyhow::ensure!(cells.len() == 3, "{name}: a row of {} cells", cells.len());
        rows.push(vec![
            cells[0].clone(),
            default(&cells[0])?,
            cells[1].clone(),
            cells[2].clone(),
        ]);
    }
    Ok(table(
        &["limit", "default", "CLI", "checked"],
        &[" --- "; 4],
        &rows,
    ))
}

pub fn prose(name: &str, v: &[Value]) -> Result<String> {
    let t = &v.first().context("no source")?[name];
    let strs = |x: &Value| -> Result<Vec<String>> {
        x.as_array()
            .context("not an array")?
            .iter()
            .map(|c| c.as_str().map(str::to_string).context("not a string"))
            .collect()
    };
    let cols = strs(&t["columns"]).with_context(|| format!("{name}: columns"))?;
    let align = if t["align"].is_null() {
        vec!["---".to_string(); cols.len()]
    } else {
        strs(&t["align"]).with_context(|| format!("{name}: align"))?
    };
    let mut rows = Vec::new();
    for r in t["rows"]
        .as_array()
        .with_context(|| format!("{name}: rows"))?
    {
        let r = strs(r).with_context(|| format!("{name}: a row"))?;
        anyhow::ensure!(r.len() == cols.len(), "{name}: a row of {} cells", r.len());
        rows.push(r);
    }
    let c: Vec<&str> = cols.iter().map(String::as_str).collect();
    let a: Vec<&str> = align.iter().map(String::as_str).collect();
    Ok(table(&c, &a, &rows))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thousands_groups_by_three() {
        assert_eq!(thousands(0), "0");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(12_582_912), "12,582,912");
    }

    #[test]
    fn method_bytes_come_from_the_method() {
        let md = methods_markdown();
        assert!(md.contains("| `baldwin-weber` | – | 64 (48) |"), "{md}");
        assert!(md.contains("| `mt` (default) | – | 16 (0) |"), "{md}");
    }
}
