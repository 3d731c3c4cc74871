"""``compute_distance``, ``compute_signed_distance``, ``compute_closest_points`` and
``compute_occupancy`` against the Rust library's own answers (``tuvcast query --distance /
--signed-distance / --closest`` on the same scene file and points: the same ``PointQuery``,
so exact), and the columns the CLI does not write (``(u, v)``, normals) against the mesh."""

from __future__ import annotations

import numpy as np
import pytest

import tuvcast
from conftest import ASSETS, run_cli, uv_sphere, write_glb

INVALID = tuvcast.INVALID_ID
DEFAULT_LO, DEFAULT_HI = np.array([-4.0, 0.0, -4.0]), np.array([4.0, 1.64, 4.0])


def cli_points(cli, tmp, scene, points, flag, *opts):
    """``tuvcast query SCENE POINTS FLAG``: (its output, the ids beside it)."""
    np.save(tmp / "points.npy", np.ascontiguousarray(points, np.float32))
    run_cli(cli, "query", scene, tmp / "points.npy", flag, "-o", tmp / "d.npy", *opts)
    return np.load(tmp / "d.npy"), np.load(tmp / "d_ids.npy")


def box_points(n, lo, hi, seed):
    """``n`` random points in the box [lo, hi] grown by half its size on each side."""
    rng = np.random.default_rng(seed)
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    pad = (hi - lo) / 2
    return (lo - pad + rng.random((n, 3)) * (hi - lo + 2 * pad)).astype(np.float32)


@pytest.mark.parametrize("accel", ["none", "bvh", "two-level"])
def test_compute_distance_matches_cli(default_scene, cli, tmp_path, accel):
    pts = box_points(2000, DEFAULT_LO, DEFAULT_HI, seed=31)
    ans = default_scene.compute_distance(pts, accel=accel)
    ref, _ = cli_points(cli, tmp_path, ASSETS / "default.glb", pts, "--distance", "--accel", accel)
    assert ans.dtype == np.float32 and ans.shape == (2000,)
    np.testing.assert_array_equal(ans, ref)


@pytest.mark.parametrize("accel", ["bvh", "two-level"])
def test_compute_signed_distance_matches_cli(default_scene, cli, tmp_path, accel):
    pts = box_points(2000, DEFAULT_LO, DEFAULT_HI, seed=32).reshape(40, 50, 3)
    ans = default_scene.compute_signed_distance(pts, accel=accel)
    ref, _ = cli_points(
        cli, tmp_path, ASSETS / "default.glb", pts.reshape(-1, 3), "--signed-distance", "--accel", accel
    )
    assert ans.shape == (40, 50), "the points' leading shape"
    np.testing.assert_array_equal(ans.reshape(-1), ref)
    assert (ref < 0).any() and (ref > 0).any()


@pytest.mark.parametrize("accel", ["none", "bvh", "two-level"])
def test_compute_closest_points_matches_cli(default_scene, cli, tmp_path, accel):
    pts = box_points(2000, DEFAULT_LO, DEFAULT_HI, seed=33)
    ans = default_scene.compute_closest_points(pts, accel=accel)
    ref, ids = cli_points(cli, tmp_path, ASSETS / "default.glb", pts, "--closest", "--accel", accel)
    np.testing.assert_array_equal(ans["points"], ref)
    np.testing.assert_array_equal(ans["primitive_ids"], ids)
    np.testing.assert_array_equal(ans["geometry_ids"], np.zeros(len(pts), np.uint32))
    dist = default_scene.compute_distance(pts, accel=accel)
    np.testing.assert_allclose(
        np.linalg.norm(ans["points"].astype(np.float64) - pts, axis=1), dist, rtol=1e-5, atol=1e-6
    )


def test_closest_points_uv_and_normals_are_the_triangles(two_spheres, cli, tmp_path):
    """Two geometries: ids as ``add_triangles`` numbers them (the CLI's on the GLB of the same
    meshes, less each geometry's first triangle); the closest point is ``(1 - u - v) A + u B
    + v C`` of the named triangle and the normal its unit ``cross(B - A, C - A)``, to f32
    rounding of values of size 1 (1e-5)."""
    meshes, glb = two_spheres
    scene = tuvcast.RaycastingScene()
    for v, f in meshes:
        scene.add_triangles(v, f)
    pts = box_points(3000, (-1, -1, -1), (2.2, 1, 1), seed=34)
    ans = scene.compute_closest_points(pts)
    ref, ids = cli_points(cli, tmp_path, glb, pts, "--closest")
    np.testing.assert_array_equal(ans["points"], ref)
    first = np.array([0, len(meshes[0][1])], np.uint32)
    g = ans["geometry_ids"]
    assert set(np.unique(g)) == {0, 1}
    np.testing.assert_array_equal(ans["primitive_ids"] + first[g], ids)
    np.testing.assert_array_equal(ans["instance_ids"], g)
    tri = np.stack([meshes[k][0][meshes[k][1][p]] for k, p in zip(g, ans["primitive_ids"])]).astype(np.float64)
    u, v = ans["primitive_uvs"][:, :1].astype(np.float64), ans["primitive_uvs"][:, 1:].astype(np.float64)
    on = (1 - u - v) * tri[:, 0] + u * tri[:, 1] + v * tri[:, 2]
    np.testing.assert_allclose(on, ans["points"], atol=1e-5)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    np.testing.assert_allclose(ans["primitive_normals"], n, atol=1e-5)


