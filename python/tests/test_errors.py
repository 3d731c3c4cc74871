"""Bad input raises the Python exception the library's error maps to, with the library's
message: ValueError for shapes, dtypes, non-finite values and bad glTF content; the OSError
subclass for a file that cannot be read. Never a crash or a PanicException."""

from __future__ import annotations

import numpy as np
import pytest

import tuvcast
from conftest import ASSETS

TRI_V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
TRI_F = np.array([[0, 1, 2]], np.uint32)


@pytest.fixture(scope="module")
def scene():
    s = tuvcast.RaycastingScene()
    s.add_triangles(TRI_V, TRI_F)
    return s


@pytest.mark.parametrize(
    "rays, message",
    [
        (np.zeros(6, np.float32), r"rays must have shape \(\.\.\., 6\) or \(\.\.\., 8\), got \[6\]"),
        (np.zeros((4, 7), np.float32), r"got \[4, 7\]"),
        (np.zeros((4, 6), np.float64), "rays must be float32, got float64"),
        (np.zeros((4, 6), np.int32), "rays must be float32, got int32"),
        (np.array([[0, 0, np.nan, 0, 0, 1]], np.float32), "ray 0 is not finite"),
        (np.array([[0, 0, 1, 0, 0, 1], [0, 0, 1, np.inf, 0, 1]], np.float32), "ray 1 is not finite"),
        (np.array([[0, 0, 1, 0, 0, -1, np.nan, 1]], np.float32), "ray 0 is not finite"),
        (np.array([[0, 0, 1, 0, 0, -1, 0, np.nan]], np.float32), "ray 0 is not finite"),
        ([[0.0, 0, 1, 0, 0, -1]], "rays must be float32, got float64"),
    ],
)
def test_cast_rays_bad_input_is_value_error(scene, rays, message):
    with pytest.raises(ValueError, match=message):
        scene.cast_rays(rays)


@pytest.mark.parametrize(
    "vertices, triangles, message",
    [
        (TRI_V[:, :2], TRI_F, r"vertices must have shape \(N, 3\)"),
        (TRI_V[None], TRI_F, r"vertices must have shape \(N, 3\)"),
        (TRI_V.astype(np.float64), TRI_F, "vertices must be float32, got float64"),
        (np.array([[0, 0, 0], [1, np.nan, 0], [0, 1, 0]], np.float32), TRI_F, "vertex 1 is not finite"),
        (TRI_V, TRI_F[:, :2], r"triangles must have shape \(M, 3\)"),
        (TRI_V, np.array([[0, 1, 3]], np.uint32), "triangle 0 has index 3, outside 0..3"),
        (TRI_V, np.array([[0, 1, 2], [0, -1, 2]], np.int32), "triangle 1 has index -1"),
        (TRI_V, TRI_F.astype(np.float32), "triangles must be uint32, int32 or int64, got float32"),
    ],
)
def test_add_triangles_bad_input_is_value_error(vertices, triangles, message):
    s = tuvcast.RaycastingScene()
    with pytest.raises(ValueError, match=message):
        s.add_triangles(vertices, triangles)
    # A refused geometry leaves the scene as it was.
    assert s.geometry_count == 0 and s.triangle_count == 0


def test_add_triangles_int32_and_int64_indices_are_accepted():
    s = tuvcast.RaycastingScene()
    assert s.add_triangles(TRI_V, TRI_F.astype(np.int32)) == 0
    assert s.add_triangles(TRI_V, TRI_F.astype(np.int64)) == 1


def test_add_gltf_missing_file_is_file_not_found(tmp_path):
    missing = tmp_path / "missing.glb"
    with pytest.raises(FileNotFoundError, match="missing.glb: cannot read file"):
        tuvcast.RaycastingScene().add_gltf(missing)


def test_add_gltf_directory_is_is_a_directory_error(tmp_path):
    with pytest.raises(IsADirectoryError, match="is a directory"):
        tuvcast.RaycastingScene().add_gltf(tmp_path)


@pytest.mark.parametrize(
    "name, message",
    [
        ("not_gltf.gltf", "not a valid glTF 2.0 file"),
        ("truncated.glb", "not a valid glTF 2.0 file"),
        ("index_oob.gltf", "index_oob.gltf"),
        ("nan_position.gltf", "nan_position.gltf"),
        ("draco_required.gltf", "required extension KHR_draco_mesh_compression is not supported"),
    ],
)
def test_add_gltf_bad_content_is_value_error(name, message):
    s = tuvcast.RaycastingScene()
    with pytest.raises(ValueError, match=message):
        s.add_gltf(ASSETS / "broken" / name)
    assert s.geometry_count == 0


def test_add_gltf_missing_scene_index_is_value_error():
    with pytest.raises(ValueError, match="scene"):
        tuvcast.RaycastingScene().add_gltf(ASSETS / "default.glb", scene=7)


