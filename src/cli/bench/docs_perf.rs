//! Renderers of the measured speed tables from their benches' JSON: the README's brute-force
//! kernel figures (`bench kernel --json`), docs/accel.md's BVH-against-Embree table
//! (`bench accel --json` and `benches/embree/bench_embree.py --json`) and its ray-query table
//! (`bench accel --ray-query --json`).

use anyhow::{Context, Result};
use serde_json::Value;

use super::docs_reference::thousands;

pub(super) fn arr<'a>(v: &'a Value, k: &str) -> Result<&'a Vec<Value>> {
    v[k].as_array().with_context(|| format!("no {k} array"))
}

pub(super) fn f(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or(f64::NAN)
}

pub(super) fn s<'a>(v: &'a Value, k: &str) -> &'a str {
    v[k].as_str().unwrap_or("?")
}

/// "llvmpipe, Mesa 25.0.7" out of wgpu's adapter string.
pub(super) fn adapter_label(a: &str) -> String {
    let name = a.split(" (").next().unwrap_or(a);
    match a.split("Mesa ").nth(1) {
        Some(rest) => {
            let v: String = rest
                .chars()
                .take_while(|c| c.is_ascii_digit() || *c == '.')
                .collect();
            format!("{name}, Mesa {v}")
        }
        None => name.to_string(),
    }
}

/// One line per JSON (adapter), one column per scene: G tests/s and Mrays/s.
pub fn kernel_speed(_: &str, v: &[Value]) -> Result<String> {
    let first = v.first().context("no source")?;
    let scenes: Vec<(String, u64)> = arr(first, "rows")?
        .iter()
        .map(|r| {
            (
                s(r, "scene").to_string(),
                r["triangles"].as_u64().unwrap_or(0),
            )
        })
        .collect();
    let mut out = String::from("| adapter | method |");
    let mut rule = String::from("|---|---|");
    for (scene, n) in &scenes {
        out += &format!(" {scene} ({} triangles) |", thousands(*n));
        rule += "---|";
    }
    out += &format!("\n{rule}\n");
    for j in v {
        let rows = arr(j, "rows")?;
        let method = rows.first().map_or("?", |r| s(r, "method"));
        out += &format!("| {} | `{method}` |", adapter_label(s(j, "adapter")));
        for (scene, _) in &scenes {
            let r = rows
                .iter()
                .find(|r| s(r, "scene") == scene)
                .with_context(|| format!("{scene} missing"))?;
            out += &format!(
                " {:.2} G tests/s, {:.2} Mrays/s |",
                f(r, "g_tests_per_s"),
                f(r, "mrays_per_s")
            );
        }
        out += "\n";
    }
    let (w, h) = (first["width"].as_u64(), first["height"].as_u64());
    if let (Some(w), Some(h)) = (w, h) {
        out += &format!(
            "\n{w}×{h} primary rays, `--accel none`, GPU time submit to idle, median of {}.\n",
            first["repeat"]
        );
    }
    Ok(out)
}

