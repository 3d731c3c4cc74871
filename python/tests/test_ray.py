"""The Ray example (python/examples/ray_views.py) on a local Ray instance of two CPUs: two
actors, each holding its scene, render batches of views as tasks and write them as NPY; the
files (each batch rendered in one render_many call) hold what the same views give rendered
one by one in this process (same adapter, same bits)."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest

import ray  # noqa: E402  (a test dependency: scripts/lib/python.sh installs it)

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
sys.path.insert(0, str(EXAMPLES))
import ray_views  # noqa: E402

import tuvcast  # noqa: E402
from conftest import ASSETS  # noqa: E402


@pytest.fixture(scope="module")
def local_ray():
    # The workers import the actor's module (ray_views) as this process does.
    ray.init(
        num_cpus=2,
        include_dashboard=False,
        log_to_driver=False,
        # The example's folder, and the caller's own path (a tuvcast not installed but on it).
        runtime_env={"env_vars": {"PYTHONPATH": os.pathsep.join(filter(None, [str(EXAMPLES), os.environ.get("PYTHONPATH")]))}},
    )
    yield
    ray.shutdown()


def test_ray_two_actors_write_batches_equal_to_in_process_renders(local_ray, tmp_path, default_scene):
    views = ray_views.orbit_views(6, [0, 0.5, 0], 6.0, 2.5)
    res = ray_views.run(str(ASSETS / "default.glb"), views, batch=2, workers=2, out=tmp_path, width=24, height=16)
    assert [r["batch"] for r in res["reports"]] == [0, 1, 2]
    assert json.loads((tmp_path / "views.json").read_text())["batches"][1] == views[2:4]
    for b in range(3):
        # One render per view, in this process: the batch's one render_many call gives the same.
        one = [default_scene.render(c, 24, 16) for c in ray_views.cameras(views[2 * b : 2 * b + 2])]
        keys = {"t": "t_hit", "z": "z", "ids": "primitive_ids", "geometry_ids": "geometry_ids"}
        ref = {name: np.stack([o[k] for o in one]) for name, k in keys.items()}
        for name, arr in ref.items():
            got = np.load(tmp_path / f"batch_{b:05d}_{name}.npy")
            assert got.shape == (2, 16, 24), name
            np.testing.assert_array_equal(got, arr)
        assert np.any(ref["ids"] != tuvcast.INVALID_ID)
