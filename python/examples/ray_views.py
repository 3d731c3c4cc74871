"""Many views of one scene with Ray: one task per batch of views, each worker an actor that
holds its own ``tuvcast.RaycastingScene`` (loaded and uploaded once) and renders each batch in
one call (``render_many``), results written as NPY.

    python python/examples/ray_views.py assets/default.glb --views 64 --batch 8 --workers 2 \
        --out /tmp/views

Each batch writes ``batch_NNNNN_t.npy`` (float32, B x H x W: ray t), ``_z.npy`` (camera
depth), ``_ids.npy`` (uint32: primitive ids) and ``_geometry_ids.npy``, and the run writes
``views.json`` (the cameras, by batch). On a cluster, start Ray there (``ray start`` on each
machine, or a cluster launcher) and pass ``--address auto --gpus-per-worker 1``: each actor
then claims one GPU. wgpu picks the actor's adapter (``WGPU_ADAPTER_NAME``, ``WGPU_BACKEND``);
with one GPU per machine that is the actor's GPU (several per machine: see docs/python.md).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np
import ray
from ray.util import ActorPool

import tuvcast


def orbit_views(n: int, center, radius: float, height: float, fov_deg: float = 45.0) -> list[dict]:
    """``n`` look-at cameras on a circle around ``center`` (plain data: they travel to the
    workers as task arguments)."""
    c = np.asarray(center, np.float64)
    views = []
    for i in range(n):
        a = 2 * math.pi * i / n
        eye = c + [radius * math.cos(a), height, radius * math.sin(a)]
        views.append({"eye": eye.tolist(), "center": c.tolist(), "up": [0, 1, 0], "fov_deg": fov_deg})
    return views


def cameras(views: list[dict]) -> list["tuvcast.Camera"]:
    """The cameras of ``views`` (the plain data the tasks carry)."""
    return [tuvcast.Camera.look_at(v["eye"], v["center"], v["up"], v["fov_deg"]) for v in views]


def render_views(scene: "tuvcast.RaycastingScene", views: list[dict], width: int, height: int) -> dict:
    """The views rendered in one call (``render_many``: one scene binding, the views
    submitted together and read back in one copy per target), stacked: t, z, primitive ids
    and geometry ids, B x H x W."""
    img = scene.render_many(cameras(views), width, height)
    return {
        "t": img["t_hit"],
        "z": img["z"],
        "ids": img["primitive_ids"],
        "geometry_ids": img["geometry_ids"],
    }


@ray.remote
class ViewWorker:
    """Holds one scene on its own device; renders the batches it is given."""

    def __init__(self, scene_path: str, method: str, accel: str):
        self.scene = tuvcast.RaycastingScene(method=method, accel=accel)
        self.scene.add_gltf(scene_path)

    def adapter(self) -> str:
        return self.scene.adapter_name()

    def render_batch(self, batch: int, views: list[dict], width: int, height: int, out: str) -> dict:
        start = time.perf_counter()
        arrays = render_views(self.scene, views, width, height)
        for name, arr in arrays.items():
            np.save(Path(out) / f"batch_{batch:05d}_{name}.npy", arr)
        return {"batch": batch, "views": len(views), "seconds": time.perf_counter() - start}


def run(
    scene_path: str,
    views: list[dict],
    batch: int,
    workers: int,
    out: Path,
    width: int,
    height: int,
    method: str = "mt",
    accel: str = "auto",
    gpus_per_worker: float = 0,
) -> dict:
    """Renders ``views`` in batches of ``batch`` on ``workers`` actors (Ray must be started).
    Returns the per-batch reports and the wall time from the first task to the last result
    (the actors' start and scene upload are before it, as a long run amortises them)."""
    out.mkdir(parents=True, exist_ok=True)
    batches = [views[i : i + batch] for i in range(0, len(views), batch)]
    (out / "views.json").write_text(json.dumps({"width": width, "height": height, "batches": batches}))
    actors = [
        ViewWorker.options(num_cpus=1, num_gpus=gpus_per_worker).remote(str(scene_path), method, accel)  # type: ignore[attr-defined]
        for _ in range(workers)
    ]
    adapters = ray.get([a.adapter.remote() for a in actors])
    pool = ActorPool(actors)
    start = time.perf_counter()
    reports = list(
        pool.map_unordered(
            lambda a, job: a.render_batch.remote(job[0], job[1], width, height, str(out)),
            list(enumerate(batches)),
        )
    )
    wall = time.perf_counter() - start
    for a in actors:
        ray.kill(a)
    return {"reports": sorted(reports, key=lambda r: r["batch"]), "wall_s": wall, "adapters": adapters}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene")
    ap.add_argument("--views", type=int, default=64)
    ap.add_argument("--batch", type=int, default=8)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--width", type=int, default=256)
    ap.add_argument("--height", type=int, default=192)
    ap.add_argument("--radius", type=float, default=6.0)
    ap.add_argument("--out", type=Path, default=Path("views"))
    ap.add_argument("--address", default=None, help="a running Ray cluster ('auto'); default: a local one")
    ap.add_argument("--gpus-per-worker", type=float, default=0)
    ap.add_argument("--method", default="mt")
    ap.add_argument("--accel", default="auto")
    a = ap.parse_args()
    if a.address:
        ray.init(address=a.address)
    else:
        ray.init(num_cpus=max(a.workers, 1), include_dashboard=False)
    views = orbit_views(a.views, [0, 0.5, 0], a.radius, 2.5)
    res = run(a.scene, views, a.batch, a.workers, a.out, a.width, a.height, a.method, a.accel, a.gpus_per_worker)
    print(f"{a.views} views in {res['wall_s']:.2f} s on {a.workers} workers ({a.views / res['wall_s']:.1f} views/s); adapters: {sorted(set(res['adapters']))}")
    ray.shutdown()


if __name__ == "__main__":
    main()