def test_unknown_method_and_accel_are_value_errors(scene):
    rays = np.array([[0.2, 0.2, 1, 0, 0, -1]], np.float32)
    with pytest.raises(ValueError, match='unknown method "nope": one of mt, '):
        scene.cast_rays(rays, method="nope")
    with pytest.raises(ValueError, match='unknown accel "fast"'):
        scene.cast_rays(rays, accel="fast")
    with pytest.raises(ValueError, match="unknown method"):
        tuvcast.RaycastingScene(method="nope")


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: tuvcast.Camera.look_at([0, 0, 1], [0, 0, 1]), "invalid argument"),
        (lambda: tuvcast.Camera.look_at([0, 0, 1], [0, 0, 0], fov_deg=180), "field of view"),
        (lambda: tuvcast.Camera.look_at([0, 0, np.nan], [0, 0, 0]), "eye must be finite"),
        (lambda: tuvcast.Camera.look_at([0, 0], [0, 0, 0]), r"eye must have shape \[3\]"),
        (lambda: tuvcast.Camera.from_matrices(np.eye(3) * [1, 1, 0], np.eye(4)), "no skew"),
        (lambda: tuvcast.Camera.from_matrices(np.eye(3) * [-1, 1, 1], np.eye(4)), "focal lengths must be positive"),
        (lambda: tuvcast.Camera.from_matrices(np.eye(3), np.zeros((4, 4))), "finite and invertible"),
        (lambda: tuvcast.RaycastingScene.create_rays_pinhole(np.eye(3), np.eye(4), 0, 4), "at least 1"),
        (lambda: tuvcast.RaycastingScene.create_rays_pinhole(0.0, [0, 0, 0], [0, 0, 1], [0, 1, 0], 4, 4), "field of view"),
    ],
)
def test_bad_cameras_are_value_errors(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_render_zero_size_is_value_error(scene):
    cam = tuvcast.Camera.look_at([0.3, 0.3, 2], [0.3, 0.3, 0])
    with pytest.raises(ValueError, match="at least 1"):
        scene.render(cam, 0, 8)


def test_create_rays_pinhole_wrong_arguments_are_type_errors():
    with pytest.raises(TypeError, match="missing height_px"):
        tuvcast.RaycastingScene.create_rays_pinhole(np.eye(3), np.eye(4), 4)
    with pytest.raises(TypeError, match="unexpected argument 'fov'"):
        tuvcast.RaycastingScene.create_rays_pinhole(fov_deg=60, fov=3)


def test_no_adapter_is_gpu_error():
    """An adapter name that matches none: the library's NoAdapter error, as tuvcast.GpuError
    (a RuntimeError), in a process of its own (the environment is read at device creation)."""
    import os
    import subprocess
    import sys

    code = (
        "import tuvcast\n"
        "try:\n"
        "    tuvcast.RaycastingScene()\n"
        "except tuvcast.GpuError as e:\n"
        "    assert isinstance(e, RuntimeError)\n"
        "    print('GpuError:', e)\n"
    )
    env = dict(os.environ, WGPU_ADAPTER_NAME="no-such-adapter-anywhere")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "GpuError: no GPU adapter found" in out.stdout, out.stdout + out.stderr
    assert "WGPU_ADAPTER_NAME=no-such-adapter-anywhere" in out.stdout


@pytest.mark.parametrize(
    "points, message",
    [
        (np.zeros(3, np.float32), r"query_points must have shape \(\.\.\., 3\), got \[3\]"),
        (np.zeros((4, 2), np.float32), r"got \[4, 2\]"),
        (np.zeros((4, 3), np.float64), "query_points must be float32, got float64"),
        (np.array([[0, 0, 0], [0, np.nan, 0]], np.float32), "point 1 is not finite"),
        (np.array([[np.inf, 0, 0]], np.float32), "point 0 is not finite"),
    ],
)
@pytest.mark.parametrize(
    "query",
    ["compute_distance", "compute_signed_distance", "compute_closest_points", "compute_occupancy"],
)
def test_point_queries_bad_input_is_value_error(scene, query, points, message):
    with pytest.raises(ValueError, match=message):
        getattr(scene, query)(points)


@pytest.mark.parametrize("query", ["test_occlusions", "count_intersections", "list_intersections"])
def test_ray_queries_bad_input_is_value_error(scene, query):
    with pytest.raises(ValueError, match="rays must be float32, got float64"):
        getattr(scene, query)(np.zeros((4, 6), np.float64))
    with pytest.raises(ValueError, match="ray 0 is not finite"):
        getattr(scene, query)(np.array([[0, 0, np.nan, 0, 0, 1]], np.float32))
    with pytest.raises(ValueError, match='unknown method "nope"'):
        getattr(scene, query)(np.zeros((1, 6), np.float32), method="nope")


def test_bad_query_arguments_are_value_errors(scene):
    rays = np.array([[0.2, 0.2, 1, 0, 0, -1]], np.float32)
    pts = np.zeros((2, 3), np.float32)
    with pytest.raises(ValueError, match="tnear and tfar must not be NaN"):
        scene.test_occlusions(rays, tnear=float("nan"))
    with pytest.raises(ValueError, match="tnear and tfar must not be NaN"):
        scene.test_occlusions(rays, tfar=float("nan"))
    for n in (0, 2, -1):
        with pytest.raises(ValueError, match=f"nsamples must be a positive odd number.*got {n}"):
            scene.compute_occupancy(pts, nsamples=n)
    with pytest.raises(ValueError, match="nsamples must be a positive odd number"):
        scene.occupancy_method(4)
    with pytest.raises(ValueError, match='unknown sign "winding"'):
        scene.compute_signed_distance(pts, sign="winding")
    with pytest.raises(ValueError, match='pass sign="occupancy"'):
        scene.compute_signed_distance(pts, nsamples=3)


def test_render_many_bad_cameras(scene):
    with pytest.raises(ValueError, match="at least one camera"):
        scene.render_many([], 8, 8)
    with pytest.raises(TypeError):
        scene.render_many([object()], 8, 8)
    cam = tuvcast.Camera.look_at([0.3, 0.3, 2], [0.3, 0.3, 0])
    with pytest.raises(ValueError, match="at least 1"):
        scene.render_many([cam, cam], 0, 8)
