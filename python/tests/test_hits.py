"""``test_occlusions``, ``count_intersections`` and ``list_intersections`` against the Rust
library's own answers: ``tuvcast rays --any / --count / --list`` on the same scene file and
rays. Same method, accel and adapter, the same ``HitCaster`` calls: every comparison is exact.
Plus one exact reference: rays through vertices of a closed mesh cross it twice with the
watertight method."""

from __future__ import annotations

import numpy as np
import pytest

import tuvcast
from conftest import ASSETS, aimed_rays, run_cli, uv_sphere, write_glb

INVALID = tuvcast.INVALID_ID
DEFAULT_LO, DEFAULT_HI = (-4.0, 0.0, -4.0), (4.0, 1.64, 4.0)


def cli_query(cli, tmp, scene, rays, flag, *opts):
    """``tuvcast rays SCENE RAYS --any|--count|--list``: the main output, and for ``--list``
    its sibling files by name."""
    np.save(tmp / "rays.npy", np.ascontiguousarray(rays, np.float32))
    out = tmp / "q.npy"
    run_cli(cli, "rays", scene, tmp / "rays.npy", flag, "-o", out, *opts)
    if flag != "--list":
        return np.load(out)
    return {
        "offsets": np.load(out),
        "t": np.load(tmp / "q_t.npy"),
        "uv": np.load(tmp / "q_uv.npy"),
        "ids": np.load(tmp / "q_ids.npy"),
        "instance_ids": np.load(tmp / "q_instance_ids.npy"),
    }


def with_range(rays: np.ndarray, t_min: float, t_max: float) -> np.ndarray:
    """``(N, 6)`` rays as ``(N, 8)`` with one t range, for the CLI."""
    n = len(rays)
    return np.hstack([rays, np.full((n, 1), t_min), np.full((n, 1), t_max)]).astype(np.float32)


@pytest.mark.parametrize("accel", ["none", "bvh", "two-level"])
def test_test_occlusions_matches_cli_any(default_scene, cli, tmp_path, accel):
    rays = aimed_rays(3000, DEFAULT_LO, DEFAULT_HI, seed=21)
    ans = default_scene.test_occlusions(rays, accel=accel)
    ref = cli_query(cli, tmp_path, ASSETS / "default.glb", rays, "--any", "--accel", accel)
    assert ans.dtype == np.bool_ and ans.shape == (3000,)
    assert 0.3 < ref.mean() < 1.0, "the rays should both hit and miss"
    np.testing.assert_array_equal(ans, ref == 1)


def test_test_occlusions_tnear_tfar_are_the_cli_t_range(default_scene, cli, tmp_path):
    """Open3D's ``tnear`` and ``tfar`` on ``(N, 6)`` rays are the ``(N, 8)`` rays' range; on
    ``(N, 8)`` rays they narrow each ray's own range."""
    rays = aimed_rays(2000, DEFAULT_LO, DEFAULT_HI, seed=22)
    ans = default_scene.test_occlusions(rays, tnear=0.3, tfar=0.9)
    ref = cli_query(cli, tmp_path, ASSETS / "default.glb", with_range(rays, 0.3, 0.9), "--any")
    assert 0.05 < ref.mean() < 0.95, "the range should cut some hits"
    np.testing.assert_array_equal(ans, ref == 1)
    narrowed = default_scene.test_occlusions(with_range(rays, 0.0, 0.9), tnear=0.3, tfar=2.0)
    np.testing.assert_array_equal(narrowed, ref == 1)


@pytest.mark.parametrize("method", ["mt", "watertight"])
@pytest.mark.parametrize("accel", ["none", "bvh"])
def test_count_intersections_matches_cli_count(default_scene, cli, tmp_path, method, accel):
    rays = aimed_rays(3000, DEFAULT_LO, DEFAULT_HI, seed=23).reshape(50, 60, 6)
    ans = default_scene.count_intersections(rays, method=method, accel=accel)
    ref = cli_query(
        cli, tmp_path, ASSETS / "default.glb", rays.reshape(-1, 6), "--count",
        "--method", method, "--accel", accel,
    )
    assert ans.dtype == np.int32 and ans.shape == (50, 60), "Open3D's dtype, the rays' shape"
    assert ref.max() >= 2, "some rays should cross more than once"
    np.testing.assert_array_equal(ans.reshape(-1), ref.astype(np.int32))


