//! Golden-image harness: compare a rendered [`Frame`] with references kept in the repository.
//!
//! References live in `tests/golden/<name>/` as `t.npy`, `uv.npy` and `ids.npy` (small files;
//! the formats of [`tuvcast::io`]). [`check_golden`] compares a frame with them under
//! [`Tolerances`] (the rules of [`tuvcast::diff`]; the silhouette is taken from the ids).
//!
//! * `TUVCAST_BLESS=1`: write the frame as the new reference instead of comparing (review the
//!   change, then commit `tests/golden/<name>/`).
//! * `TUVCAST_GOLDEN_DIR=DIR`: take the references from `DIR/<name>/` instead of
//!   `tests/golden/`.
//! * `TUVCAST_GOLDEN_FAILURES=DIR`: where failure artefacts go, instead of
//!   `target/golden-failures/` (the cargo target folder, next to `target/tmp`).
//!
//! On a mismatch the harness writes `<failures>/<name>-actual/` (every standard output file of
//! the frame: `t.npy`, `uv.npy`, `ids.npy`, ..., and the `depth.png`, `bary.png`, `ids.png`
//! previews) and `<failures>/<name>-difference/` (`diff.json` and the heat maps
//! `t_npy-heat.png`, `uv_npy-heat.png`, `ids_npy-heat.png`), then panics with the summary and
//! both paths. A missing reference panics with the command that blesses it. When a check
//! passes, stale artefacts of that name are removed.
//!
//! [`Golden`] does the same with explicit folders and bless flag (no environment), for tests of
//! the harness itself.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use tuvcast::diff::{self, Tolerances};
use tuvcast::io;
use tuvcast::Frame;

/// The reference files kept per golden image.
pub const GOLDEN_FILES: [&str; 3] = [io::T_NPY, io::UV_NPY, io::IDS_NPY];

/// Where references are read and failures written, and whether to bless.
#[derive(Clone, Debug)]
pub struct Golden {
    /// References are `root/<name>/{t,uv,ids}.npy`.
    pub root: PathBuf,
    /// Failure artefacts go to `failures/<name>-actual/` and `failures/<name>-difference/`.
    pub failures: PathBuf,
    /// Write the frame as the reference instead of comparing.
    pub bless: bool,
}

fn env_path(var: &str) -> Option<PathBuf> {
    std::env::var_os(var)
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
}

/// Whether `TUVCAST_BLESS` asks for blessing (set, and not empty, `0` or `false`).
pub fn bless_requested() -> bool {
    match std::env::var("TUVCAST_BLESS") {
        Ok(v) => !matches!(v.trim(), "" | "0" | "false" | "no"),
        Err(_) => false,
    }
}

/// The default reference root: `<crate>/tests/golden`.
pub fn default_golden_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// The default failure folder: `<cargo target dir>/golden-failures`.
pub fn default_failures_dir() -> PathBuf {
    let tmp = Path::new(env!("CARGO_TARGET_TMPDIR"));
    tmp.parent().unwrap_or(tmp).join("golden-failures")
}

impl Golden {
    /// Settings from the environment (see the module docs).
    pub fn from_env() -> Golden {
        Golden {
            root: env_path("TUVCAST_GOLDEN_DIR").unwrap_or_else(default_golden_root),
            failures: env_path("TUVCAST_GOLDEN_FAILURES").unwrap_or_else(default_failures_dir),
            bless: bless_requested(),
        }
    }

    /// The reference folder of `name`.
    pub fn reference_dir(&self, name: &str) -> PathBuf {
        self.root.join(name)
    }

    /// The failure artefact folders of `name`: (`<name>-actual`, `<name>-difference`).
    pub fn failure_dirs(&self, name: &str) -> (PathBuf, PathBuf) {
        (
            self.failures.join(format!("{name}-actual")),
            self.failures.join(format!("{name}-difference")),
        )
    }

