#!/usr/bin/env python3
"""The Open3D peer of tuvcast's all-hits queries, for `tuvcast bench hits` (issue 14).

Reads the GLB (trimesh, scripts/peers/peer_inputs.py), rays (float32 (N, 6): ox, oy, oz, dx, dy,
dz; t in (0, inf)) and points (float32 (P, 3)), builds an Open3D RaycastingScene (Embree inside)
and runs `test_occlusions`, `count_intersections`, `list_intersections` and
`compute_occupancy(nsamples)`, each `--repeat` times (the median wall time is reported). Writes
into OUT_DIR: occluded.npy (uint8 N), counts.npy (uint32 N), list_offsets.npy (uint32 N + 1),
list_t.npy (float32 M), list_ids.npy (uint32 M, sorted per ray by (t, id), as tuvcast's), and
occupancy.npy (uint8 P), with --edge-rays edge_counts.npy (uint32 K), and timings.json (ms per query, Open3D's version, threads).

Set-up: target/peers/bin/pip install open3d numpy trimesh (on Debian, open3d also needs
libusb-1.0-0).
"""

import argparse
import json
import os
import time

import numpy as np

from peer_inputs import read_glb


def timed(f, repeat):
    """f's result and the median of `repeat` wall times in ms."""
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        times.append((time.perf_counter() - t0) * 1e3)
    times.sort()
    return out, times[len(times) // 2]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene")
    ap.add_argument("rays")
    ap.add_argument("points")
    ap.add_argument("out_dir")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--nsamples", type=int, default=1)
    ap.add_argument(
        "--edge-rays",
        help="more rays (float32 (K, 6)), aimed through vertices and edges: their counts go "
        "to edge_counts.npy (untimed)",
    )
    a = ap.parse_args()

    import open3d as o3d

    pos, tri = read_glb(a.scene)
    rays = np.load(a.rays).astype(np.float32)
    pts = np.load(a.points).astype(np.float32)
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor(pos), o3d.core.Tensor(tri.astype(np.uint32)))
    r = o3d.core.Tensor(rays)
    p = o3d.core.Tensor(pts)
    # Embree builds its BVH at the first query: one ray forces it, outside the timings.
    scene.count_intersections(o3d.core.Tensor(rays[:1]))

    occ, t_occ = timed(lambda: scene.test_occlusions(r).numpy(), a.repeat)
    cnt, t_cnt = timed(lambda: scene.count_intersections(r).numpy(), a.repeat)
    lst, t_lst = timed(lambda: scene.list_intersections(r), a.repeat)
    inside, t_in = timed(
        lambda: scene.compute_occupancy(p, nsamples=a.nsamples).numpy(), a.repeat
    )

    offsets = lst["ray_splits"].numpy().astype(np.uint32)
    t_hit = lst["t_hit"].numpy().astype(np.float32)
    ids = lst["primitive_ids"].numpy().astype(np.uint32)
    # Per ray by (t, id), the order tuvcast's lists have.
    order = np.lexsort((ids, t_hit, np.repeat(np.arange(len(rays)), np.diff(offsets))))
    os.makedirs(a.out_dir, exist_ok=True)
    save = lambda name, v: np.save(os.path.join(a.out_dir, name), v)
    save("occluded.npy", occ.astype(np.uint8))
    save("counts.npy", cnt.astype(np.uint32))
    save("list_offsets.npy", offsets)
    save("list_t.npy", t_hit[order])
    save("list_ids.npy", ids[order])
    save("occupancy.npy", (inside > 0.5).astype(np.uint8))
    if a.edge_rays:
        e = o3d.core.Tensor(np.load(a.edge_rays).astype(np.float32))
        save("edge_counts.npy", scene.count_intersections(e).numpy().astype(np.uint32))
    with open(os.path.join(a.out_dir, "timings.json"), "w") as f:
        json.dump(
            {
                "open3d": o3d.__version__,
                "any_ms": t_occ,
                "count_ms": t_cnt,
                "list_ms": t_lst,
                "occupancy_ms": t_in,
                "threads": os.cpu_count(),
            },
            f,
        )


if __name__ == "__main__":
    main()