def test_test_occlusions_is_count_positive(default_scene):
    """The same acceptance rule for both (docs/rays.md): ``any == (count > 0)``."""
    rays = aimed_rays(2000, DEFAULT_LO, DEFAULT_HI, seed=24)
    np.testing.assert_array_equal(
        default_scene.test_occlusions(rays), default_scene.count_intersections(rays) > 0
    )


@pytest.mark.parametrize("accel", ["none", "bvh", "two-level"])
def test_list_intersections_matches_cli_list(default_scene, cli, tmp_path, accel):
    rays = aimed_rays(2000, DEFAULT_LO, DEFAULT_HI, seed=25)
    ans = default_scene.list_intersections(rays, accel=accel)
    ref = cli_query(cli, tmp_path, ASSETS / "default.glb", rays, "--list", "--accel", accel)
    m = len(ref["t"])
    assert m > len(rays) // 2
    np.testing.assert_array_equal(ans["ray_splits"], ref["offsets"])
    np.testing.assert_array_equal(ans["t_hit"], ref["t"])
    np.testing.assert_array_equal(ans["primitive_uvs"], ref["uv"])
    np.testing.assert_array_equal(ans["primitive_ids"], ref["ids"])
    np.testing.assert_array_equal(ans["instance_ids"], ref["instance_ids"])
    np.testing.assert_array_equal(ans["geometry_ids"], np.zeros(m, np.uint32))
    # Open3D's ray_ids: ray r repeated for each of its hits.
    np.testing.assert_array_equal(ans["ray_ids"], np.repeat(np.arange(len(rays)), np.diff(ref["offsets"])))
    for k in ("ray_splits", "ray_ids", "geometry_ids", "primitive_ids", "instance_ids"):
        assert ans[k].dtype == np.uint32, k
    assert ans["t_hit"].dtype == np.float32 and ans["primitive_uvs"].shape == (m, 2)


def test_list_intersections_two_geometries_matches_cli(two_spheres, cli, tmp_path):
    """Geometry ids are the ``add_triangles`` calls' (the GLB's instance ids); primitive ids
    count within each; the leading shape is flattened, as Open3D's ``ray_ids``."""
    meshes, glb = two_spheres
    scene = tuvcast.RaycastingScene(method="watertight")
    for v, f in meshes:
        scene.add_triangles(v, f)
    rays = aimed_rays(2400, (-1, -1, -1), (2.2, 1, 1), seed=26)
    ans = scene.list_intersections(rays.reshape(40, 60, 6))
    ref = cli_query(cli, tmp_path, glb, rays, "--list", "--method", "watertight")
    first = np.array([0, len(meshes[0][1])], np.uint32)
    np.testing.assert_array_equal(ans["ray_splits"], ref["offsets"])
    np.testing.assert_array_equal(ans["geometry_ids"], ref["instance_ids"])
    assert set(np.unique(ans["geometry_ids"])) == {0, 1}
    np.testing.assert_array_equal(ans["primitive_ids"], ref["ids"] - first[ref["instance_ids"]])
    counts = scene.count_intersections(rays)
    np.testing.assert_array_equal(np.diff(ans["ray_splits"]), counts)
    # Each ray's hits in t order (ties by id).
    for r in range(0, len(rays), 97):
        t = ans["t_hit"][ans["ray_splits"][r] : ans["ray_splits"][r + 1]]
        assert np.all(np.diff(t) >= 0)


def test_watertight_counts_each_crossing_once_through_vertices():
    """Rays from outside through the centre of a closed, convex UV sphere and each of its
    vertices cross its surface exactly twice: with ``watertight`` each crossing through a
    shared vertex is reported by exactly one triangle there (an exact reference, the
    geometry's; the rays are aimed in f64 at the f32 vertices, so they pass within rounding
    of them)."""
    v, f = uv_sphere(12, 16, 1.0, (0, 0, 0))
    scene = tuvcast.RaycastingScene(method="watertight", accel="bvh")
    scene.add_triangles(v, f)
    d = v.astype(np.float64)
    origins = d * 3.0 + np.array([1e-3, 0, 0])  # not through the centre exactly
    rays = np.hstack([origins, d - origins]).astype(np.float32)
    counts = scene.count_intersections(rays)
    np.testing.assert_array_equal(counts, np.full(len(v), 2, np.int32))
    assert np.all(scene.test_occlusions(rays))
