//! docs/views.md's table from `bench views`' JSON (docs/views.json): per scene and view
//! count, the three ways' median times and how many times `render_many` is faster.

use serde_json::Value;

use super::docs_perf::adapter_label;

fn num(v: &Value, digits: usize) -> String {
    v.as_f64().map_or("–".into(), |x| format!("{x:.digits$}"))
}

fn ratio(a: &Value, b: &Value) -> String {
    match (a.as_f64(), b.as_f64()) {
        (Some(a), Some(b)) if b > 0.0 => format!("{:.2}", a / b),
        _ => "–".into(),
    }
}

/// The table and the line under it.
pub fn markdown(v: &Value) -> String {
    let mut s = String::from(
        "| scene | triangles | accel | views | `render_many` (ms) | of which upload + build | N × (upload + `render`) (ms) | × | one upload + N × `render` (ms) | × |\n|---|---:|---|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for sc in v["scenes"].as_array().into_iter().flatten() {
        for c in sc["cases"].as_array().into_iter().flatten() {
            let m = &c["render_many_ms"];
            s += &format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                sc["scene"].as_str().unwrap_or("?"),
                super::docs_reference::thousands(sc["triangles"].as_u64().unwrap_or(0)),
                sc["accel"].as_str().unwrap_or("?"),
                c["views"],
                num(m, 1),
                num(&c["upload_ms"], 1),
                num(&c["singles_ms"], 1),
                ratio(&c["singles_ms"], m),
                num(&c["reuse_ms"], 1),
                ratio(&c["reuse_ms"], m),
            );
        }
    }
    s += &format!(
        "\n{}×{} views, whole calls with readback, medians of {} interleaved runs, on {}; × is how many times `render_many` is faster.",
        v["width"],
        v["height"],
        v["repeat"],
        adapter_label(v["adapter"].as_str().unwrap_or("?")),
    );
    s
}
