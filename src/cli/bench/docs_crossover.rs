//! The renderer of docs/accel.md's crossover table from `docs/crossover.json` (what `tuvcast
//! bench crossover --out docs` writes, [`super::crossover`]), and the threshold it measured,
//! which `Accel::Auto` uses (a test holds the two equal).

use anyhow::{Context, Result};
use serde_json::Value;

pub fn families(v: &Value) -> Result<&Vec<Value>> {
    v["families"].as_array().context("no families")
}

/// The table of `crossover.json`: one line per size, list and BVH per family.
pub fn markdown(v: &Value) -> Result<String> {
    let fams = families(v)?;
    let mut head = String::from("| triangles |");
    let mut rule = String::from("|---:|");
    for f in fams {
        let name = str_of(f, "scene");
        head += &format!(" {name}: list ms | {name}: BVH ms | {name}: BVH / list |");
        rule += "---:|---:|---:|";
    }
    let mut out = format!("{head}\n{rule}\n");
    let first = fams.first().context("no family")?;
    for (k, r0) in first["rows"].as_array().context("rows")?.iter().enumerate() {
        out += &format!("| {} |", r0["triangles"]);
        for f in fams {
            let r = &f["rows"][k];
            let (n, b) = (num(r, "none_kernel_ms")?, num(r, "bvh_kernel_ms")?);
            let ratio = if b < n {
                format!("**{:.2}**", b / n)
            } else {
                format!("{:.2}", b / n)
            };
            out += &format!(" {n:.2} | {b:.2} | {ratio} |");
        }
        out += "\n";
    }
    let from: Vec<String> = fams
        .iter()
        .map(|f| match f["crossover"].as_u64() {
            Some(n) => format!(
                "{}: the BVH is faster at every size from **{n}** triangles",
                str_of(f, "scene")
            ),
            None => format!(
                "{}: the BVH is not faster at {}",
                str_of(f, "scene"),
                f["rows"].as_array().and_then(|r| r.last()).map_or(
                    "the largest size".into(),
                    |r| format!("{} triangles", r["triangles"])
                )
            ),
        })
        .collect();
    out += &format!(
        "\n{}×{} primary rays, `{}`, BVH kernel `{}`, {} of {} per size and acceleration, list \
         and BVH interleaved (bold: the BVH is faster); {} ({}).\n",
        v["width"],
        v["height"],
        str_of(v, "method"),
        str_of(v, "bvh_kernel"),
        str_of(v, "timing"),
        v["repeat"],
        from.join("; "),
        str_of(v, "adapter"),
    );
    Ok(out)
}

/// The threshold the first family measured (what `auto` uses), if the BVH won there.
pub fn threshold(v: &Value) -> Option<u64> {
    families(v).ok()?.first()?["crossover"].as_u64()
}

fn num(r: &Value, k: &str) -> Result<f64> {
    r[k].as_f64()
        .with_context(|| format!("{k} is not a number"))
}

pub fn str_of<'a>(v: &'a Value, k: &str) -> &'a str {
    v[k].as_str().unwrap_or("?")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `Accel::Auto`'s threshold is the committed measurement's, not a typed guess.
    #[test]
    fn auto_threshold_is_the_committed_crossover() {
        let v: Value = serde_json::from_str(include_str!("../../../docs/crossover.json")).unwrap();
        assert_eq!(
            threshold(&v),
            Some(tuvcast::accel::AUTO_BVH_MIN_TRIANGLES as u64),
            "docs/crossover.json's first family measured another crossover"
        );
    }
}
