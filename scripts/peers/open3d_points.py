"""Open3D's RaycastingScene point queries (Embree inside) on a GLB and an (N, 3) float32 NPY of
points, for `tuvcast bench points` (outside CI): compute_distance, compute_signed_distance and
compute_closest_points, each timed in-process (the scene build excluded) as the median of
--repeat runs after one warm-up, and their answers written next to --out for the bench to
compare with tuvcast's:

  OUT_distance.npy, OUT_signed.npy (float32 N), OUT_closest.npy (float32 N x 3),
  OUT_ids.npy (uint32 N: compute_closest_points' primitive_ids), OUT_timings.json.

The mesh is the GLB's triangles as peer_inputs.read_glb reads them (one world-space mesh,
triangle i the file's triangle i), so ids compare directly."""

import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from peer_inputs import read_glb  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("glb")
    ap.add_argument("points")
    ap.add_argument("--out", required=True, help="output stem (OUT_distance.npy, ...)")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()

    import open3d as o3d

    pos, tris = read_glb(a.glb)
    pts = np.load(a.points).astype(np.float32)
    scene = o3d.t.geometry.RaycastingScene()
    mesh = o3d.t.geometry.TriangleMesh()
    mesh.vertex.positions = o3d.core.Tensor(pos)
    mesh.triangle.indices = o3d.core.Tensor(tris)
    scene.add_triangles(mesh)
    q = o3d.core.Tensor(pts)

    def timed(f):
        out = f()  # warm-up (and the BVH build on first use)
        ms = []
        for _ in range(a.repeat):
            t0 = time.perf_counter()
            out = f()
            ms.append((time.perf_counter() - t0) * 1e3)
        return out, float(np.median(ms)), ms

    d, d_ms, d_runs = timed(lambda: scene.compute_distance(q).numpy())
    s, s_ms, s_runs = timed(lambda: scene.compute_signed_distance(q).numpy())
    c, c_ms, c_runs = timed(lambda: scene.compute_closest_points(q))
    np.save(a.out + "_distance.npy", d.astype(np.float32))
    np.save(a.out + "_signed.npy", s.astype(np.float32))
    np.save(a.out + "_closest.npy", c["points"].numpy().astype(np.float32))
    np.save(a.out + "_ids.npy", c["primitive_ids"].numpy().astype(np.uint32))
    with open(a.out + "_timings.json", "w") as f:
        json.dump(
            {
                "open3d": o3d.__version__,
                "points": int(len(pts)),
                "triangles": int(len(tris)),
                "distance_ms": d_ms,
                "signed_ms": s_ms,
                "closest_ms": c_ms,
                "runs_ms": {"distance": d_runs, "signed": s_runs, "closest": c_runs},
            },
            f,
            indent=1,
        )


if __name__ == "__main__":
    main()
