"""numpy in and out: results are Rust buffers handed to numpy (no copy), inputs are read in
place (read-only arrays work; strided views give the same answers as their copies), and the
GIL is released while the GPU works."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

import tuvcast
from conftest import aimed_rays, uv_sphere


def test_results_are_rust_buffers_moved_into_numpy(default_scene):
    ans = default_scene.cast_rays(aimed_rays(50, (-4, 0, -4), (4, 1.6, 4), seed=7))
    for name, arr in ans.items():
        # numpy does not own the memory: the Rust vector it was moved from does (a copy
        # would own its data, or be based on another ndarray).
        assert not arr.flags.owndata, name
        assert type(arr.base).__name__ == "PySliceContainer", name
        assert arr.flags.c_contiguous, name


def test_read_only_and_strided_inputs(default_scene):
    rays = aimed_rays(64, (-4, 0, -4), (4, 1.6, 4), seed=8)
    ref = default_scene.cast_rays(rays)
    ro = rays.copy()
    ro.flags.writeable = False
    np.testing.assert_array_equal(default_scene.cast_rays(ro)["t_hit"], ref["t_hit"])
    # A strided view (every other column of a wider array) and a Fortran-ordered copy.
    wide = np.zeros((64, 12), np.float32)
    wide[:, ::2] = rays
    strided = wide[:, ::2]
    assert not strided.flags.c_contiguous
    np.testing.assert_array_equal(default_scene.cast_rays(strided)["t_hit"], ref["t_hit"])
    np.testing.assert_array_equal(
        default_scene.cast_rays(np.asfortranarray(rays))["primitive_ids"], ref["primitive_ids"]
    )
    # The input is never written.
    before = rays.copy()
    default_scene.cast_rays(rays)
    np.testing.assert_array_equal(rays, before)


@pytest.mark.parametrize("query", ["cast_rays", "count_intersections", "compute_distance"])
def test_queries_release_the_gil(query):
    """While one thread runs a large query, the main thread keeps running Python. With the
    GIL held through the query, the main thread could not run a single iteration between the
    query's start and end but at the few bytecode boundaries around the call."""
    # The point query over the plain list would take minutes on lavapipe: a BVH there.
    scene = tuvcast.RaycastingScene(accel="bvh" if query == "compute_distance" else "none")
    scene.add_triangles(*uv_sphere(40, 60, 1.0, (0, 0, 0)))
    rays = aimed_rays(200_000, (-1, -1, -1), (1, 1, 1), seed=9)
    arg = rays[:, :3].copy() * 0.5 if query == "compute_distance" else rays
    run = getattr(scene, query)
    run(arg[:10])  # pipelines and upload out of the way
    window = {}

    def cast():
        window["start"] = time.perf_counter()
        run(arg)
        window["end"] = time.perf_counter()

    ticks = []
    worker = threading.Thread(target=cast)
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
    worker.join()
    inside = sum(window["start"] < t < window["end"] for t in ticks)
    assert inside > 1000, f"the main thread ran {inside} times during {query}"


def test_two_threads_share_one_scene():
    """Queries from two threads on one scene take turns (the scene's state is locked), and
    each gets its own answers."""
    scene = tuvcast.RaycastingScene()
    scene.add_triangles(*uv_sphere(12, 16, 1.0, (0, 0, 0)))
    batches = [aimed_rays(2000, (-1, -1, -1), (1, 1, 1), seed=s) for s in (10, 11)]
    ref = [scene.cast_rays(b)["t_hit"] for b in batches]
    out = [None, None]

    def run(i):
        for _ in range(3):
            out[i] = scene.cast_rays(batches[i])["t_hit"]

    threads = [threading.Thread(target=run, args=(i,)) for i in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for i in (0, 1):
        np.testing.assert_array_equal(out[i], ref[i])
