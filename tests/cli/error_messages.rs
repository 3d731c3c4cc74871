//! The exact message of a missing file: the path and the OS error, each once, on one line
//! (not "No such file or directory (os error 2): No such file or directory (os error 2)").

fn stderr_of(args: &[&str]) -> (Option<i32>, String) {
    let out = crate::common::cli::tuvcast()
        .args(args)
        .current_dir(env!("CARGO_TARGET_TMPDIR"))
        .output()
        .expect("run tuvcast");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The OS's own text for "not found" (on Linux "No such file or directory (os error 2)").
fn not_found() -> String {
    let e = std::fs::metadata("/no/such/tuvcast/file").unwrap_err();
    e.to_string()
}

#[test]
fn a_missing_file_names_the_path_and_the_os_error_once() {
    let os = not_found();
    for (args, path) in [
        (
            &["render", "missing.glb", "-o", "never_written"][..],
            "missing.glb",
        ),
        (&["info", "missing.glb"][..], "missing.glb"),
        (&["diff", "missing_a", "missing_b"][..], "missing_a"),
    ] {
        let (code, err) = stderr_of(args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert_eq!(
            err,
            format!("tuvcast: error: {path}: cannot read file: {os}\n"),
            "{args:?}"
        );
    }
}

/// wgpu's own adapter pick panics where `WGPU_ADAPTER_NAME` matches nothing; tuvcast checks the
/// name first, so the user gets an error naming the adapters there are, exit code 2, and no
/// output directory.
#[test]
fn an_adapter_name_that_matches_no_adapter_is_an_error_not_a_panic() {
    let out = crate::common::cli::tuvcast()
        .args(["render", "-o", "adapter_name_never_written"])
        .env("WGPU_ADAPTER_NAME", "no-such-adapter-anywhere")
        .current_dir(env!("CARGO_TARGET_TMPDIR"))
        .output()
        .expect("run tuvcast");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains(
            "WGPU_ADAPTER_NAME=no-such-adapter-anywhere matches no adapter (adapters found: "
        ),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("adapter_name_never_written");
    assert!(!dir.exists(), "{}", dir.display());
}
