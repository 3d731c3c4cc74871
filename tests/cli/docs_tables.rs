//! Every table in README.md and docs/*.md is written by a command: `tuvcast bench tables
//! --check` renders each generated region from its committed JSON (or the code's metadata) and
//! fails if the committed Markdown differs, or if a table sits outside a region. No adapter
//! needed: the renderers read JSON only.

use std::path::{Path, PathBuf};
use std::process::Output;

fn check(root: &Path) -> Output {
    crate::common::cli::tuvcast()
        .args(["bench", "tables", "--check", "--root"])
        .arg(root)
        .output()
        .expect("run tuvcast")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn committed_tables_are_what_their_json_renders_to() {
    let o = check(Path::new(env!("CARGO_MANIFEST_DIR")));
    assert!(o.status.success(), "{}", text(&o));
}

/// Copies what the renderers read (README.md, docs/*.md and *.json, benches/results/*.json).
fn copy_docs(to: &Path) {
    let from = Path::new(env!("CARGO_MANIFEST_DIR"));
    let _ = std::fs::remove_dir_all(to);
    for (dir, exts) in [
        ("", &["md"][..]),
        ("docs", &["md", "json"][..]),
        ("benches/results", &["json"][..]),
    ] {
        std::fs::create_dir_all(to.join(dir)).unwrap();
        for e in std::fs::read_dir(from.join(dir)).unwrap() {
            let p = e.unwrap().path();
            let keep = p.is_file()
                && p.extension().is_some_and(|x| exts.iter().any(|e| x == *e))
                && (!dir.is_empty() || p.file_name().is_some_and(|n| n == "README.md"));
            if keep {
                std::fs::copy(&p, to.join(dir).join(p.file_name().unwrap())).unwrap();
            }
        }
    }
}

#[test]
fn a_typed_table_or_an_edited_figure_fails_the_check() {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("docs_tables_check");
    copy_docs(&root);
    let o = check(&root);
    assert!(o.status.success(), "the copy should pass: {}", text(&o));

    // A table typed by hand, outside any region.
    let rays = root.join("docs/rays.md");
    let mut md = std::fs::read_to_string(&rays).unwrap();
    md += "\n| typed | table |\n|---|---|\n| 1 | 2 |\n";
    std::fs::write(&rays, md).unwrap();
    // A figure edited inside a region: the kernel table's first G tests/s.
    let readme = root.join("README.md");
    let md = std::fs::read_to_string(&readme).unwrap();
    let at = md.find(" G tests/s").expect("the README's kernel table");
    let edited = format!("{}9{}", &md[..at - 1], &md[at..]);
    std::fs::write(&readme, edited).unwrap();

    let o = check(&root);
    let out = text(&o);
    assert!(!o.status.success(), "{out}");
    assert!(
        out.contains("docs/rays.md:") && out.contains("outside a generated region"),
        "{out}"
    );
    assert!(out.contains("region readme_kernel_speed differs"), "{out}");
}
