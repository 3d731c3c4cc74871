//! Generated regions in Markdown: the text between `<!-- begin generated: NAME -->` and
//! `<!-- end generated: NAME -->`, with the line right under the end marker naming the command
//! that writes it. Pure text functions, so that `tuvcast bench tables` and the test that
//! checks the committed docs share one reading of a file.

use anyhow::{bail, Result};

fn begin(name: &str) -> String {
    format!("<!-- begin generated: {name} -->")
}

fn end(name: &str) -> String {
    format!("<!-- end generated: {name} -->")
}

/// The line written under a region's end marker.
pub fn written_by(command: &str) -> String {
    format!("Written by `{command}`")
}

/// Byte ranges of region `name` in `md`: (start of its body, end of its body). Errors when
/// the markers are missing, repeated or out of order.
fn body(md: &str, name: &str) -> Result<(usize, usize)> {
    let (b, e) = (begin(name), end(name));
    let (Some(i), Some(j)) = (md.find(&b), md.find(&e)) else {
        bail!("no region {name:?} (markers {b} … {e})");
    };
    if md.matches(&b).count() != 1 || md.matches(&e).count() != 1 || j < i {
        bail!("region {name:?}: its markers are repeated or out of order");
    }
    Ok((i + b.len() + 1, j))
}

/// The body of region `name` (the lines between its markers) and the line under its end.
pub fn read<'a>(md: &'a str, name: &str) -> Result<(&'a str, &'a str)> {
    let (s, e) = body(md, name)?;
    let after = md[e + end(name).len()..].trim_start_matches('\n');
    Ok((&md[s.min(e)..e], after.lines().next().unwrap_or("")))
}

/// `md` with region `name`'s body replaced by `text` and the line under its end marker by
/// `under` (which starts with [`written_by`]).
pub fn replace(md: &str, name: &str, text: &str, under: &str) -> Result<String> {
    let (s, e) = body(md, name)?;
    let rest = &md[e + end(name).len()..];
    let rest = rest.strip_prefix('\n').unwrap_or(rest);
    // The old "Written by" line goes; a following blank line or text stays.
    let rest = match rest.split_once('\n') {
        Some((first, tail)) if first.starts_with("Written by `") => tail,
        None if rest.starts_with("Written by `") => "",
        _ => rest,
    };
    let mut text = text.to_string();
    if !text.ends_with('\n') {
        text.push('\n');
    }
    Ok(format!(
        "{}{}{}\n{}\n{}",
        &md[..s],
        text,
        end(name),
        under,
        rest
    ))
}

/// The names of every region in `md`, in order.
pub fn names(md: &str) -> Vec<String> {
    md.lines()
        .filter_map(|l| l.trim().strip_prefix("<!-- begin generated: "))
        .filter_map(|l| l.strip_suffix(" -->"))
        .map(str::to_string)
        .collect()
}

/// Whether `line` is a Markdown table's delimiter row (`|---|:--:|`, `| --- |`).
fn is_table_rule(line: &str) -> bool {
    let t = line.trim();
    t.starts_with('|') && t.contains("---") && t.chars().all(|c| matches!(c, '|' | '-' | ':' | ' '))
}

/// The 1-based line numbers of table delimiter rows in `md` outside every generated region
/// (and outside fenced code blocks, where a table is only an example).
pub fn typed_tables(md: &str) -> Vec<usize> {
    let (mut inside, mut fenced) = (0usize, false);
    let mut out = Vec::new();
    for (i, line) in md.lines().enumerate() {
        let t = line.trim();
        if t.starts_with("```") {
            fenced = !fenced;
        } else if t.starts_with("<!-- begin generated: ") {
            inside += 1;
        } else if t.starts_with("<!-- end generated: ") {
            inside = inside.saturating_sub(1);
        } else if inside == 0 && !fenced && is_table_rule(line) {
            out.push(i + 1);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "# t\n\n<!-- begin generated: x -->\n| a |\n|---|\n| 1 |\n<!-- end generated: x -->\nWritten by `old`.\n\nafter\n";

    #[test]
    fn replace_keeps_the_text_around_and_names_the_command() {
        let md = replace(
            DOC,
            "x",
            "| a |\n|---|\n| 2 |",
            &written_by("tuvcast bench tables"),
        )
        .unwrap();
        assert_eq!(
            md,
            "# t\n\n<!-- begin generated: x -->\n| a |\n|---|\n| 2 |\n<!-- end generated: x -->\nWritten by `tuvcast bench tables`\n\nafter\n"
        );
        let (body, under) = read(&md, "x").unwrap();
        assert_eq!(body, "| a |\n|---|\n| 2 |\n");
        assert_eq!(under, "Written by `tuvcast bench tables`");
        // Idempotent.
        assert_eq!(
            replace(
                &md,
                "x",
                "| a |\n|---|\n| 2 |\n",
                &written_by("tuvcast bench tables")
            )
            .unwrap(),
            md
        );
        assert!(replace(DOC, "y", "", "c").is_err());
        assert_eq!(names(DOC), ["x"]);
    }

    #[test]
    fn a_table_outside_a_region_is_found() {
        assert!(typed_tables(DOC).is_empty());
        let md = format!("{DOC}| b | c |\n| --- | :--: |\n```\n|---|\n```\n");
        assert_eq!(typed_tables(&md), [12]);
        assert!(!is_table_rule("| a | b |"));
        assert!(is_table_rule("|---:|---|"));
    }
}
