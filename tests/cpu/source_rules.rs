//! Rules of the source tree that no compiler checks: no import cycle between the library's
//! modules (data flows one way: glTF → Scene → acceleration → GpuScene → pass → readback →
//! outputs), and no `.rs` file under `src/` past 700 lines (one idea per file).
//!
//! The import graph is read from the text: every `crate::a::b` path in a file (comments left
//! out) is an edge from the file's module to `a` (level 1) or `a::b` (level 2). A module's
//! references to its own parent or children do not count: a parent re-exporting its children
//! is not a cycle.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// The module path of a file under src/ (`gpu/scene/mod.rs` → `["gpu", "scene"]`).
fn module_of(file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src()).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib")) {
        parts.pop();
    }
    parts
}

/// `crate::a::b` paths in `text`, comments removed: (a, b) with b empty where the path goes
/// on with a type or a brace.
fn crate_paths(text: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(at) = rest.find("crate::") {
            rest = &rest[at + "crate::".len()..];
            let seg = |s: &str| -> String {
                s.chars()
                    .take_while(|c| c.is_ascii_lowercase() || *c == '_' || c.is_ascii_digit())
                    .collect()
            };
            let a = seg(rest);
            let after = &rest[a.len()..];
            let b = after.strip_prefix("::").map(seg).unwrap_or_default();
            if !a.is_empty() {
                out.push((a, b));
            }
        }
    }
    out
}

/// Module → modules it imports, at `level` path components (the CLI binary left out).
fn import_graph(level: usize) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in files {
        let m = module_of(&f);
        if m.first().is_some_and(|s| s == "cli" || s == "main") {
            continue;
        }
        let from = m.iter().take(level).cloned().collect::<Vec<_>>().join("::");
        let text = std::fs::read_to_string(&f).unwrap();
        for (a, b) in crate_paths(&text) {
            let to = if level == 1 || b.is_empty() {
                a
            } else {
                format!("{a}::{b}")
            };
            let related = to == from
                || from.is_empty()
                || to.starts_with(&format!("{from}::"))
                || from.starts_with(&format!("{to}::"));
            if !related {
                graph.entry(from.clone()).or_default().insert(to);
            }
        }
    }
    graph
}

/// Strongly connected components with more than one module: the import cycles.
fn cycles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    let reach = |from: &str| -> BTreeSet<String> {
        let mut seen = BTreeSet::new();
        let mut todo = vec![from.to_string()];
        while let Some(v) = todo.pop() {
            for w in graph.get(&v).into_iter().flatten() {
                if seen.insert(w.clone()) {
                    todo.push(w.clone());
                }
            }
        }
        seen
    };
    let mut out: Vec<Vec<String>> = Vec::new();
    for v in graph.keys() {
        let r = reach(v);
        if !r.contains(v) {
            continue;
        }
        let mut comp: Vec<String> = r
            .into_iter()
            .filter(|w| reach(w).contains(v.as_str()))
            .collect();
        comp.sort();
        if !out.contains(&comp) {
            out.push(comp);
        }
    }
    out
}

#[test]
fn crate_paths_are_read_from_code_not_comments() {
    let text = "use crate::gpu::kit::read_buffer; // crate::lab::x\nlet a = crate::Error::Io;";
    assert_eq!(
        crate_paths(text),
        vec![("gpu".to_string(), "kit".to_string())]
    );
}

#[test]
fn the_cycle_finder_finds_a_cycle() {
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    g.entry("a".into()).or_default().insert("b".into());
    g.entry("b".into()).or_default().insert("a".into());
    g.entry("c".into()).or_default().insert("a".into());
    assert_eq!(cycles(&g), vec![vec!["a".to_string(), "b".to_string()]]);
}

#[test]
fn no_import_cycles_between_library_modules() {
    for level in [1, 2] {
        let graph = import_graph(level);
        assert!(graph.len() > 5, "the graph was not read: {graph:?}");
        let found = cycles(&graph);
        assert!(
            found.is_empty(),
            "import cycles between modules (level {level}): {found:?}"
        );
    }
}

#[test]
fn no_source_file_over_700_lines() {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    let long: Vec<(String, usize)> = files
        .iter()
        .map(|f| {
            let n = std::fs::read_to_string(f).unwrap().lines().count();
            (f.display().to_string(), n)
        })
        .filter(|(_, n)| *n > 700)
        .collect();
    assert!(long.is_empty(), "split these along their seams: {long:?}");
}
