//! The Markdown table of `tuvcast bench candidates`, rendered from its JSON
//! (`docs/methods_candidates.json`) by [`candidates_markdown`], a plain function of the parsed
//! JSON, registered as region `methods_candidates` of docs/methods.md in [`super::docs_tables`].

use serde_json::Value;

fn f(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or(f64::NAN)
}

fn u(v: &Value, key: &str) -> u64 {
    v[key].as_u64().unwrap_or(0)
}

/// Holes / doubles / other-tri (of reference-hit rays) of one suite.
fn holes(h: &Value) -> String {
    let n = u(h, "ref_hit_rays");
    format!(
        "{} ({:.3} %) / {} / {} (of {n})",
        u(h, "holes"),
        100.0 * u(h, "holes") as f64 / n.max(1) as f64,
        u(h, "double_hits"),
        u(h, "other_triangle")
    )
}

/// The real-file cell: mask diff / id diff at each scale.
fn real(r: &Value) -> String {
    let Some(v) = r.as_array().filter(|v| !v.is_empty()) else {
        return "–".into();
    };
    v.iter()
        .map(|x| {
            format!(
                "2^{}: {} / {} (of {})",
                x["scale_exp"],
                u(x, "mask_diff"),
                u(x, "id_diff"),
                u(x, "reference_hits")
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// The sweep cell: "holds", or where it fails and how.
fn sweep(s: &Value) -> String {
    let steps = s.as_array().cloned().unwrap_or_default();
    let bad: Vec<String> = steps
        .iter()
        .filter(|x| u(x, "id_diff") + u(x, "t_diff") + u(x, "uv_diff") > 0)
        .map(|x| {
            format!(
                "2^{}: {} id, {} t, {} uv px",
                x["k"],
                u(x, "id_diff"),
                u(x, "t_diff"),
                u(x, "uv_diff")
            )
        })
        .collect();
    if steps.is_empty() {
        "–".into()
    } else if bad.is_empty() {
        "holds".into()
    } else {
        format!("fails: {}", bad.join("; "))
    }
}

/// The table from the parsed `methods_candidates.json`: one row per entry (speed per scene as
/// the median kernel time with quartiles and the paired ratio to mt97; holes on suites 1 and
/// 2; real files against mt-f64; the scale sweep).
pub fn candidates_markdown(json: &Value) -> String {
    let entries = json["entries"].as_array().cloned().unwrap_or_default();
    let scenes: Vec<String> = entries
        .first()
        .and_then(|e| e["speed"].as_array())
        .map(|v| {
            v.iter()
                .map(|s| {
                    format!(
                        "{} ({}, {} tris)",
                        s["scene"].as_str().unwrap_or("?"),
                        s["accel"].as_str().unwrap_or("?"),
                        s["triangles"]
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    let mut head = vec!["candidate".to_string(), "refuses".into()];
    for s in &scenes {
        head.push(format!(
            "{s}: kernel ms, median [p25, p75]; ×mt97's, paired median (95 % interval)"
        ));
    }
    head.extend([
        "suite 1 (shared edges/vertices): holes / doubles / other-tri".into(),
        "grazing: holes / doubles / other-tri".into(),
        "real files vs mt-f64: mask diff / id diff (of reference hits)".into(),
        "scale sweep 2^-40 … 2^40 (BVH)".into(),
    ]);
    let mut out = format!("| {} |\n|{}\n", head.join(" | "), "---|".repeat(head.len()));
    for e in &entries {
        let mut row = vec![
            format!(
                "{} `{}`",
                e["letter"].as_str().unwrap_or(""),
                e["name"].as_str().unwrap_or("?")
            ),
            // A `|` in a cell must be escaped, even inside a code span.
            format!(
                "`{}`",
                e["refuses"].as_str().unwrap_or("").replace('|', "\\|")
            ),
        ];
        for s in e["speed"].as_array().into_iter().flatten() {
            let (k, r) = (&s["kernel_ms"], &s["ratio_to_mt97"]);
            row.push(format!(
                "{:.2} [{:.2}, {:.2}]; ×{:.3} ({:.3} … {:.3})",
                f(k, "median"),
                f(k, "p25"),
                f(k, "p75"),
                f(r, "median"),
                f(r, "ci95_lo"),
                f(r, "ci95_hi")
            ));
        }
        row.push(holes(&e["watertight"]));
        row.push(holes(&e["grazing"]));
        row.push(real(&e["real"]));
        row.push(sweep(&e["sweep"]));
        out += &format!("| {} |\n", row.join(" | "));
    }
    out += &mt_vs_mt97(&entries);
    let rounds = json["rounds"].as_u64().unwrap_or(0);
    out += &format!(
        "\n({} interleaved rounds at {}×{}, {}; {} real files at each scale; speed from GPU timestamps.)\n",
        rounds,
        json["width"],
        json["height"],
        json["adapter"].as_str().unwrap_or("?"),
        json["real_files"]
    );
    out
}

/// The paired ratio of `mt`'s kernel time to `mt97`'s per scene, in words, from the table's
/// data (the question "is mt slower than mt97?").
fn mt_vs_mt97(entries: &[Value]) -> String {
    let Some(mt) = entries.iter().find(|e| e["name"] == "mt") else {
        return String::new();
    };
    let cells: Vec<String> = mt["speed"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|s| {
            let r = &s["ratio_to_mt97"];
            let (lo, hi) = (f(r, "ci95_lo"), f(r, "ci95_hi"));
            let verdict = if hi < 1.0 {
                "mt faster"
            } else if lo > 1.0 {
                "mt slower"
            } else {
                "not resolved: the interval contains 1"
            };
            format!(
                "{}: median {:.3}, 95 % interval of the median [{lo:.3}, {hi:.3}] ({verdict}), \
                 quartiles of the pairs [{:.3}, {:.3}], {} pairs",
                s["scene"].as_str().unwrap_or("?"),
                f(r, "median"),
                f(r, "p25"),
                f(r, "p75"),
                u(r, "samples")
            )
        })
        .collect();
    if cells.is_empty() {
        return String::new();
    }
    format!(
        "\n`mt`'s kernel time over `mt97`'s, paired round by round: {}.\n",
        cells.join("; ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failing_sweep_names_the_exponent_and_a_holding_one_says_so() {
        let json = serde_json::json!({
            "rounds": 3, "width": 8, "height": 6, "adapter": "x", "real_files": 0,
            "entries": [
                {"letter": "A", "name": "a", "refuses": "det == 0", "speed": [],
                 "watertight": {"ref_hit_rays": 10, "holes": 1, "double_hits": 2, "other_triangle": 3},
                 "grazing": {"ref_hit_rays": 4, "holes": 0, "double_hits": 0, "other_triangle": 0},
                 "real": [],
                 "sweep": [{"k": -40, "id_diff": 0, "t_diff": 5, "uv_diff": 0}, {"k": 0, "id_diff": 0, "t_diff": 0, "uv_diff": 0}]},
                {"letter": "B", "name": "b", "refuses": "x", "speed": [],
                 "watertight": {}, "grazing": {}, "real": [],
                 "sweep": [{"k": 0, "id_diff": 0, "t_diff": 0, "uv_diff": 0}]}
            ]
        });
        let md = candidates_markdown(&json);
        assert!(md.contains("fails: 2^-40: 0 id, 5 t, 0 uv px"), "{md}");
        assert!(md.contains("| holds |"), "{md}");
        assert!(md.contains("1 (10.000 %) / 2 / 3 (of 10)"), "{md}");
    }
}
