//! docs/rays.md's all-hits tables from `bench hits`' JSON (docs/hits.json): each query's
//! median time for tuvcast and Open3D side by side, and where their answers differ, which one
//! the f64 reference sides with.

use serde_json::Value;

use super::docs_perf::adapter_label;

fn num(v: &Value, digits: usize) -> String {
    v.as_f64().map_or("–".into(), |x| format!("{x:.digits$}"))
}

/// A histogram's non-zero entries as `count: rays` pairs.
fn counts(h: &Value) -> String {
    let pairs: Vec<String> = (h.as_array().into_iter().flatten().enumerate())
        .filter(|(_, n)| n.as_u64().unwrap_or(0) > 0)
        .map(|(c, n)| format!("{c}: {n}"))
        .collect();
    pairs.join(", ")
}

/// The tables and the line under them.
pub fn markdown(v: &Value) -> String {
    let (t, o) = (&v["tuvcast"], &v["open3d"]);
    let mut s = String::from(
        "| query | inputs | tuvcast (ms) | Open3D (ms) | tuvcast M/s | Open3D M/s | × Open3D |\n|---|---:|---:|---:|---:|---:|---:|\n",
    );
    let rays = v["rays"].as_f64().unwrap_or(0.0);
    let points = v["points"].as_f64().unwrap_or(0.0);
    let queries = [
        ("any hit (`test_occlusions`)", "any_ms", rays, "rays"),
        ("count (`count_intersections`)", "count_ms", rays, "rays"),
        ("list (`list_intersections`)", "list_ms", rays, "rays"),
        (
            "occupancy (`compute_occupancy`)",
            "occupancy_ms",
            points,
            "points",
        ),
    ];
    for (label, key, n, what) in queries {
        let (a, b) = (t[key].as_f64(), o[key].as_f64());
        let rate = |ms: Option<f64>| ms.map(|ms| n / ms / 1e3);
        let ratio = match (a, b) {
            (Some(a), Some(b)) => format!("{:.2}", b / a),
            _ => "–".into(),
        };
        s += &format!(
            "| {label} | {} {what} | {} | {} | {} | {} | {ratio} |\n",
            super::docs_reference::thousands(n as u64),
            num(&t[key], 0),
            num(&o[key], 0),
            rate(a).map_or("–".into(), |x| format!("{x:.2}")),
            rate(b).map_or("–".into(), |x| format!("{x:.2}")),
        );
    }
    s += "\n| query | compared | differ | settled by f64 | tuvcast right | Open3D right | neither |\n|---|---:|---:|---:|---:|---:|---:|\n";
    for q in ["any", "count", "occupancy"] {
        let g = &v["agreement"][q];
        if g.is_null() {
            continue;
        }
        s += &format!(
            "| {q} | {} | {} | {} | {} | {} | {} |\n",
            g["compared"],
            g["differ"],
            g["settled"],
            g["tuvcast_right"],
            g["open3d_right"],
            g["neither_right"]
        );
    }
    let e = &v["agreement"]["edge"];
    if !e.is_null() {
        s += &format!(
            "\nRays aimed exactly through {} vertices and edge midpoints of the sphere and its centre (2 crossings each): tuvcast (`{}`, each tie given to one triangle) counts other than 2 for {}, Open3D for {} (Open3D's counts, count: rays: {}).\n",
            e["rays"], v["method"].as_str().unwrap_or("?"), e["tuvcast_not_2"], e["open3d_not_2"], counts(&e["open3d_counts"])
        );
    }
    s += &format!(
        "\n{} triangles (a UV sphere, {}), tuvcast `{}` on the BVH, occupancy by {}; medians of {} runs after each tool's scene is built, on {} and Open3D {} ({} threads); list crossings: tuvcast {}, Open3D {}.",
        super::docs_reference::thousands(v["triangles"].as_u64().unwrap_or(0)),
        if v["closed"].as_bool() == Some(true) { "closed" } else { "not closed" },
        v["method"].as_str().unwrap_or("?"),
        t["occupancy_method"].as_str().unwrap_or("?"),
        v["repeat"],
        adapter_label(v["adapter"].as_str().unwrap_or("?")),
        o["open3d"].as_str().unwrap_or("–"),
        o["threads"],
        t["crossings"],
        v["agreement"]["list_total"]["open3d"],
    );
    s
}
