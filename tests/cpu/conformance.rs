//! The loader against two public conformance suites copied into `tests/conformance/` (sources,
//! commits and licences in its README): the Khronos glTF-Validator test files, each with the
//! validator's verdict beside it, and the glTF Asset Generator's `Positive/` and `Negative/`
//! sets, each with its `ValidatorResults/`.
//!
//! A file is *valid* where the validator's report has no errors. Then:
//! - every valid file loads, and its default scene draws as many triangles as the independent
//!   counter (tests/common/gltf_count.rs) says, except the files that [`MUST_REFUSE`] names (the
//!   spec or the suite says a 2.0 loader must refuse them);
//! - every invalid file loads or is refused with an error that names the file; none panics;
//! - every `Negative/` file is refused.
//!
//! `cargo test --test cpu conformance -- --nocapture` prints the table of outcomes.

use crate::common;

use std::fmt;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use common::errors;
use common::gltf_count;
use tuvcast::{load, LoadOptions};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/conformance")
}

/// Valid files (no validator errors) that a glTF 2.0 loader must still refuse, and why.
const MUST_REFUSE: &[(&str, &str)] = &[
    (
        "validator/test/base/data/asset/min_version_valid.gltf",
        "asset.minVersion is 2.1: the spec asks a client to check that it supports minVersion",
    ),
    (
        "validator/test/base/data/root/named_objects.gltf",
        "the drawn primitive's buffer has no uri in a .gltf file: its bytes are not there to read",
    ),
    (
        "validator/test/base/data/root/unused_objects.gltf",
        "the drawn primitive's buffer has no uri in a .gltf file: its bytes are not there to read",
    ),
    (
        "asset-generator/Positive/Compatibility/Compatibility_04.gltf",
        "asset.minVersion is 2.1: the suite says a 2.0 client must not load it",
    ),
    (
        "asset-generator/Positive/Compatibility/Compatibility_05.gltf",
        "requires an extension no client knows: the spec says to refuse it",
    ),
];

/// Which suite a file comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Set {
    Validator,
    Positive,
    Negative,
}

/// What happened to one file.
#[derive(Debug)]
enum Outcome {
    /// Loaded; the loader's count and the counter's (or the counter's error).
    Loaded {
        loaded: usize,
        counted: Result<usize, String>,
    },
    Refused(tuvcast::Error),
    Panicked(String),
}

struct Case {
    /// Relative to [`root`].
    name: String,
    set: Set,
    valid: bool,
    outcome: Outcome,
}

/// The validator's verdict on a file: the number of errors in its report.
fn report_errors(report: &Path) -> Option<u64> {
    let text = std::fs::read_to_string(report).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v.pointer("/issues/numErrors")?.as_u64()
}

/// Every model file under `dir`, sorted, recursively.
fn models(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            models(&p, out);
        } else if matches!(p.extension().and_then(|e| e.to_str()), Some("gltf" | "glb")) {
            out.push(p);
        }
    }
}

/// The validator report of a model: beside it in the validator suite, in `ValidatorResults/`
/// in the Asset Generator's.
fn report_of(model: &Path, set: Set) -> PathBuf {
    let file = model.file_name().unwrap().to_str().unwrap();
    match set {
        Set::Validator => model.with_file_name(format!("{file}.report.json")),
        _ => model
            .parent()
            .unwrap()
            .join("ValidatorResults")
            .join(format!("{}.json", file.rsplit_once('.').unwrap().0)),
    }
}

fn run(path: &Path) -> Outcome {
    let res = catch_unwind(AssertUnwindSafe(|| load(path, &LoadOptions::default())));
    match res {
        Ok(Ok(scene)) => Outcome::Loaded {
            loaded: scene.triangle_count(),
            counted: gltf_count::count_file(path).map(|c| c.triangles),
        },
        Ok(Err(e)) => Outcome::Refused(e),
        Err(p) => Outcome::Panicked(
            p.downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default(),
        ),
    }
}

fn survey() -> Vec<Case> {
    let root = root();
    let mut cases = Vec::new();
    for (dir, set) in [
        ("validator/test", Set::Validator),
        ("asset-generator/Positive", Set::Positive),
        ("asset-generator/Negative", Set::Negative),
    ] {
        let mut files = Vec::new();
        models(&root.join(dir), &mut files);
        for path in files {
            let report = report_of(&path, set);
            let errors = report_errors(&report)
                .unwrap_or_else(|| panic!("{}: no validator report", report.display()));
            let name = path.strip_prefix(&root).unwrap().display().to_string();
            cases.push(Case {
                name,
                set,
                valid: errors == 0,
                outcome: run(&path),
            });
        }
    }
    cases
}