/// tuvcast's BVH kernels against Embree on the same exported scenes and rays.
pub fn accel_embree(_: &str, v: &[Value]) -> Result<String> {
    let (t, e) = (
        v.first().context("tuvcast JSON")?,
        v.get(1).context("Embree JSON")?,
    );
    let rows: Vec<&Value> = arr(t, "rows")?
        .iter()
        .filter(|r| r["accel"] == "bvh" && !s(r, "scene").starts_with("crossover"))
        .collect();
    let mut kernels: Vec<&str> = rows.iter().map(|r| s(r, "kernel")).collect();
    kernels.sort();
    kernels.dedup();
    let mut head = String::from("| scene | triangles | build ms (tuvcast) |");
    for k in &kernels {
        head += &format!(" {k} Mrays/s (wall / per CPU-s) |");
    }
    head += " Embree build ms | Embree Mrays/s (wall / per CPU-s) | best tuvcast / Embree (wall / CPU) | nodes, tris per ray | mask agreement / ids agree / t max rel. diff |";
    let cols = head.matches('|').count() - 1;
    let mut out = format!("{head}\n|{}\n", "---|".repeat(cols));
    let mut scenes: Vec<&str> = Vec::new();
    for r in &rows {
        if !scenes.contains(&s(r, "scene")) {
            scenes.push(s(r, "scene"));
        }
    }
    let embree = arr(e, "rows")?;
    let mut ratios: Vec<f64> = Vec::new();
    for sc in scenes {
        let mine: Vec<&&Value> = rows.iter().filter(|r| s(r, "scene") == sc).collect();
        let any = mine[0];
        let mut cells = vec![
            sc.to_string(),
            thousands(any["triangles"].as_u64().unwrap_or(0)),
            format!("{:.1}", f(any, "build_ms")),
        ];
        for k in &kernels {
            cells.push(
                mine.iter()
                    .find(|r| s(r, "kernel") == *k)
                    .map_or("-".into(), |r| {
                        format!(
                            "{:.2} / {:.2}",
                            f(r, "mrays_per_s"),
                            f(r, "mrays_per_cpu_s")
                        )
                    }),
            );
        }
        match embree.iter().find(|m| s(m, "scene") == sc) {
            Some(m) => {
                let best = |k| mine.iter().map(|r| f(r, k)).fold(0.0, f64::max);
                cells.push(format!("{:.1}", f(m, "build_ms")));
                cells.push(format!(
                    "{:.2} / {:.2}",
                    f(m, "mrays_per_s"),
                    f(m, "mrays_per_cpu_s")
                ));
                let cpu = best("mrays_per_cpu_s") / f(m, "mrays_per_cpu_s");
                ratios.push(cpu);
                cells.push(format!(
                    "{:.2} / {cpu:.2}",
                    best("mrays_per_s") / f(m, "mrays_per_s")
                ));
            }
            None => cells.extend(["-".to_string(), "-".into(), "-".into()]),
        }
        cells.push(format!(
            "{:.1}, {:.1}",
            f(any, "nodes_per_ray"),
            f(any, "triangles_per_ray")
        ));
        cells.push(
            embree
                .iter()
                .find(|m| s(m, "scene") == sc)
                .map_or("-".into(), |m| {
                    format!(
                        "{:.2} % / {:.3} % / {:.1e}",
                        100.0 * f(m, "hit_mask_agree"),
                        100.0 * f(m, "id_agree_on_common_hits"),
                        f(m, "t_max_rel_diff")
                    )
                }),
        );
        out += &format!("| {} |\n", cells.join(" | "));
    }
    let (lo, hi) = ratios
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &r| (a.min(r), b.max(r)));
    // Time at ~1M over time at ~10k triangles, on spheres.
    let growth = |rows: &[Value], kernel: Option<&str>| -> Option<f64> {
        let at = |n: f64| {
            rows.iter()
                .filter(|r| s(r, "scene").starts_with("sphere"))
                .filter(|r| kernel.is_none_or(|k| s(r, "kernel") == k))
                .find(|r| (f(r, "triangles") - n).abs() * 5.0 < n)
                .map(|r| f(r, "median_wall_ms"))
        };
        Some(at(1e6)? / at(1e4)?)
    };
    let opt = |g: Option<f64>| g.map_or("–".into(), |g| format!("{g:.2}"));
    // `bench accel` takes the growth from the first kernel it was given (its first BVH row).
    let first = rows.first().map_or("quad", |r| s(r, "kernel"));
    // Runs before `cpu_clock` was recorded read /proc/self/stat's ticks.
    let clock = match t["cpu_clock"].as_str() {
        Some("schedstat_ns") => "tuvcast's CPU time from each thread's schedstat, in ns",
        _ => "tuvcast's CPU time from /proc/self/stat, whose 10 ms ticks make each CPU median good to ±10 ms",
    };
    let (cpu_lo, cpu_hi) = rows
        .iter()
        .map(|r| f(r, "median_cpu_ms"))
        .fold((f64::INFINITY, 0.0f64), |(a, b), c| (a.min(c), b.max(c)));
    out += &format!(
        "\n{}×{} primary rays, median of {}, {}. Best tuvcast kernel / Embree per CPU-s: {lo:.2}–{hi:.2}. \
         Growth, time at 1M over time at 10k triangles (spheres): {} (`{first}`), {} (Embree). {clock} \
         (a frame here takes {cpu_lo:.0}–{cpu_hi:.0} ms of CPU).\n",
        t["width"],
        t["height"],
        t["repeat"],
        adapter_label(s(t, "adapter")),
        opt(t["growth_1m_over_10k"].as_f64()),
        opt(growth(embree, None)),
    );
    Ok(out)
}

