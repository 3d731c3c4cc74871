//! The renderers of docs/instancing.md's tables from `docs/instancing.json` (what `tuvcast
//! bench instancing --out docs` writes, [`super::instancing`]): speed, the crossover sweep,
//! the top-level update and memory; and the figure `Accel::Auto` takes from it (a test holds
//! `AUTO_TWO_LEVEL_CROSSOVERS` equal to it).

use anyhow::{Context, Result};
use serde_json::Value;

use super::docs_crossover::str_of;
use super::docs_reference::thousands;

/// Issue 12's bounds for the 10,000 × 82k scene at 1024×768 on lavapipe: GPU buffers and
/// peak RSS.
const ISSUE_GPU_BYTES: f64 = (64u64 << 20) as f64;
const ISSUE_RSS_BYTES: f64 = (1u64 << 30) as f64;

/// A time in milliseconds, to about three significant digits.
fn ms(x: f64) -> String {
    if x < 10.0 {
        format!("{x:.2}")
    } else if x < 100.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.0}")
    }
}

fn num(v: &Value, k: &str) -> Result<f64> {
    v[k].as_f64()
        .with_context(|| format!("{k} is not a number"))
}

/// A [`Spread`](super::candidates::Spread)'s median with its 95 % interval.
fn spread(v: &Value) -> Result<String> {
    Ok(format!(
        "{} [{}, {}]",
        ms(num(v, "median")?),
        ms(num(v, "ci95_lo")?),
        ms(num(v, "ci95_hi")?)
    ))
}

/// A JSON count with thousands separators ([`thousands`]).
fn count(v: &Value) -> String {
    v.as_u64().map_or("?".into(), thousands)
}

/// Bytes in MiB, one decimal.
fn mib(bytes: f64) -> String {
    format!("{:.1}", bytes / (1u64 << 20) as f64)
}

/// The figures' provenance line: image, timing, rounds, adapter.
fn provenance(v: &Value, p: &Value) -> Result<String> {
    let timing = if p["timestamps"].as_bool() == Some(true) {
        "kernel time from GPU timestamps of the whole cast (first pass, continuation, resolves)"
    } else {
        "wall time of the cast's submits (no GPU timestamps on this adapter)"
    };
    Ok(format!(
        "{}×{} primary rays, `mt`; {timing}; medians of {} rounds, flat and two-level \
         interleaved (the order alternating), with the 95 % interval of the median; {}.",
        p["width"],
        p["height"],
        p["two_level"]["kernel_ms"]["samples"],
        str_of(v, "adapter")
    ))
}

/// `ratio` (a paired-ratio spread) as "median [lo, hi]", or "–" where absent.
fn ratio_text(r: &Value) -> Result<String> {
    if r.is_null() {
        return Ok("–".into());
    }
    Ok(format!(
        "{:.2} [{:.2}, {:.2}]",
        num(r, "median")?,
        num(r, "ci95_lo")?,
        num(r, "ci95_hi")?
    ))
}

/// A timed entry's median kernel time, or "–" where absent.
fn kernel_text(t: &Value) -> Result<String> {
    if t.is_null() {
        return Ok("–".into());
    }
    Ok(ms(num(&t["kernel_ms"], "median")?))
}

