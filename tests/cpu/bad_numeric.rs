//! Bad numeric camera input: NaN or infinite parameters, zero or negative fields of view,
//! zero-length look-at vectors. The library returns `InvalidArgument`; the CLI exits 2 with a
//! message.

use std::path::Path;

use glam::{DMat4, DVec3};
use tuvcast::{look_at, Camera, Error, Projection};

fn invalid<T: std::fmt::Debug>(r: tuvcast::Result<T>, needle: &str) {
    match r {
        Err(e @ Error::InvalidArgument(_)) => {
            assert!(e.to_string().contains(needle), "{e} lacks {needle:?}")
        }
        other => panic!("expected InvalidArgument ({needle}), got {other:?}"),
    }
}

#[test]
fn nan_and_infinite_intrinsics_are_refused() {
    let c2w = DMat4::IDENTITY;
    for (fx, fy, cx, cy) in [
        (f64::NAN, 100.0, 10.0, 10.0),
        (100.0, f64::NAN, 10.0, 10.0),
        (100.0, 100.0, f64::NAN, 10.0),
        (100.0, 100.0, 10.0, f64::INFINITY),
        (f64::INFINITY, 100.0, 10.0, 10.0),
    ] {
        invalid(
            Camera::new(20, 20, Projection::Perspective { fx, fy, cx, cy }, c2w),
            "finite",
        );
    }
    for (fx, fy) in [(0.0, 100.0), (100.0, 0.0), (-1.0, 100.0), (100.0, -5.0)] {
        invalid(
            Camera::new(
                20,
                20,
                Projection::Perspective {
                    fx,
                    fy,
                    cx: 9.5,
                    cy: 9.5,
                },
                c2w,
            ),
            "positive",
        );
    }
    for (w, h) in [
        (0.0, 1.0),
        (1.0, -1.0),
        (f64::NAN, 1.0),
        (1.0, f64::INFINITY),
    ] {
        invalid(
            Camera::new(
                20,
                20,
                Projection::Orthographic {
                    width: w,
                    height: h,
                },
                c2w,
            ),
            "orthographic",
        );
    }
}

#[test]
fn zero_negative_and_nan_fields_of_view_are_refused() {
    for v in [
        0.0,
        -10.0,
        180.0,
        200.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ] {
        invalid(
            Camera::perspective_vfov(20, 20, v, DMat4::IDENTITY),
            "field of view",
        );
    }
    assert!(Camera::perspective_vfov(20, 20, 1e-3, DMat4::IDENTITY).is_ok());
}

#[test]
fn zero_sizes_and_bad_placements_are_refused() {
    invalid(
        Camera::perspective_vfov(0, 20, 45.0, DMat4::IDENTITY),
        "at least 1",
    );
    invalid(
        Camera::perspective_vfov(20, 0, 45.0, DMat4::IDENTITY),
        "at least 1",
    );
    let proj = Projection::from_vfov(20, 20, 1.0);
    invalid(Camera::new(20, 20, proj, DMat4::ZERO), "invertible");
    let mut nan = DMat4::IDENTITY;
    nan.w_axis.x = f64::NAN;
    invalid(Camera::new(20, 20, proj, nan), "finite");
}

#[test]
fn degenerate_look_at_vectors_are_refused() {
    let (o, y) = (DVec3::ZERO, DVec3::Y);
    invalid(look_at(o, o, y), "zero length");
    invalid(
        look_at(DVec3::splat(1e6), DVec3::splat(1e6), y),
        "zero length",
    );
    invalid(
        look_at(DVec3::Z, o, DVec3::ZERO),
        "up vector has zero length",
    );
    invalid(look_at(DVec3::Y, o, y), "parallel");
    invalid(look_at(DVec3::new(f64::NAN, 0.0, 1.0), o, y), "finite");
    invalid(look_at(DVec3::Z, DVec3::splat(f64::INFINITY), y), "finite");
    invalid(
        look_at(DVec3::Z, o, DVec3::new(0.0, f64::NAN, 0.0)),
        "finite",
    );
    assert!(look_at(DVec3::Z, o, y).is_ok());
}

/// Runs `tuvcast render` (or `info`) on the bundled triangle with `args`; returns (code, stderr).
fn cli(args: &[&str]) -> (Option<i32>, String) {
    let out = tempfile::tempdir().unwrap();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/triangle_asym.gltf");
    let o = crate::common::cli::tuvcast()
        .env(
            "WGPU_ADAPTER_NAME",
            std::env::var("WGPU_ADAPTER_NAME").unwrap_or_else(|_| "llvmpipe".into()),
        )
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(out.path())
        .args(if args.contains(&"--width") {
            &[][..]
        } else {
            &["--width", "16", "--height", "12"][..]
        })
        .args(args)
        .output()
        .unwrap();
    let n = std::fs::read_dir(out.path()).unwrap().count();
    assert!(
        o.status.code() != Some(2) || n == 0,
        "{args:?}: failed, but wrote {n} files"
    );
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn cli_refuses_bad_camera_numbers_with_exit_2_and_a_message() {
    let cases: &[(&[&str], &str)] = &[
        (&["--vfov", "0"], "--vfov must be in (0, 180)"),
        (&["--vfov=-30"], "--vfov must be in (0, 180)"),
        (&["--vfov", "180"], "--vfov must be in (0, 180)"),
        (&["--vfov", "nan"], "--vfov must be in (0, 180)"),
        (&["--eye", "0,0,0", "--target", "0,0,0"], "zero length"),
        (
            &["--eye", "0,0,1", "--up", "0,0,0"],
            "up vector has zero length",
        ),
        (&["--eye", "0,1,0", "--target", "0,0,0"], "parallel"),
        (&["--intrinsics", "nan,10,8,6"], "finite"),
        (&["--intrinsics", "10,inf,8,6"], "finite"),
        (
            &["--intrinsics", "0,10,8,6"],
            "focal lengths must be positive",
        ),
        (
            &["--intrinsics=-10,10,8,6"],
            "focal lengths must be positive",
        ),
        (&["--eye", "nan,0,1"], "finite"),
        (&["--ortho", "0"], "orthographic view size"),
        (&["--ortho", "nan"], "orthographic view size"),
        (&["--width", "0", "--height", "12"], "at least 1"),
        (&["--t-min", "nan"], "NaN"),
        (&["--max-image-pixels", "100"], "--max-image-pixels"),
    ];
    for (args, needle) in cases {
        let (code, err) = cli(args);
        assert_eq!(code, Some(2), "{args:?}: exit {code:?}, stderr: {err}");
        assert!(
            err.contains(needle),
            "{args:?}: stderr lacks {needle:?}: {err}"
        );
    }
    let (code, err) = cli(&[]);
    assert_eq!(code, Some(0), "{err}");
}
