//! docs/drivers.md's table: the same BVH kernels and the same whole `tuvcast render` on two
//! lavapipe drivers, Debian 12's backported Mesa 25 and sid's Mesa 26 (scripts/with-mesa26.sh),
//! from `bench accel --json` and `bench cli --out` run on each (issue 13, item 4).

use anyhow::{Context, Result};
use serde_json::Value;

use super::docs_perf::{adapter_label, arr, f, s};
use super::docs_reference::thousands;

/// Sources, in order: `bench accel` on driver A, on driver B, `bench cli` on A, on B.
pub fn markdown(_: &str, v: &[Value]) -> Result<String> {
    let [a, b, ca, cb] = v else {
        anyhow::bail!("needs two bench accel and two bench cli JSON files");
    };
    let (la, lb) = (
        adapter_label(s(a, "adapter")),
        adapter_label(s(b, "adapter")),
    );
    let mut out = format!(
        "| scene | triangles | kernel | {la}: ms (Mrays/s per CPU-s) | {lb}: ms (Mrays/s per CPU-s) | B / A (per CPU-s) |\n|---|---:|---|---:|---:|---:|\n"
    );
    let rows_b = arr(b, "rows")?;
    let mut ratios = Vec::new();
    for r in arr(a, "rows")?.iter().filter(|r| r["accel"] == "bvh") {
        let (scene, kernel) = (s(r, "scene"), s(r, "kernel"));
        let other = rows_b
            .iter()
            .find(|q| q["accel"] == "bvh" && s(q, "scene") == scene && s(q, "kernel") == kernel)
            .with_context(|| format!("{scene} {kernel}: not in the second run"))?;
        let ratio = f(other, "mrays_per_cpu_s") / f(r, "mrays_per_cpu_s");
        ratios.push(ratio);
        out += &format!(
            "| {scene} | {} | {kernel} | {:.1} ({:.2}) | {:.1} ({:.2}) | {ratio:.2}× |\n",
            thousands(r["triangles"].as_u64().unwrap_or(0)),
            f(r, "median_wall_ms"),
            f(r, "mrays_per_cpu_s"),
            f(other, "median_wall_ms"),
            f(other, "mrays_per_cpu_s"),
        );
    }
    ratios.sort_by(f64::total_cmp);
    let median = ratios.get(ratios.len() / 2).copied().unwrap_or(f64::NAN);
    out += &format!(
        "\n{}×{} primary rays, render + readback, median of {} per kernel; B / A is the ratio of rays per CPU-second (robust to other load), median over the rows {median:.2}×.",
        a["width"], a["height"], a["repeat"]
    );
    let cast = |c: &Value| {
        (
            adapter_label(s(c, "adapter")),
            c["rate_mrays_per_s"]["tuvcast"]
                .as_f64()
                .unwrap_or(f64::NAN),
            c["write_share_at_largest"].as_f64().unwrap_or(f64::NAN),
            c["tuvcast"]
                .as_array()
                .and_then(|v| v.last())
                .map_or(f64::NAN, |l| f(l, "wall_ms")),
        )
    };
    let (ca, cb) = (cast(ca), cast(cb));
    out += &format!(
        " The whole `tuvcast render` of the 1M sphere (`bench cli`): cast rate {:.2} Mrays/s on {}, {:.2} on {} ({:.2}×); 2048×1536 in {:.0} ms and {:.0} ms, writing {:.0} % and {:.0} % of it.\n",
        ca.1, ca.0, cb.1, cb.0, cb.1 / ca.1, ca.3, cb.3, 100.0 * ca.2, 100.0 * cb.2
    );
    Ok(out)
}
