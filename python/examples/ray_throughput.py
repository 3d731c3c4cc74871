"""Throughput of ray_views.py on 1 against 2 local Ray workers (a measurement, not a test):

    python python/examples/ray_throughput.py assets/default.glb --out docs

The same views, in the same batches, on one actor and then on two, alternating, --repeat
times; the median views per second of each (from the first task to the last result: the
actors' start and upload are left out, as a long run amortises them). Writes
OUT/python_ray.json (the table of docs/python.md; `tuvcast bench tables` renders it).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
from pathlib import Path

import ray

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ray_views  # noqa: E402

import tuvcast  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene")
    ap.add_argument("--views", type=int, default=48)
    ap.add_argument("--batch", type=int, default=4)
    ap.add_argument("--width", type=int, default=320)
    ap.add_argument("--height", type=int, default=240)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", type=Path, default=None)
    a = ap.parse_args()
    here = str(Path(__file__).resolve().parent)
    # The example's folder, and the caller's own path (a tuvcast not installed but on it).
    path = os.pathsep.join(filter(None, [here, os.environ.get("PYTHONPATH")]))
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
             runtime_env={"env_vars": {"PYTHONPATH": path}})
    views = ray_views.orbit_views(a.views, [0, 0.5, 0], 6.0, 2.5)
    rates = {1: [], 2: []}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(a.repeat):
            for workers in (1, 2):
                res = ray_views.run(a.scene, views, a.batch, workers, Path(tmp) / str(workers), a.width, a.height)
                rates[workers].append(a.views / res["wall_s"])
    ray.shutdown()
    med = {w: statistics.median(r) for w, r in rates.items()}
    adapter = tuvcast.RaycastingScene().adapter_name()
    rows = [
        [str(w), f"{a.views}", f"{a.width}×{a.height}", f"{a.batch}", f"{med[w]:.1f}", f"{med[w] / med[1]:.2f}×"]
        for w in (1, 2)
    ]
    doc = {
        "_about": "Written by python/examples/ray_throughput.py; rendered into docs/python.md by `tuvcast bench tables`.",
        "adapter": adapter,
        "cpus": os.cpu_count(),
        "scene": a.scene,
        "rates": {str(w): r for w, r in rates.items()},
        "python_ray_workers": {
            "columns": ["Ray workers (actors)", "views", "image", "views per task", f"views/s (median of {a.repeat}, {adapter.split(' (')[0]}, {os.cpu_count()} cores)", "against 1 worker"],
            "align": ["---:", "---:", "---:", "---:", "---:", "---:"],
            "rows": rows,
        },
    }
    text = json.dumps(doc, indent=2, ensure_ascii=False) + "\n"
    if a.out:
        (a.out / "python_ray.json").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
