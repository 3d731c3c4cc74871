//! docs/cli.md's table from `bench cli`'s JSON (docs/cli.json): per tool and image size, the
//! whole process's median wall time and its phases, then the cast rates from the two sizes
//! and the write share, so the numbers a user feels sit next to where they go.

use serde_json::Value;

use super::docs_perf::adapter_label;

fn ms(v: &Value) -> String {
    v.as_f64().map_or("–".into(), |x| format!("{x:.0}"))
}

/// The table and the lines under it.
pub fn markdown(v: &Value) -> String {
    let mut s = String::from(
        "| tool | image | whole process (ms) | load | device, upload + BVH build | cast + readback | write | rest |\n|---|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for (tool, key) in [("tuvcast render", "tuvcast"), ("numpy + Embree", "embree")] {
        for c in v[key].as_array().into_iter().flatten() {
            let p = &c["phases_ms"];
            let known: f64 = ["load", "upload", "render", "write"]
                .iter()
                .filter_map(|k| p[*k].as_f64())
                .sum();
            let rest = c["wall_ms"].as_f64().map(|w| w - known);
            s += &format!(
                "| {tool} | {}×{} | {} | {} | {} | {} | {} | {} |\n",
                c["width"],
                c["height"],
                ms(&c["wall_ms"]),
                ms(&p["load"]),
                ms(&p["upload"]),
                ms(&p["render"]),
                ms(&p["write"]),
                rest.map_or("–".into(), |r| format!("{r:.0}")),
            );
        }
    }
    let rate = |k: &str| {
        v["rate_mrays_per_s"][k]
            .as_f64()
            .map_or("not measured".into(), |r| format!("{r:.2} Mrays/s"))
    };
    s += &format!(
        "\n{} triangles, medians of {} runs, on {}. Cast rate from the two sizes (extra rays over extra wall time): tuvcast {}, numpy + Embree {}",
        super::docs_reference::thousands(v["triangles"].as_u64().unwrap_or(0)),
        v["repeat"],
        adapter_label(v["adapter"].as_str().unwrap_or("?")),
        rate("tuvcast"),
        rate("embree"),
    );
    if let Some(r) = v["rate_ratio"].as_f64() {
        s += &format!(" ({r:.2}×)");
    }
    s += ".";
    if let Some(w) = v["write_share_at_largest"].as_f64() {
        s += &format!(
            " Writing takes {:.0} % of the whole `tuvcast render` at the largest size.",
            w * 100.0
        );
    }
    if let Some(a) = v["mask_agreement_at_largest"].as_f64() {
        s += &format!(" The two masks agree on {:.4} % of the pixels.", a * 100.0);
    }
    if let Some(n) = v["embree_note"].as_str() {
        s += &format!(" ({n}.)");
    }
    s.push('\n');
    s
}
