//! Self-test of the golden-image harness (tests/common/golden.rs), on a synthetic frame and
//! temporary folders: it never writes into tests/golden.

use crate::common;

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use common::golden::{check_golden, Golden, GOLDEN_FILES};
use tuvcast::diff::Tolerances;
use tuvcast::Frame;

fn frame() -> Frame {
    let mut f = Frame::empty(6, 4);
    for i in 0..f.pixel_count() {
        if i % 5 == 0 {
            continue;
        }
        f.t[i] = 3.0 + i as f32 * 0.125;
        f.z[i] = 2.5 + i as f32 * 0.125;
        f.uv[i] = [0.125, 0.25 + i as f32 * 0.01];
        f.ids[i] = i as u32 / 2;
    }
    f
}

fn golden(root: &Path, bless: bool) -> Golden {
    Golden {
        root: root.join("golden"),
        failures: root.join("failures"),
        bless,
    }
}

fn panic_message(f: impl FnOnce()) -> String {
    let err = catch_unwind(AssertUnwindSafe(f)).expect_err("expected a panic");
    err.downcast_ref::<String>()
        .cloned()
        .or_else(|| err.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_default()
}

#[test]
fn bless_then_match() {
    let tmp = tempfile::tempdir().unwrap();
    let f = frame();
    golden(tmp.path(), true).check("synthetic", &f, &Tolerances::default());
    let dir = tmp.path().join("golden/synthetic");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut want: Vec<String> = GOLDEN_FILES.iter().map(|s| s.to_string()).collect();
    want.sort();
    assert_eq!(names, want);
    golden(tmp.path(), false).check("synthetic", &f, &Tolerances::default());
    assert!(!tmp.path().join("failures").exists());
}

#[test]
fn missing_reference_says_how_to_bless() {
    let tmp = tempfile::tempdir().unwrap();
    let msg = panic_message(|| {
        golden(tmp.path(), false).check("nothing-here", &frame(), &Tolerances::default())
    });
    assert!(
        msg.contains("TUVCAST_BLESS=1") && msg.contains("nothing-here"),
        "{msg}"
    );
}

#[test]
fn mismatch_writes_actual_and_difference() {
    let tmp = tempfile::tempdir().unwrap();
    let g = golden(tmp.path(), false);
    golden(tmp.path(), true).check("perturbed", &frame(), &Tolerances::default());
    let mut f = frame();
    f.t[7] += 0.5;
    f.ids[8] = 999;
    let msg = panic_message(|| g.check("perturbed", &f, &Tolerances::default()));
    let (actual, difference) = g.failure_dirs("perturbed");
    assert!(msg.contains(&*actual.to_string_lossy()), "{msg}");
    assert!(msg.contains(&*difference.to_string_lossy()), "{msg}");
    assert!(
        msg.contains("FAIL t.npy") && msg.contains("FAIL ids.npy"),
        "{msg}"
    );
    assert!(actual.ends_with("perturbed-actual") && difference.ends_with("perturbed-difference"));
    for f in [
        "t.npy",
        "uv.npy",
        "ids.npy",
        "depth.png",
        "bary.png",
        "ids.png",
    ] {
        assert!(
            actual.join(f).is_file(),
            "{f} missing in {}",
            actual.display()
        );
    }
    for f in [
        "diff.json",
        "t_npy-heat.png",
        "uv_npy-heat.png",
        "ids_npy-heat.png",
    ] {
        assert!(
            difference.join(f).is_file(),
            "{f} missing in {}",
            difference.display()
        );
    }

    // Within a looser tolerance and allowance the same frame passes, and the stale artefacts go.
    let loose = Tolerances::default()
        .with_max_abs(1.0)
        .with_max_mismatched_ids(1);
    g.check("perturbed", &f, &loose);
    assert!(!actual.exists() && !difference.exists());

    // Re-blessing makes it the reference.
    golden(tmp.path(), true).check("perturbed", &f, &Tolerances::default());
    g.check("perturbed", &f, &Tolerances::default());
}

#[test]
fn size_change_is_reported_as_a_failure() {
    let tmp = tempfile::tempdir().unwrap();
    let g = golden(tmp.path(), false);
    golden(tmp.path(), true).check("sized", &frame(), &Tolerances::default());
    let msg = panic_message(|| g.check("sized", &Frame::empty(3, 3), &Tolerances::default()));
    assert!(
        msg.contains("cannot compare") && msg.contains("size"),
        "{msg}"
    );
    assert!(g.failure_dirs("sized").0.join("t.npy").is_file());
}

#[test]
fn bad_names_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let msg = panic_message(|| {
        golden(tmp.path(), true).check("../escape", &frame(), &Tolerances::default())
    });
    assert!(msg.contains("golden name"), "{msg}");
}

/// The only test here that reads the environment (tests run in parallel threads).
#[test]
fn check_golden_follows_the_environment() {
    let tmp = tempfile::tempdir().unwrap();
    std::env::set_var("TUVCAST_GOLDEN_DIR", tmp.path().join("refs"));
    std::env::set_var("TUVCAST_GOLDEN_FAILURES", tmp.path().join("fails"));
    std::env::set_var("TUVCAST_BLESS", "1");
    check_golden("from-env", &frame(), &Tolerances::default());
    std::env::set_var("TUVCAST_BLESS", "0");
    check_golden("from-env", &frame(), &Tolerances::default());
    assert!(tmp.path().join("refs/from-env/t.npy").is_file());
    let mut f = frame();
    f.uv[3][0] += 0.25;
    let msg = panic_message(|| check_golden("from-env", &f, &Tolerances::default()));
    assert!(msg.contains("FAIL uv.npy"), "{msg}");
    assert!(tmp
        .path()
        .join("fails/from-env-difference/diff.json")
        .is_file());
    std::env::remove_var("TUVCAST_BLESS");
    std::env::remove_var("TUVCAST_GOLDEN_DIR");
    std::env::remove_var("TUVCAST_GOLDEN_FAILURES");
}
