"""``cast_rays`` against the Rust library's own answers: the CLI ``tuvcast rays`` on the same
scene file and the same rays. Same method, same accel, same adapter: the answers are the same
bits (the package calls the same ``Renderer::cast_rays``), so every comparison is exact."""

from __future__ import annotations

import numpy as np
import pytest

import tuvcast
from conftest import ASSETS, aimed_rays, cli_rays

INVALID = tuvcast.INVALID_ID
DEFAULT_LO, DEFAULT_HI = (-4.0, 0.0, -4.0), (4.0, 1.64, 4.0)


def assert_same_as_cli(ans: dict, ref: dict, geometry_of, primitive_of) -> None:
    np.testing.assert_array_equal(ans["t_hit"], ref["t"])
    np.testing.assert_array_equal(ans["primitive_uvs"], ref["uv"])
    np.testing.assert_array_equal(ans["primitive_normals"], ref["normal"])
    np.testing.assert_array_equal(ans["instance_ids"], ref["instance_ids"])
    np.testing.assert_array_equal(ans["geometry_ids"], geometry_of(ref))
    np.testing.assert_array_equal(ans["primitive_ids"], primitive_of(ref))


@pytest.mark.parametrize("accel", ["none", "bvh", "two-level"])
def test_cast_rays_gltf_method_mt_matches_cli(default_scene, cli, tmp_path, accel):
    rays = aimed_rays(3000, DEFAULT_LO, DEFAULT_HI, seed=1)
    ans = default_scene.cast_rays(rays, accel=accel)
    ref = cli_rays(cli, tmp_path, ASSETS / "default.glb", rays, "--accel", accel)
    hit = ref["ids"] != INVALID
    assert 0.3 < hit.mean() < 1.0, "the rays should both hit and miss"
    assert_same_as_cli(
        ans, ref, lambda r: np.where(hit, 0, INVALID), lambda r: r["ids"]
    )
    assert np.all(np.isinf(ans["t_hit"][~hit]))


@pytest.mark.parametrize("method", ["watertight", "mt97-cull", "baldwin-weber"])
def test_cast_rays_gltf_accel_bvh_method_argument_matches_cli(default_scene, cli, tmp_path, method):
    rays = aimed_rays(1000, DEFAULT_LO, DEFAULT_HI, seed=2)
    ans = default_scene.cast_rays(rays, method=method, accel="bvh")
    ref = cli_rays(cli, tmp_path, ASSETS / "default.glb", rays, "--method", method, "--accel", "bvh")
    hit = ref["ids"] != INVALID
    assert_same_as_cli(ans, ref, lambda r: np.where(hit, 0, INVALID), lambda r: r["ids"])


def test_add_triangles_two_geometries_accel_auto_matches_cli(two_spheres, cli, tmp_path):
    """Two ``add_triangles`` calls against the CLI on a GLB of the same two meshes: geometry
    ids are the CLI's instance ids, primitive ids its triangle ids less each geometry's first."""
    meshes, glb = two_spheres
    scene = tuvcast.RaycastingScene()
    assert [scene.add_triangles(v, f) for v, f in meshes] == [0, 1]
    assert scene.triangle_count == sum(len(f) for _, f in meshes)
    rays = aimed_rays(4000, (-1, -1, -1), (2.2, 1, 1), seed=3)
    ans = scene.cast_rays(rays)
    ref = cli_rays(cli, tmp_path, glb, rays)
    first = np.array([0, len(meshes[0][1])], np.uint32)
    hit = ref["ids"] != INVALID
    assert set(np.unique(ref["instance_ids"][hit])) == {0, 1}
    assert_same_as_cli(
        ans,
        ref,
        lambda r: r["instance_ids"],
        lambda r: np.where(hit, r["ids"] - first[np.minimum(r["instance_ids"], 1)], INVALID),
    )


def test_cast_rays_leading_shape_and_t_range_columns(default_scene, cli, tmp_path):
    """(4, 25, 6) rays give (4, 25) answers equal to the flat cast; (N, 8) rays carry their
    own t range, as the CLI reads them."""
    rays = aimed_rays(100, DEFAULT_LO, DEFAULT_HI, seed=4)
    flat = default_scene.cast_rays(rays)
    shaped = default_scene.cast_rays(rays.reshape(4, 25, 6))
    for k, v in flat.items():
        assert shaped[k].shape == (4, 25) + v.shape[1:], k
        np.testing.assert_array_equal(shaped[k].reshape(v.shape), v)
    t = flat["t_hit"]
    t_max = np.where(np.isfinite(t), t * 0.999, np.inf).astype(np.float32)
    ranged = np.hstack([rays, np.zeros((100, 1), np.float32), t_max[:, None]])
    ans = default_scene.cast_rays(ranged)
    ref = cli_rays(cli, tmp_path, ASSETS / "default.glb", ranged)
    np.testing.assert_array_equal(ans["t_hit"], ref["t"])
    np.testing.assert_array_equal(ans["primitive_ids"], ref["ids"])
    # Every nearest hit was cut off, so what is left is farther (or a miss).
    assert np.all(~(ans["t_hit"] < t))