    /// Compares `frame` with the reference `name` (or blesses it); panics on a mismatch.
    pub fn check(&self, name: &str, frame: &Frame, tol: &Tolerances) {
        assert!(
            !name.is_empty()
                && name != "."
                && name != ".."
                && name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.')),
            "golden name {name:?} must be non-empty and use only letters, digits, '-', '_', '.'"
        );
        let reference = self.reference_dir(name);
        let (actual_dir, diff_dir) = self.failure_dirs(name);

        if self.bless {
            io::write_frame_files(&reference, frame, &GOLDEN_FILES, &serde_json::json!({}))
                .unwrap_or_else(|e| {
                    panic!("golden {name}: cannot bless {}: {e}", reference.display())
                });
            remove_stale(&actual_dir, &diff_dir);
            eprintln!("golden {name}: blessed {}", reference.display());
            return;
        }

        let missing: Vec<&str> = GOLDEN_FILES
            .iter()
            .copied()
            .filter(|f| !reference.join(f).is_file())
            .collect();
        if !missing.is_empty() {
            panic!(
                "golden {name}: no reference in {} (missing {}).\n\
                 Create it by running the test with TUVCAST_BLESS=1, e.g.\n    \
                 TUVCAST_BLESS=1 cargo test <test name>\n\
                 then review and commit {}.",
                reference.display(),
                missing.join(", "),
                reference.display()
            );
        }

        let scratch = tempfile::tempdir().expect("golden: create a temporary folder");
        io::write_frame_files(scratch.path(), frame, &GOLDEN_FILES, &serde_json::json!({}))
            .unwrap_or_else(|e| panic!("golden {name}: cannot write the frame: {e}"));
        let outcome = diff::diff_paths(&reference, scratch.path(), tol);
        if let Ok(report) = &outcome {
            if report.is_match() {
                remove_stale(&actual_dir, &diff_dir);
                return;
            }
        }

        // A mismatch (or an incomparable frame, e.g. another size): keep the evidence.
        let meta = serde_json::json!({
            "golden": name,
            "reference": reference,
            "width": frame.width,
            "height": frame.height,
        });
        remove_stale(&actual_dir, &diff_dir);
        let wrote_actual = io::write_frame(&actual_dir, frame, &meta);
        let (what, wrote_diff) = match &outcome {
            Ok(report) => (
                report.summary(),
                diff::write_report(report, &diff_dir).map(|_| ()),
            ),
            Err(e) => (format!("cannot compare: {e}\n"), Ok(())),
        };
        let mut msg = format!(
            "golden {name}: the frame does not match {}\n{what}",
            reference.display()
        );
        match wrote_actual {
            Ok(_) => msg += &format!("actual:     {}\n", actual_dir.display()),
            Err(e) => msg += &format!("(could not write the actual frame: {e})\n"),
        }
        match (&outcome, wrote_diff) {
            (Ok(_), Ok(())) => msg += &format!("difference: {}\n", diff_dir.display()),
            (Ok(_), Err(e)) => msg += &format!("(could not write the difference: {e})\n"),
            (Err(_), _) => {}
        }
        msg += "If the change is intended, re-bless with TUVCAST_BLESS=1 and commit the new reference.";
        panic!("{msg}");
    }
}

fn remove_stale(actual_dir: &Path, diff_dir: &Path) {
    for d in [actual_dir, diff_dir] {
        if d.is_dir() {
            let _ = std::fs::remove_dir_all(d);
        }
    }
}

/// The golden name for a device whose FMA probe chose the mirror rounding `rounding`
/// ([`tuvcast::lab::mirror::DeviceArith`]): `name` where it rounds as the WGSL is written
/// (`plain`: Mesa 25 and 22.3 lavapipe), `name.<rounding>` otherwise (`native-fma`: Mesa 26,
/// whose `cross` keeps one product unrounded). For a scene whose near-edge u, v move by more
/// than the tolerance between the two roundings: same input, same rounding, the same bits; a
/// wider tolerance would hide real changes on both.
pub fn per_rounding(name: &str, rounding: tuvcast::lab::mirror::DeviceArith) -> String {
    match rounding {
        tuvcast::lab::mirror::DeviceArith::Plain => name.to_string(),
        other => format!("{name}.{}", other.name()),
    }
}

/// Compares `frame` with `tests/golden/<name>/` (or `$TUVCAST_GOLDEN_DIR/<name>/`); with
/// `TUVCAST_BLESS=1` rewrites the reference instead. Panics on a mismatch, naming the
/// `<name>-actual` and `<name>-difference` folders written under `target/golden-failures/`.
pub fn check_golden(name: &str, frame: &Frame, tol: &Tolerances) {
    Golden::from_env().check(name, frame, tol);
}