/// The counts docs/gltf.md shows: the test checks them against the committed
/// `docs/gltf_conformance.json` (from which `tuvcast bench tables` renders the table), and
/// `TUVCAST_BLESS=1` writes them there instead.
#[derive(Default, serde::Serialize, serde::Deserialize, PartialEq, Debug)]
struct Table {
    valid: usize,
    valid_loaded: usize,
    valid_mismatch: usize,
    valid_refused: usize,
    invalid: usize,
    invalid_loaded: usize,
    invalid_refused: usize,
    invalid_mismatch: usize,
    negative: usize,
    negative_refused: usize,
    panics: usize,
}

impl Table {
    fn of(cases: &[Case]) -> Table {
        let mut t = Table::default();
        for c in cases {
            let loaded = matches!(c.outcome, Outcome::Loaded { .. });
            let mismatch = matches!(&c.outcome, Outcome::Loaded { loaded, counted }
                if counted.as_ref() != Ok(loaded));
            t.panics += matches!(c.outcome, Outcome::Panicked(_)) as usize;
            if c.set == Set::Negative {
                t.negative += 1;
                t.negative_refused += matches!(c.outcome, Outcome::Refused(_)) as usize;
            } else if c.valid {
                t.valid += 1;
                t.valid_loaded += loaded as usize;
                t.valid_mismatch += mismatch as usize;
                t.valid_refused += matches!(c.outcome, Outcome::Refused(_)) as usize;
            } else {
                t.invalid += 1;
                t.invalid_loaded += loaded as usize;
                t.invalid_refused += matches!(c.outcome, Outcome::Refused(_)) as usize;
                t.invalid_mismatch += mismatch as usize;
            }
        }
        t
    }
}

impl fmt::Display for Table {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        writeln!(f, "| files | count | loaded | count mismatches | refused |")?;
        writeln!(f, "|---|---:|---:|---:|---:|")?;
        writeln!(
            f,
            "| valid (validator + Positive) | {} | {} | {} | {} |",
            self.valid, self.valid_loaded, self.valid_mismatch, self.valid_refused
        )?;
        writeln!(
            f,
            "| invalid (validator + Positive) | {} | {} | {} | {} |",
            self.invalid, self.invalid_loaded, self.invalid_mismatch, self.invalid_refused
        )?;
        writeln!(
            f,
            "| Negative/ | {} | {} | | {} |",
            self.negative,
            self.negative - self.negative_refused,
            self.negative_refused
        )?;
        write!(f, "panics: {}", self.panics)
    }
}

/// The committed counts, or with `TUVCAST_BLESS=1` the new ones written there.
fn check_committed(t: &Table) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/gltf_conformance.json");
    if common::golden::bless_requested() {
        let text = serde_json::to_string_pretty(t).unwrap() + "\n";
        std::fs::write(&path, text).unwrap();
        eprintln!("blessed {}: now run `tuvcast bench tables`", path.display());
        return;
    }
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let committed: Table = serde_json::from_str(&text).unwrap();
    assert_eq!(
        &committed,
        t,
        "{} is out of date: re-run with TUVCAST_BLESS=1, then `tuvcast bench tables`",
        path.display()
    );
}

#[test]
fn conformance_suites() {
    let cases = survey();
    let table = Table::of(&cases);
    println!("{table}");
    check_committed(&table);
    let mut failures = Vec::new();
    for c in &cases {
        let must_refuse = MUST_REFUSE.iter().find(|(n, _)| *n == c.name);
        let path = root().join(&c.name);
        match &c.outcome {
            Outcome::Panicked(msg) => failures.push(format!("{}: panicked: {msg}", c.name)),
            Outcome::Refused(e) => {
                println!(
                    "refused {}{}: {e}",
                    c.name,
                    if c.valid { " (valid)" } else { "" }
                );
                if !e.to_string().contains(&path.display().to_string()) {
                    failures.push(format!("{}: the error does not name the file: {e}", c.name));
                }
                if c.valid && c.set != Set::Negative && must_refuse.is_none() {
                    failures.push(format!(
                        "{}: valid, but refused ({}): {e}",
                        c.name,
                        errors::kind(e)
                    ));
                }
            }
            Outcome::Loaded { loaded, counted } => {
                if c.set == Set::Negative {
                    failures.push(format!("{}: a Negative/ file loaded", c.name));
                } else if let Some((_, why)) = must_refuse {
                    failures.push(format!("{}: loaded, but must be refused: {why}", c.name));
                } else if counted.as_ref() != Ok(loaded) {
                    failures.push(format!(
                        "{}: loaded {loaded} triangles, the counter says {counted:?}",
                        c.name
                    ));
                }
            }
        }
    }
    for (name, _) in MUST_REFUSE {
        assert!(
            cases.iter().any(|c| c.name == *name),
            "{name}: listed in MUST_REFUSE but not found"
        );
    }
    assert!(
        failures.is_empty(),
        "{} failure(s):\n{}",
        failures.len(),
        failures.join("\n")
    );
}