/// wgpu's ray queries against tuvcast's BVH (quad kernel) on the same view.
pub fn ray_query(_: &str, v: &[Value]) -> Result<String> {
    let j = v.first().context("no source")?;
    let rq = &j["ray_query"];
    let rq_rows = arr(rq, "rows").context("no ray_query in the JSON (run with --ray-query)")?;
    let mine = arr(j, "rows")?;
    let mut out = String::from(
        "| scene | triangles | ray-query Mrays/s | tuvcast BVH Mrays/s | ray query / tuvcast | ray-query build ms (device) | tuvcast build ms (CPU) | mask agreement | t rel. error, common hits: median / max (count > 1e-3) |\n|---|---:|---:|---:|---:|---:|---:|---:|---|\n",
    );
    for r in rq_rows {
        let sc = s(r, "scene");
        let tv = mine
            .iter()
            .find(|m| s(m, "scene") == sc && m["accel"] == "bvh");
        let opt = |k: &str, p: usize| r[k].as_f64().map(|x| format!("{x:.p$}"));
        let speed = opt("mrays_per_s", 2).unwrap_or_else(|| s(r, "note").to_string());
        let tv_speed = tv.map_or("–".into(), |m| format!("{:.2}", f(m, "mrays_per_s")));
        let ratio = match (r["mrays_per_s"].as_f64(), tv) {
            (Some(q), Some(m)) => format!("{:.2}", q / f(m, "mrays_per_s")),
            _ => "–".into(),
        };
        let build = opt("build_ms", 1).unwrap_or("–".into());
        let tv_build = tv.map_or("–".into(), |m| format!("{:.1}", f(m, "build_ms")));
        let only = |k: &str| r[k].as_u64().unwrap_or(0);
        let mask = match r["mask_agreement_pct"].as_f64() {
            Some(p) if only("rq_only_hits") + only("tuvcast_only_hits") > 0 => format!(
                "{p:.4} % ({} px hit only by the ray query, {} only by tuvcast)",
                only("rq_only_hits"),
                only("tuvcast_only_hits")
            ),
            Some(p) => format!("{p:.4} %"),
            None => "–".into(),
        };
        let err = match (
            r["t_rel_err_median"].as_f64(),
            r["t_rel_err_max"].as_f64(),
            r["t_outliers"].as_u64(),
            r["common_hits"].as_u64(),
        ) {
            (Some(a), Some(b), Some(o), Some(c)) => {
                format!("{a:.1e} / {b:.1e} ({o} of {})", thousands(c))
            }
            _ => "–".into(),
        };
        out += &format!(
            "| {sc} | {} | {speed} | {tv_speed} | {ratio} | {build} | {tv_build} | {mask} | {err} |\n",
            thousands(r["triangles"].as_u64().unwrap_or(0))
        );
    }
    out += &format!(
        "\n{}×{} primary rays, median of {}, ray-query budget {} s per scene; {} (ray query), {} (tuvcast).\n",
        j["width"],
        j["height"],
        j["repeat"],
        rq["timeout_s"],
        adapter_label(s(rq, "adapter")),
        adapter_label(s(j, "adapter"))
    );
    Ok(out)
}