/// Speed: every scene of `speed`, flat against two levels.
pub fn speed(v: &Value) -> Result<String> {
    let rows = v["speed"].as_array().context("no speed")?;
    let goal = num(v, "goal_ratio")?;
    let mut out = format!(
        "| scene | instances | held triangles | drawn triangles | flat ms | two-level ms | two-level / flat | within {goal}× | flat, one-ray kernel ms | two-level / flat one-ray | flat upload ms | two-level upload ms |\n\
         |---|---:|---:|---:|---:|---:|---:|:-:|---:|---:|---:|---:|\n"
    );
    let mut notes = Vec::new();
    for p in rows {
        let two = &p["two_level"];
        let refused = p["flat"].is_null();
        if refused {
            notes.push(format!(
                "{}: flat refused: \"{}\"",
                str_of(p, "scene"),
                str_of(p, "flat_refused")
            ));
        }
        let within = match p["ratio"]["median"].as_f64() {
            Some(r) if r <= goal => "yes",
            Some(_) => "no",
            None => "–",
        };
        let flat_up = match refused {
            true => "–".into(),
            false => ms(num(&p["flat"], "upload_ms")?),
        };
        out += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {within} | {} | {} | {flat_up} | {} |\n",
            str_of(p, "scene"),
            count(&p["instances"]),
            count(&p["held_triangles"]),
            count(&p["drawn_triangles"]),
            if refused {
                "refused".into()
            } else {
                kernel_text(&p["flat"])?
            },
            kernel_text(two)?,
            ratio_text(&p["ratio"])?,
            kernel_text(&p["flat_plain"])?,
            ratio_text(&p["ratio_to_flat_plain"])?,
            ms(num(two, "upload_ms")?),
        );
    }
    let first = rows.first().context("no speed rows")?;
    out += &format!("\n{}", provenance(v, first)?);
    out += " Both cast with the default BVH kernel (`quad`: a 2×2 quad shares one walk, over one \
            level or two); the one-ray columns time flat with the one-ray kernel too \
            (`BvhKernel::Plain`), in the same rounds. Upload: host build and upload, once.";
    let incomplete: Vec<&str> = (rows.iter())
        .flat_map(|p| [&p["two_level"], &p["flat"], &p["flat_plain"]].map(|t| (p, t)))
        .filter(|(_, t)| t["complete"] == false)
        .map(|(p, _)| str_of(p, "scene"))
        .collect();
    if !incomplete.is_empty() {
        notes.push(format!(
            "{}: a ray was left past the plan's continuation rounds, whose further rounds the \
             time leaves out",
            incomplete.join(", ")
        ));
    }
    for n in notes {
        out += &format!(" {n}.");
    }
    out += "\n";
    Ok(out)
}

/// The crossover sweep: per instance count, per mesh size, flat and two-level and their ratio
/// (bold where two levels are no slower within the noise).
pub fn crossover(v: &Value) -> Result<String> {
    let sw = &v["sweep"];
    let meshes = sw["meshes"].as_array().context("no sweep meshes")?;
    let mut head = String::from("| instances = drawn / held |");
    let mut rule = String::from("|---:|");
    for m in meshes {
        let t = count(&m["mesh_triangles"]);
        head += &format!(" {t}: flat ms | {t}: two-level ms | {t}: two-level / flat |");
        rule += "---:|---:|---:|";
    }
    let mut out = format!("{head}\n{rule}\n");
    let first = meshes.first().context("no mesh")?;
    for (k, r0) in first["rows"].as_array().context("rows")?.iter().enumerate() {
        out += &format!("| {} |", count(&r0["instances"]));
        for m in meshes {
            let r = &m["rows"][k];
            let two = kernel_text(&r["two_level"])?;
            if r["ratio"].is_null() {
                out += &format!(" – | {two} | – |");
                continue;
            }
            let text = ratio_text(&r["ratio"])?;
            let text = if num(&r["ratio"], "ci95_lo")? <= 1.0 {
                format!("**{text}**")
            } else {
                text
            };
            out += &format!(" {} | {two} | {text} |", kernel_text(&r["flat"])?);
        }
        out += "\n";
    }
    let per: Vec<String> = meshes
        .iter()
        .map(|m| {
            let t = count(&m["mesh_triangles"]);
            // The largest count with flat measured: a crossover there rests on one row.
            let last = (m["rows"].as_array().into_iter().flatten())
                .filter(|r| !r["ratio"].is_null())
                .filter_map(|r| r["instances"].as_u64())
                .max();
            match m["crossover"].as_u64() {
                Some(n) if Some(n) == last => format!(
                    "{t}-triangle mesh: only at **{}** instances, the largest count measured \
                     with flat (one row, so a noisy one)",
                    count(&n.into())
                ),
                Some(n) => format!("{t}-triangle mesh: from **{}** instances", count(&n.into())),
                None => format!("{t}-triangle mesh: not at any count measured"),
            }
        })
        .collect();
    let figure = "these are `AUTO_TWO_LEVEL_CROSSOVERS`, which `auto` interpolates in the scene's own triangles per instance".to_string();
    out += &format!(
        "\n{}×{} primary rays on grids of spheres framed by the camera; kernel time as above, \
         {} interleaved rounds; flat measured up to {} drawn triangles (–: not measured). Two \
         levels are no slower than flat (bold: the interval of the paired ratio reaches 1) at \
         every larger count measured: {}; {figure}.\n",
        sw["spec"]["width"],
        sw["spec"]["height"],
        sw["spec"]["rounds"],
        count(&sw["spec"]["max_flat_drawn"]),
        per.join("; "),
    );
    Ok(out)
}

