//! End-to-end tests of `tuvcast diff` on folders written by `tuvcast::io::write_frame`.

use std::path::Path;
use std::process::Output;

use tuvcast::io::write_frame;
use tuvcast::{Frame, MISS_ID};

fn frame(w: u32, h: u32) -> Frame {
    let mut f = Frame::empty(w, h);
    for i in 0..f.pixel_count() {
        if i % 7 == 6 {
            continue; // a miss
        }
        f.t[i] = 1.0 + i as f32 * 0.01;
        f.z[i] = 0.8 + i as f32 * 0.01;
        f.uv[i] = [0.2, 0.3];
        f.ids[i] = i as u32 / 3;
    }
    assert!(f.ids.contains(&MISS_ID));
    f
}

fn write(dir: &Path, f: &Frame) {
    write_frame(dir, f, &serde_json::json!({ "test": "cli_diff" })).unwrap();
}

fn tuvcast_diff(args: &[&std::ffi::OsStr]) -> Output {
    crate::common::cli::tuvcast()
        .arg("diff")
        .args(args)
        .output()
        .expect("run tuvcast")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn identical_renders_exit_0() {
    let root = tempfile::tempdir().unwrap();
    let (e, a) = (root.path().join("expected"), root.path().join("actual"));
    let f = frame(8, 5);
    write(&e, &f);
    write(&a, &f);
    let out = tuvcast_diff(&[e.as_os_str(), a.as_os_str()]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}{}",
        text(&out.stdout),
        text(&out.stderr)
    );
    assert!(
        text(&out.stdout).starts_with("MATCH"),
        "{}",
        text(&out.stdout)
    );
}

#[test]
fn perturbed_float_exits_1_and_writes_report() {
    let root = tempfile::tempdir().unwrap();
    let (e, a) = (root.path().join("expected"), root.path().join("actual"));
    let report = root.path().join("report");
    let f = frame(8, 5);
    let mut g = f.clone();
    g.t[9] += 1e-3; // (col 1, row 1), far beyond 1e-5
    write(&e, &f);
    write(&a, &g);
    let out = tuvcast_diff(&[
        e.as_os_str(),
        a.as_os_str(),
        "--out".as_ref(),
        report.as_os_str(),
    ]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}{}", text(&out.stderr));
    assert!(
        stdout.contains("FAIL t.npy [t]") && stdout.contains("(1,1)"),
        "{stdout}"
    );
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(report.join("diff.json")).unwrap()).unwrap();
    assert_eq!(json["pass"], false);
    for heat in ["t_npy-heat.png", "depth_exr-heat.png", "ids_npy-heat.png"] {
        assert!(report.join(heat).is_file(), "{heat} missing");
    }

    // A looser tolerance accepts the same renders.
    let out = tuvcast_diff(&[
        e.as_os_str(),
        a.as_os_str(),
        "--max-abs".as_ref(),
        "2e-3".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stdout));
}

#[test]
fn size_mismatch_exits_2_naming_both_files() {
    let root = tempfile::tempdir().unwrap();
    let (e, a) = (root.path().join("expected"), root.path().join("actual"));
    write(&e, &frame(8, 5));
    write(&a, &frame(8, 6));
    let out = tuvcast_diff(&[e.as_os_str(), a.as_os_str()]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{}{stderr}", text(&out.stdout));
    let (ef, af) = (e.join("t.npy"), a.join("t.npy"));
    assert!(
        stderr.contains(&*ef.to_string_lossy()) && stderr.contains(&*af.to_string_lossy()),
        "{stderr}"
    );
    assert!(stderr.contains("size"), "{stderr}");
}

#[test]
fn missing_actual_file_exits_2() {
    let root = tempfile::tempdir().unwrap();
    let (e, a) = (root.path().join("expected"), root.path().join("actual"));
    let f = frame(4, 4);
    write(&e, &f);
    write(&a, &f);
    std::fs::remove_file(a.join("ids.npy")).unwrap();
    let out = tuvcast_diff(&[e.as_os_str(), a.as_os_str()]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("ids.npy") && stderr.contains("missing"),
        "{stderr}"
    );
}

#[test]
fn single_files_compare() {
    let root = tempfile::tempdir().unwrap();
    let (e, a) = (root.path().join("expected"), root.path().join("actual"));
    let f = frame(6, 3);
    let mut g = f.clone();
    g.ids[0] = 1234;
    write(&e, &f);
    write(&a, &g);
    let out = tuvcast_diff(&[e.join("ids.npy").as_os_str(), a.join("ids.npy").as_os_str()]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stdout));
    let out = tuvcast_diff(&[
        e.join("ids.npy").as_os_str(),
        a.join("ids.npy").as_os_str(),
        "--max-mismatched-ids".as_ref(),
        "1".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stdout));
    let out = tuvcast_diff(&[e.join("t.npy").as_os_str(), a.join("t.npy").as_os_str()]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stdout));
}
