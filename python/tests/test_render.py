"""``render`` and ``create_rays_pinhole`` against the library: the CLI's ``tuvcast render``
on the same scene and camera, and the image path against the ray-batch path."""

from __future__ import annotations

import json

import numpy as np
import pytest

import tuvcast
from conftest import ASSETS, cli_render

INVALID = tuvcast.INVALID_ID


@pytest.mark.parametrize("accel", ["bvh", "none"])
def test_render_look_at_matches_cli(default_scene, cli, tmp_path, accel):
    eye, center, up = [3.5, 2.7, 4.7], [0.0, 0.5, 0.0], [0.0, 1.0, 0.0]
    cam = tuvcast.Camera.look_at(eye, center, up, fov_deg=40.0)
    img = default_scene.render(cam, 48, 32, accel=accel)
    ref = cli_render(
        cli, tmp_path, ASSETS / "default.glb", "--width", 48, "--height", 32,
        "--eye", "3.5,2.7,4.7", "--target", "0,0.5,0", "--up", "0,1,0", "--vfov", 40, "--accel", accel,
    )
    assert img["t_hit"].shape == (32, 48) and img["primitive_uvs"].shape == (32, 48, 2)
    np.testing.assert_array_equal(img["t_hit"], ref["t"])
    np.testing.assert_array_equal(img["z"], ref["z"])
    np.testing.assert_array_equal(img["primitive_uvs"], ref["uv"])
    np.testing.assert_array_equal(img["primitive_ids"], ref["ids"])
    np.testing.assert_array_equal(img["instance_ids"], ref["instance_ids"])
    hit = ref["ids"] != INVALID
    assert 0.2 < hit.mean() < 1.0
    np.testing.assert_array_equal(img["geometry_ids"], np.where(hit, 0, INVALID))


def open3d_matrices(ref_json: dict):
    """Open3D's K (pixel centres at col + 0.5) and world-to-camera (OpenCV frame) of the
    camera render.json describes (OpenCV K, pixel centres at integers)."""
    k = np.array(ref_json["camera"]["K"], np.float64)
    k[0, 2] += 0.5
    k[1, 2] += 0.5
    c2w = np.array(ref_json["camera"]["cam_to_world_opencv"], np.float64)
    return k, np.linalg.inv(c2w)


def test_pinhole_rays_from_matrices_cast_like_the_cli_render(default_scene, cli, tmp_path):
    """The rays of ``create_rays_pinhole(K, E)`` for the camera of a CLI render, cast by the
    ray-batch path, against that render (the image path). The image path makes its rays in
    f32 from an affine generator and the ray path takes the f64 pixel ray rounded to f32, so
    the two differ in the last bits: t agrees to 1e-5 relative, ids on all but pixels whose
    ray passes within those bits of an edge (at most 1 %)."""
    ref = cli_render(
        cli, tmp_path, ASSETS / "default.glb", "--width", 40, "--height", 30,
        "--eye", "3.5,2.7,4.7", "--target", "0,0.5,0", "--vfov", 45,
    )
    k, e = open3d_matrices(ref["json"])
    rays = tuvcast.RaycastingScene.create_rays_pinhole(k, e, 40, 30)
    assert rays.shape == (30, 40, 6) and rays.dtype == np.float32
    # Origins at the eye; directions with a unit component along the optical axis.
    np.testing.assert_allclose(rays[..., :3], np.broadcast_to([3.5, 2.7, 4.7], (30, 40, 3)), rtol=1e-6)
    forward = -np.array(ref["json"]["camera"]["cam_to_world"], np.float64)[:3, 2]
    np.testing.assert_allclose(rays[..., 3:] @ forward, 1.0, rtol=1e-6)
    ans = default_scene.cast_rays(rays)
    # t_hit of these rays is camera z.
    same = ans["primitive_ids"] == ref["ids"]
    assert same.mean() >= 0.99
    hit = same & (ref["ids"] != INVALID)
    np.testing.assert_allclose(ans["t_hit"][hit], ref["z"][hit], rtol=1e-5)
    # And a render of the same matrices is the CLI's render.
    img = default_scene.render(tuvcast.Camera.from_matrices(k, e), 40, 30)
    np.testing.assert_allclose(img["t_hit"], ref["t"], rtol=1e-6)
    assert (img["primitive_ids"] == ref["ids"]).mean() >= 0.99


