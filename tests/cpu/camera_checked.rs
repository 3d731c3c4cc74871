//! A [`Camera`] is valid by construction: its fields are private (struct literals and field
//! writes do not compile: the `compile_fail` examples on `Camera`), so every camera went through
//! [`Camera::new`]'s checks, and the ways to change one check again.

use glam::{DMat4, DVec3};
use tuvcast::{look_at, Bounds, Camera, Error, Projection};

fn refused(r: tuvcast::Result<Camera>, what: &str) {
    assert!(
        matches!(r, Err(Error::InvalidArgument(_))),
        "{what}: expected InvalidArgument, got {r:?}"
    );
}

#[test]
fn no_constructor_makes_an_invalid_camera() {
    let pose = look_at(DVec3::new(0.0, 0.0, 3.0), DVec3::ZERO, DVec3::Y).unwrap();
    let pin = Projection::from_vfov(16, 12, 0.8);
    refused(Camera::new(0, 12, pin, pose), "zero width");
    refused(Camera::new(16, 0, pin, pose), "zero height");
    refused(Camera::new(16, 12, pin, DMat4::ZERO), "singular pose");
    refused(
        Camera::new(16, 12, pin, DMat4::from_scale(DVec3::NAN)),
        "NaN pose",
    );
    let ortho = |width, height| Projection::Orthographic { width, height };
    refused(
        Camera::new(16, 12, ortho(0.0, 1.0), pose),
        "zero ortho width",
    );
    refused(
        Camera::new(16, 12, ortho(1.0, f64::INFINITY), pose),
        "infinite ortho height",
    );
    for fov in [0.0, -10.0, 180.0, f64::NAN, f64::INFINITY] {
        refused(
            Camera::perspective_vfov(16, 12, fov, pose),
            &format!("fov {fov}"),
        );
    }
    for (eye, target, up, what) in [
        (DVec3::ONE, DVec3::ONE, DVec3::Y, "eye == target"),
        (DVec3::Z, DVec3::ZERO, DVec3::ZERO, "zero up"),
        (DVec3::Y, DVec3::ZERO, DVec3::Y, "up along the view"),
        (DVec3::NAN, DVec3::ZERO, DVec3::Y, "NaN eye"),
    ] {
        assert!(
            matches!(look_at(eye, target, up), Err(Error::InvalidArgument(_))),
            "{what}"
        );
    }
}

#[test]
fn changing_a_camera_checks_again() {
    let cam = Camera::framing(&Bounds::EMPTY, 16, 12).unwrap();
    assert_eq!((cam.width(), cam.height()), (16, 12));
    refused(cam.with_size(0, 12), "zero width");
    refused(cam.with_pose(DMat4::ZERO), "singular pose");
    let wider = cam.with_size(32, 12).unwrap();
    assert_eq!((wider.width(), wider.projection()), (32, cam.projection()));
    // A scaled pose is made rigid, as by Camera::new (to re-normalisation rounding: 1e-12
    // on unit axes is a few thousand ulps of slack, far below any real scale left over).
    let scaled = cam.with_pose(cam.cam_to_world() * DMat4::from_scale(DVec3::splat(3.0)));
    let rigid = scaled.unwrap().cam_to_world();
    assert!(rigid.abs_diff_eq(cam.cam_to_world(), 1e-12), "{rigid}");
}
