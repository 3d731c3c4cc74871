//! docs/query.md's "Against Open3D" table from `bench points`' JSON (docs/points.json): the
//! rates of distance and signed distance next to Open3D's `RaycastingScene`, and where their
//! answers differ, which is right by the f64 reference.

use serde_json::Value;

use super::docs_perf::adapter_label;

fn num(v: &Value, digits: usize) -> String {
    v.as_f64().map_or("–".into(), |x| format!("{x:.digits$}"))
}

/// The table and the lines under it.
pub fn markdown(v: &Value) -> String {
    let mut s = String::from(
        "| query | tuvcast (ms) | tuvcast (M points/s) | Open3D (ms) | Open3D (M points/s) | × Open3D |\n|---|---:|---:|---:|---:|---:|\n",
    );
    for (key, label) in [("distance", "distance"), ("signed", "signed distance")] {
        s += &format!(
            "| {label} | {} | {} | {} | {} | {} |\n",
            num(&v["tuvcast"][format!("{key}_ms")], 0),
            num(&v["tuvcast"][format!("{key}_mpts")], 3),
            num(&v["open3d"][format!("{key}_ms")], 0),
            num(&v["open3d"][format!("{key}_mpts")], 3),
            num(&v["ratio"][key], 2),
        );
    }
    s += &format!(
        "\n{} points uniform in [−1.5, 1.5]³ against a {}-triangle UV sphere of radius 1; one call each (tuvcast: points uploaded, every dispatch, results read back; Open3D {}: its scene built beforehand), medians of {} runs after a warm-up, side by side in one run on {}.",
        super::docs_reference::thousands(v["points"].as_u64().unwrap_or(0)),
        super::docs_reference::thousands(v["triangles"].as_u64().unwrap_or(0)),
        v["open3d"]["version"].as_str().unwrap_or("?"),
        v["repeat"],
        adapter_label(v["adapter"].as_str().unwrap_or("?")),
    );
    for (key, label) in [("distance", "Distances"), ("signed", "Signed distances")] {
        let d = &v["answers"][key];
        if d.is_null() {
            continue;
        }
        s += &format!(
            " {label} differ by more than 1e-5 (of 1 + the distance) at {} points; of the {} checked against the f64 reference, tuvcast is right at {}, Open3D at {}, neither or both at {}.",
            d["differ"], d["judged"], d["tuvcast_right"], d["open3d_right"], d["other"],
        );
    }
    if let Some(n) = v["answers"]["ids_same"].as_u64() {
        s += &format!(
            " The closest triangle's id is the same at {} points (elsewhere a vertex or edge is closest, shared by several triangles at the same distance).",
            super::docs_reference::thousands(n)
        );
    }
    s
}