def test_occupancy_closed_meshes_is_parity_of_the_shells(two_spheres):
    """Two closed, overlapping spheres: parity (``occupancy_method`` says so), and with
    ``watertight`` inside exactly where a point is inside one shell but not both (the
    reference: each sphere's centre and radius; every face of these UV spheres lies between
    0.96 r and r from the centre, so points in that band are left out). A point in the
    overlap crosses an even number of times: outside by parity (docs/rays.md), where the
    pseudo-normal signed distance calls it inside."""
    meshes, _ = two_spheres
    scene = tuvcast.RaycastingScene(method="watertight")
    for v, f in meshes:
        scene.add_triangles(v, f)
    assert scene.occupancy_method() == "parity" and scene.occupancy_method(5) == "parity"
    # Random points, and 20 in the overlap (a lens round the line between the centres,
    # 0.84 to 1.0 from the origin): 0.90 to 0.94 along it, within 0.01 of it.
    c1 = np.array([1.5, 0.2, -0.3])
    rng = np.random.default_rng(37)
    lens = c1 / np.linalg.norm(c1) * rng.uniform(0.90, 0.94, (20, 1)) + rng.uniform(-0.01, 0.01, (20, 3))
    pts = np.vstack([box_points(4000, (-1, -1, -1), (2.2, 1, 1), seed=35), lens.astype(np.float32)])
    r = [np.linalg.norm(pts - c, axis=1) / rad for c, rad in (((0, 0, 0), 1.0), ((1.5, 0.2, -0.3), 0.7))]
    clear = np.all([(x < 0.96) | (x > 1.0) for x in r], axis=0)
    expect = ((r[0] < 0.96) ^ (r[1] < 0.96)).astype(np.float32)
    occ = scene.compute_occupancy(pts)
    assert occ.dtype == np.float32, "Open3D's dtype"
    np.testing.assert_array_equal(occ[clear], expect[clear])
    both = clear & (r[0] < 0.96) & (r[1] < 0.96)
    assert both.sum() >= 20, "the lens points are in the overlap"
    assert np.all(scene.compute_signed_distance(pts[both]) < 0), "the pseudo-normal: inside"
    # Open3D's own sign: by occupancy.
    by_occ = scene.compute_signed_distance(pts, sign="occupancy")
    np.testing.assert_array_equal(np.abs(by_occ), scene.compute_distance(pts))
    np.testing.assert_array_equal(by_occ < 0, occ == 1)


def test_occupancy_open_mesh_is_a_vote():
    """A sphere with a hole (the cap round the +y pole removed): not closed, so a vote of
    ``nsamples`` rays; points well inside and well outside, away from the hole, are decided
    right by a vote of 5 (the geometry is the reference)."""
    v, f = uv_sphere(12, 16, 1.0, (0, 0, 0))
    open_f = f[~np.any(f == 0, axis=1)]
    scene = tuvcast.RaycastingScene(method="watertight")
    scene.add_triangles(v, open_f)
    assert scene.occupancy_method(5) == "vote"
    rng = np.random.default_rng(36)
    d = rng.normal(size=(1000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    d = d[d[:, 1] < 0.5]  # away from the hole
    r = np.where(np.arange(len(d)) % 2 == 0, 0.5, 2.0)[:, None]
    pts = (d * r).astype(np.float32)
    occ = scene.compute_occupancy(pts, nsamples=5)
    np.testing.assert_array_equal(occ, (r[:, 0] < 1).astype(np.float32))


def test_empty_scene_distances_are_inf_and_ids_invalid():
    scene = tuvcast.RaycastingScene()
    pts = np.zeros((4, 3), np.float32)
    assert np.all(np.isinf(scene.compute_distance(pts)))
    ans = scene.compute_closest_points(pts)
    assert np.all(ans["geometry_ids"] == INVALID) and np.all(ans["primitive_ids"] == INVALID)
    np.testing.assert_array_equal(scene.compute_occupancy(pts), np.zeros(4, np.float32))