def test_pinhole_rays_fov_form_follows_open3d():
    """Open3D's fov form: horizontal fov, origins at the eye, unit axis component, and the
    image turned by 180 degrees (its top-left ray points right of and below the axis)."""
    eye, center, up = np.array([4.0, 5, 6]), np.array([1.0, 2, 3]), np.array([0.0, 1, 0])
    rays = tuvcast.RaycastingScene.create_rays_pinhole(
        fov_deg=90.0, center=center, eye=eye, up=up, width_px=5, height_px=3
    )
    assert rays.shape == (3, 5, 6)
    forward = (center - eye) / np.linalg.norm(center - eye)
    np.testing.assert_allclose(rays[..., :3], np.broadcast_to(eye, (3, 5, 3)), rtol=1e-6)
    np.testing.assert_allclose(rays[..., 3:] @ forward, 1.0, rtol=1e-6)
    np.testing.assert_allclose(rays[1, 2, 3:], forward, atol=1e-6)  # the centre pixel
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    true_up = np.cross(right, forward)
    # Horizontal fov 90: the centre of the first column is 2 pixels of 2.5 from the axis.
    tl = rays[0, 0, 3:]
    np.testing.assert_allclose(tl @ right, 2 / 2.5, rtol=1e-5)
    np.testing.assert_allclose(tl @ true_up, -1 / 2.5, rtol=1e-5)
    # Positionally too.
    np.testing.assert_array_equal(
        tuvcast.RaycastingScene.create_rays_pinhole(90.0, center, eye, up, 5, 3), rays
    )


def test_render_many_matches_cli_cameras_file(default_scene, cli, tmp_path):
    """``render_many`` against ``tuvcast render --cameras`` on the same views (stacked
    (N, H, W), each view the CLI's bytes), and each view against ``render`` of its camera."""
    views = [
        ([3.5, 2.7, 4.7], [0.0, 0.5, 0.0], 40.0),
        ([-2.0, 2.0, 2.5], [0.0, 0.0, 0.0], 55.0),
        ([0.5, 4.0, 0.1], [0.0, 0.5, 0.0], 30.0),
    ]
    cams = [tuvcast.Camera.look_at(e, c, [0, 1, 0], fov_deg=f) for e, c, f in views]
    stack = default_scene.render_many(cams, 40, 30)
    spec = [{"eye": e, "target": c, "up": [0, 1, 0], "vfov": f} for e, c, f in views]
    (tmp_path / "cameras.json").write_text(json.dumps(spec))
    ref = cli_render(
        cli, tmp_path, ASSETS / "default.glb", "--width", 40, "--height", 30,
        "--cameras", tmp_path / "cameras.json",
    )
    assert stack["t_hit"].shape == (3, 30, 40) and stack["primitive_uvs"].shape == (3, 30, 40, 2)
    np.testing.assert_array_equal(stack["t_hit"], ref["t"])
    np.testing.assert_array_equal(stack["z"], ref["z"])
    np.testing.assert_array_equal(stack["primitive_uvs"], ref["uv"])
    np.testing.assert_array_equal(stack["primitive_ids"], ref["ids"])
    np.testing.assert_array_equal(stack["instance_ids"], ref["instance_ids"])
    for k, cam in enumerate(cams):
        one = default_scene.render(cam, 40, 30)
        for key, arr in one.items():
            np.testing.assert_array_equal(stack[key][k], arr, err_msg=f"view {k}, {key}")
