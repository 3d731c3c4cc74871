//! docs/rays.md's "Speed" tables from `bench rays`' JSON (docs/rays.json): per scene, the
//! whole `tuvcast rays` process (sorted by `auto`, and in order) next to the numpy + Embree
//! script, with the two-count rates; then the kernel's own rates in order and sorted, and what
//! `--sort auto` chose for each batch.

use serde_json::Value;

use super::docs_perf::adapter_label;

fn num(v: &Value, digits: usize) -> String {
    v.as_f64().map_or("–".into(), |x| format!("{x:.digits$}"))
}

fn wall_at(cases: &Value, n: &Value) -> String {
    let c = cases
        .as_array()
        .into_iter()
        .flatten()
        .find(|c| &c["rays"] == n);
    c.map_or("–".into(), |c| num(&c["wall_ms"], 0))
}

/// The tables and the lines under them.
pub fn markdown(v: &Value) -> String {
    let counts: Vec<Value> = v["counts"].as_array().cloned().unwrap_or_default();
    let mut s = String::from("| scene | tool |");
    for n in &counts {
        s += &format!(
            " {} rays (ms) |",
            super::docs_reference::thousands(n.as_u64().unwrap_or(0))
        );
    }
    s += " rate (Mrays/s) | × Embree |\n|---|---|";
    s += &"---:|".repeat(counts.len() + 2);
    s.push('\n');
    let tools = [
        ("tuvcast_auto", "`tuvcast rays` (--sort auto)", "auto"),
        ("tuvcast_off", "`tuvcast rays --sort off`", "off"),
        ("embree", "numpy + Embree", ""),
    ];
    for sc in v["scenes"].as_array().into_iter().flatten() {
        for (key, label, ratio) in tools {
            let cases = &sc["processes"][key];
            if cases.is_null() {
                continue;
            }
            s += &format!("| {} | {label} |", sc["scene"].as_str().unwrap_or("?"));
            for n in &counts {
                s += &format!(" {} |", wall_at(cases, n));
            }
            let r = if ratio.is_empty() {
                "1".to_string()
            } else {
                num(&sc["rate_ratio"][ratio], 2)
            };
            s += &format!(" {} | {r} |\n", num(&sc["rate_mrays_per_s"][key], 3));
        }
    }
    s += &format!(
        "\nWhole process, spawn to exit, medians of {} runs, on {}; rate from the two batch sizes (extra rays over extra wall time, so load and build cancel).",
        v["repeat"],
        adapter_label(v["adapter"].as_str().unwrap_or("?")),
    );
    for sc in v["scenes"].as_array().into_iter().flatten() {
        s += &format!(
            " {}: {} triangles, sorted and unsorted outputs {}",
            sc["scene"].as_str().unwrap_or("?"),
            super::docs_reference::thousands(sc["triangles"].as_u64().unwrap_or(0)),
            if sc["sorted_files_identical"].as_bool() == Some(true) {
                "identical"
            } else {
                "DIFFERENT"
            },
        );
        if let Some(a) = sc["id_agreement_with_embree"].as_f64() {
            s += &format!(", ids as Embree's for {:.3} % of rays", a * 100.0);
        }
        s += ".";
    }
    if let Some(n) = v["embree_note"].as_str() {
        s += &format!(" ({n}.)");
    }
    s += "\n\n| scene | batch | rays | kernel in order (Mrays/s) | sorted (Mrays/s) | sorted speed-up | host: keys, sort, gather (ms) | coherence (bits) | log2 n | `auto` |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---|\n";
    let mut any = false;
    for sc in v["scenes"].as_array().into_iter().flatten() {
        for k in sc["kernel"].as_array().into_iter().flatten() {
            any = true;
            s += &format!(
                "| {} | {} | {} | {} | {} | {}× | {} | {} | {} | {} |\n",
                sc["scene"].as_str().unwrap_or("?"),
                k["batch"].as_str().unwrap_or("?"),
                super::docs_reference::thousands(k["rays"].as_u64().unwrap_or(0)),
                num(&k["mrays_per_s"]["in_order"], 3),
                num(&k["mrays_per_s"]["sorted"], 3),
                num(&k["sorted_speedup"], 2),
                num(&k["sort_host_ms"], 0),
                num(&k["coherence_bits"], 1),
                num(&k["sorted_coherence_bits"], 1),
                if k["auto_sorts"].as_bool() == Some(true) {
                    "sorts"
                } else {
                    "keeps"
                },
            );
        }
    }
    s += if any {
        "\nKernel time from GPU timestamps over the whole ray-batch pass (one buffer, medians)."
    } else {
        "\n(No GPU timestamps on this adapter: no kernel rates.)"
    };
    s.push('\n');
    s
}
