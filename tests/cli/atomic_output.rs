//! No half-written output: a failing or killed `tuvcast render` leaves the files of the previous
//! render at the same paths intact, and never a partial file at a final name.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    let mut c = crate::common::cli::tuvcast();
    c.env(
        "WGPU_ADAPTER_NAME",
        std::env::var("WGPU_ADAPTER_NAME").unwrap_or_else(|_| "llvmpipe".into()),
    );
    c
}

fn asset(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets")
        .join(name)
}

/// Every file in `dir`, name → bytes.
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect()
}

fn render(scene: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut c = bin();
    c.arg("render").arg(scene).arg("-o").arg(out).args(extra);
    c.output().unwrap()
}

fn first_render(out: &Path) -> BTreeMap<String, Vec<u8>> {
    let o = render(
        &asset("triangle_asym.gltf"),
        out,
        &["--width", "40", "--height", "30"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let snap = snapshot(out);
    assert_eq!(
        snap.len(),
        tuvcast::io::RENDER_FILES.len(),
        "{:?}",
        snap.keys()
    );
    snap
}

#[test]
fn failing_renders_leave_the_earlier_files_byte_identical() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let before = first_render(&out);

    // Failures before any output: a broken file, a refused limit, a bad camera.
    let cases: [(&Path, &[&str]); 4] = [
        (&asset("broken/index_oob.gltf"), &[]),
        (&asset("broken/truncated.glb"), &[]),
        (&asset("fan.gltf"), &["--max-triangles", "1"]),
        (&asset("fan.gltf"), &["--vfov", "0"]),
    ];
    for (scene, extra) in cases {
        let o = render(scene, &out, extra);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{}: {}",
            scene.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        assert_eq!(
            snapshot(&out),
            before,
            "{} changed the earlier files",
            scene.display()
        );
    }

    // A failure while writing the set: one target name is now a folder, so the set cannot be
    // committed. Every other file keeps the first render's bytes; no temporary file is left.
    std::fs::remove_file(out.join("render.json")).unwrap();
    std::fs::create_dir(out.join("render.json")).unwrap();
    let o = render(
        &asset("fan.gltf"),
        &out,
        &["--width", "40", "--height", "30"],
    );
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("render.json"), "{err}");
    let mut now = snapshot(&out);
    assert!(
        now.keys().all(|k| !k.ends_with(".tmp")),
        "temporary files left: {:?}",
        now.keys()
    );
    let mut expect = before.clone();
    expect.remove("render.json");
    now.remove("render.json");
    assert_eq!(now, expect);
}

#[cfg(unix)]
#[test]
fn sigkill_while_writing_leaves_no_partial_file_at_a_final_name() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let before = first_render(&out);

    // A 2048×1536 render of one triangle: ~100 MB of files, written after a fast render.
    let mut child = bin()
        .arg("render")
        .arg(asset("triangle_asym.gltf"))
        .args([
            "-o",
            out.to_str().unwrap(),
            "--width",
            "2048",
            "--height",
            "1536",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let mut saw_temp = None;
    while start.elapsed() < Duration::from_secs(120) {
        let temp = std::fs::read_dir(&out)
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .find(|n| n.starts_with('.') && n.ends_with(".tmp"));
        if let Some(t) = temp {
            child.kill().unwrap(); // SIGKILL
            saw_temp = Some(t);
            break;
        }
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_micros(200));
    }
    let status = child.wait().unwrap();
    let temp = saw_temp
        .unwrap_or_else(|| panic!("no temporary file seen before the render ended ({status})"));
    assert!(!status.success(), "killed at {temp}, but exited {status}");

    // Each final name holds either the earlier file, byte for byte, or a complete new one
    // (the set's renames had begun). Killed while the first temporary files were being
    // written, it is the earlier file everywhere.
    let mut old = 0;
    for (name, bytes) in &before {
        let now = std::fs::read(out.join(name)).unwrap();
        if &now == bytes {
            old += 1;
            continue;
        }
        let path = out.join(name);
        let complete = match Path::new(name).extension().and_then(|e| e.to_str()) {
            Some("npy") => tuvcast::io::read_npy(&path).is_ok(),
            Some("exr") => tuvcast::io::read_exr(&path).is_ok(),
            Some("png") => tuvcast::io::read_png(&path).is_ok(),
            _ => serde_json::from_slice::<serde_json::Value>(&now).is_ok(),
        };
        assert!(
            complete,
            "{name} is neither the earlier file nor a complete new one"
        );
    }
    assert_eq!(
        old,
        before.len(),
        "killed when {temp} appeared, yet some files were replaced"
    );
    // What the kill leaves behind is only hidden temporary files, never a final name.
    for name in snapshot(&out).keys() {
        assert!(
            before.contains_key(name) || (name.starts_with('.') && name.ends_with(".tmp")),
            "{name}"
        );
    }

    // The next render replaces everything.
    let o = render(
        &asset("triangle_asym.gltf"),
        &out,
        &["--width", "40", "--height", "30"],
    );
    assert!(o.status.success());
    let after = snapshot(&out);
    for (name, bytes) in &before {
        if name != "render.json" {
            assert_eq!(&after[name], bytes, "{name}: same input, same bytes");
        }
    }
}