def test_cast_rays_zero_direction_is_a_miss(default_scene):
    rays = np.array([[0, 5, 0, 0, 0, 0], [0, 5, 0, 0, -1, 0]], np.float32)
    ans = default_scene.cast_rays(rays)
    assert ans["primitive_ids"][0] == INVALID and np.isinf(ans["t_hit"][0])
    assert ans["primitive_ids"][1] != INVALID


def test_empty_scene_misses_every_ray():
    scene = tuvcast.RaycastingScene()
    ans = scene.cast_rays(aimed_rays(10, (0, 0, 0), (1, 1, 1), seed=5))
    assert np.all(np.isinf(ans["t_hit"]))
    assert np.all(ans["geometry_ids"] == INVALID)


def test_add_gltf_scene_argument_picks_that_scene(cli, tmp_path):
    """assets/multi_scene.gltf's scenes one by one, against the CLI's ``--scene``."""
    path = ASSETS / "multi_scene.gltf"
    rays = aimed_rays(500, (-2, -2, -2), (2, 2, 2), seed=6)
    for index in (0, 1):
        scene = tuvcast.RaycastingScene()
        scene.add_gltf(path, scene=index)
        ans = scene.cast_rays(rays)
        ref = cli_rays(cli, tmp_path, path, rays, "--scene", index)
        assert np.any(ref["ids"] != INVALID), f"scene {index}: no ray hits"
        np.testing.assert_array_equal(ans["t_hit"], ref["t"])
        np.testing.assert_array_equal(ans["primitive_ids"], ref["ids"])


class _Tensor:
    def __init__(self, a):
        self._a = a

    def numpy(self):
        return self._a


class _Mesh:
    """The two attributes of an ``open3d.t.geometry.TriangleMesh`` that ``add_triangles``
    reads (Open3D is not a test dependency)."""

    def __init__(self, v, f):
        self.vertex = type("V", (), {"positions": _Tensor(v)})()
        self.triangle = type("T", (), {"indices": _Tensor(f.astype(np.int64))})()


def test_open3d_call_forms_run_unchanged(two_spheres):
    """Open3D's positional ``nthreads``, its mesh overload of ``add_triangles`` and its
    keyword names give what the plain calls give."""
    (v, f), _ = two_spheres[0][0], None
    plain = tuvcast.RaycastingScene()
    plain.add_triangles(v, f)
    o3d_style = tuvcast.RaycastingScene(4)
    assert o3d_style.add_triangles(_Mesh(v, f)) == 0
    assert o3d_style.add_triangles(vertex_positions=v, triangle_indices=f) == 1
    rays = aimed_rays(300, (-1, -1, -1), (1, 1, 1), seed=12)
    a, b = plain.cast_rays(rays), o3d_style.cast_rays(rays, 4)
    np.testing.assert_array_equal(a["t_hit"], b["t_hit"])
    np.testing.assert_array_equal(a["primitive_ids"], b["primitive_ids"])
    with pytest.raises(TypeError, match="TriangleMesh"):
        o3d_style.add_triangles(v)


def test_add_gltf_after_add_triangles_offsets_geometry_and_instance_ids(cli, tmp_path):
    """A mesh far away, then assets/transforms.gltf (several nodes): the glTF's hits are the
    CLI's on that file alone, with geometry id 1 and instance ids shifted by the one instance
    before it."""
    import json

    from conftest import run_cli

    path = ASSETS / "transforms.gltf"
    info = json.loads(run_cli(cli, "info", path, "--json"))
    lo, hi = np.array(info["bounds_min"]), np.array(info["bounds_max"])
    far = (hi - lo).max() * 1000
    scene = tuvcast.RaycastingScene()
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32) + np.float32(far)
    assert scene.add_triangles(v, np.array([[0, 1, 2]], np.uint32)) == 0
    assert scene.add_gltf(path) == 1
    rays = aimed_rays(2000, lo, hi, seed=13)
    ans = scene.cast_rays(rays)
    ref = cli_rays(cli, tmp_path, path, rays)
    hit = ref["ids"] != INVALID
    assert hit.any() and len(np.unique(ref["instance_ids"][hit])) > 1
    np.testing.assert_array_equal(ans["t_hit"], ref["t"])
    np.testing.assert_array_equal(ans["primitive_ids"], ref["ids"])
    np.testing.assert_array_equal(ans["geometry_ids"], np.where(hit, 1, INVALID))
    np.testing.assert_array_equal(ans["instance_ids"], np.where(hit, ref["instance_ids"] + 1, INVALID))