/// The top-level update.
pub fn update(v: &Value) -> Result<String> {
    let u = &v["update"];
    Ok(format!(
        "| instances | `set_instance_transforms` ms | with the writes flushed, ms | frame after it: kernel ms | frame after it: wall ms |\n\
         |---:|---:|---:|---:|---:|\n\
         | {} | {} | {} | {} | {} |\n\n\
         Medians of {} rounds with the 95 % interval, every instance moved each round; the \
         frame is {}×{} primary rays of the moved scene; {}.\n",
        count(&u["instances"]),
        spread(&u["set_ms"])?,
        spread(&u["set_and_flush_ms"])?,
        spread(&u["frame_kernel_ms"])?,
        spread(&u["frame_wall_ms"])?,
        u["rounds"],
        v["speed"][0]["width"],
        v["speed"][0]["height"],
        str_of(v, "adapter"),
    ))
}

/// Memory: the two-level scene's GPU bytes by part, the flattened form's, the render's RSS.
pub fn memory(v: &Value) -> Result<String> {
    let m = &v["memory"];
    let t = &m["two_level"];
    let mut out = String::from("| what | bytes | MiB |\n|---|---:|---:|\n");
    let mut line = |what: &str, b: &Value| -> Result<()> {
        let n = b
            .as_f64()
            .with_context(|| format!("{what} is not a number"))?;
        out += &format!("| {what} | {} | {} |\n", count(b), mib(n));
        Ok(())
    };
    line("two levels: unique triangles (and id map)", &t["triangles"])?;
    line("two levels: unique vertices", &t["vertices"])?;
    line("two levels: BVH nodes (top and every mesh)", &t["nodes"])?;
    line("two levels: instances", &t["instances"])?;
    line("**two levels: total**", &m["two_level_total"])?;
    line(
        "the pass's per-view buffers (hits, parameters, continuation state)",
        &m["pass_scratch_bytes"],
    )?;
    line(
        "flattened form (computed, lower bound)",
        &m["flat"]["bytes"],
    )?;
    line("`tuvcast render` peak RSS", &m["render"]["peak_rss_bytes"])?;
    out += &format!(
        "\n{} ({} instances of one {}-triangle mesh: {} drawn triangles, {} drawn vertices). The \
         flattened form is {:.0}× the two levels: each instance's share of a flat BVH over \
         its mesh ({:.2} nodes per triangle) and its world-space vertices. The render (`{}`, \
         accel `{}`) ran in a process of its own; its peak RSS is its `VmHWM`.\n",
        str_of(m, "scene"),
        count(&m["instances"]),
        count(&m["held_triangles"]),
        count(&m["flat"]["drawn_triangles"]),
        count(&m["flat"]["drawn_vertices"]),
        num(m, "flat_over_two_level")?,
        num(&m["flat"], "nodes_per_triangle")?,
        m["render"]["command"]
            .as_str()
            .unwrap_or("?")
            .split(' ')
            .map(|a| if a.contains('/') { "…" } else { a })
            .collect::<Vec<_>>()
            .join(" "),
        m["render"]["accel"].as_str().unwrap_or("?"),
    );
    let gpu = num(m, "two_level_total")? + num(m, "pass_scratch_bytes")?;
    let rss = num(&m["render"], "peak_rss_bytes")?;
    let within = |x: f64, bound: f64| if x <= bound { "within" } else { "**over**" };
    out += &format!(
        "\nThe issue's bounds: the scene and the pass's buffers, {} MiB, are {} its 64 MiB of \
         GPU buffers; the render's peak RSS, {} MiB, is {} its 1 GiB.\n",
        mib(gpu),
        within(gpu, ISSUE_GPU_BYTES),
        mib(rss),
        within(rss, ISSUE_RSS_BYTES),
    );
    Ok(out)
}

/// Each mesh size's crossover the sweep measured: (triangles per instance, drawn/held ratio),
/// infinite where no count measured got there.
#[cfg(test)]
fn crossovers(v: &Value) -> Vec<(f64, f64)> {
    (v["sweep"]["meshes"].as_array().into_iter().flatten())
        .map(|m| {
            let x = m["mesh_triangles"].as_f64().unwrap_or(f64::NAN);
            (x, m["crossover"].as_f64().unwrap_or(f64::INFINITY))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `Accel::Auto`'s crossovers are the committed measurement's, not a typed guess.
    #[test]
    fn auto_two_level_crossovers_are_the_committed_ones() {
        let v: Value = serde_json::from_str(include_str!("../../../docs/instancing.json")).unwrap();
        assert_eq!(
            crossovers(&v),
            tuvcast::accel::policy::AUTO_TWO_LEVEL_CROSSOVERS,
            "docs/instancing.json's sweep measured other crossovers"
        );
    }
}
