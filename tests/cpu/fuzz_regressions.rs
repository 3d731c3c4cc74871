//! Inputs that crashed, hung or exhausted memory under the fuzz targets (fuzz/, see
//! docs/fuzzing.md), kept in tests/fuzz_regressions/ and replayed through the same steps as the
//! targets: `load_slice` (with the fuzz limits and with the defaults), `Scene::geometry` and
//! `gpu::scene::pack`. Each must return (any `Result`) without panicking or holding much memory.

use std::path::{Path, PathBuf};

use tuvcast::{Error, Limits, LoadOptions};

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_regressions")
}

/// The `prepare` target's steps; returns the load result's error, if any.
fn replay(bytes: &[u8], limits: Limits) -> Option<Error> {
    let opts = LoadOptions::default().with_scene(None).with_limits(limits);
    match tuvcast::load_slice(bytes, None, Path::new("fuzz.gltf"), &opts) {
        Err(e) => Some(e),
        Ok(scene) => {
            let g = scene.geometry();
            assert_eq!(g.triangle_count(), scene.triangle_count());
            if let Ok(p) = tuvcast::gpu::scene::pack(&g, &wgpu::Limits::default()) {
                let n = p.positions.len() as u32;
                assert!(p.triangles.iter().all(|t| t[..3].iter().all(|&i| i < n)));
            }
            None
        }
    }
}

#[test]
fn every_stored_input_replays_without_panicking() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(!files.is_empty());
    for f in files {
        let bytes = std::fs::read(&f).unwrap();
        for limits in [Limits::untrusted(), Limits::default()] {
            let (r, peak) = crate::alloc_peak::peak_during(|| {
                std::panic::catch_unwind(|| replay(&bytes, limits))
            });
            assert!(r.is_ok(), "{} panicked", f.display());
            // Each stored input is a few hundred bytes: its replay must not hold more than
            // its parse and a small scene need (a hang shows as a test that never ends).
            assert!(
                peak < 64 << 20,
                "{} held {peak} bytes at its peak",
                f.display()
            );
        }
    }
}

/// Finding 1 (both targets, within seconds): a GLB header whose declared length is below 12
/// made `gltf::binary::Glb::from_slice` subtract with overflow (a panic with debug assertions,
/// a wrapped length without). Now refused before the crate sees it.
#[test]
fn glb_header_length_below_12_is_invalid_gltf() {
    for name in [
        "glb_header_length_underflow_load.glb",
        "glb_header_length_underflow_prepare.glb",
    ] {
        let bytes = std::fs::read(dir().join(name)).unwrap();
        match replay(&bytes, Limits::default()) {
            Some(e @ Error::InvalidGltf { .. }) => {
                assert!(e.to_string().contains("header length"), "{e}")
            }
            other => panic!("{name}: expected InvalidGltf, got {other:?}"),
        }
    }
    // Minimal forms: truncated header, and lengths 0 and 11.
    for bytes in [
        &b"glTF\x02\x00\x00\x00"[..],
        b"glTF\x02\x00\x00\x00\x00\x00\x00\x00",
        b"glTF\x02\x00\x00\x00\x0b\x00\x00\x00",
    ] {
        assert!(matches!(
            replay(bytes, Limits::default()),
            Some(Error::InvalidGltf { .. })
        ));
    }
}
