#!/usr/bin/env python3
"""The numpy + Embree peer of `tuvcast rays`, for `tuvcast bench rays` (issue 13).

Does what a user's script would do in place of `tuvcast rays SCENE RAYS.npy -o HITS.npy`: reads
the GLB (trimesh) and the rays (float32 (N, 6): ox, oy, oz, dx, dy, dz, or (N, 8) with t_min,
t_max), casts them with Embree (embreex), and writes the same files as `tuvcast rays`
(docs/rays.md): HITS.npy, float32 (N, 6): t, u, v, nx, ny, nz (miss: inf, 0, 0, 0, 0, 0; t in
units of the given direction, the normal normalize(cross(B - A, C - A)) in index order);
HITS_ids.npy, uint32 (N,), 4294967295 on a miss; and the source ids of a one-mesh,
one-primitive scene: HITS_instance_ids.npy, HITS_mesh_ids.npy, HITS_primitive_ids.npy (0 on a
hit) and HITS_primitive_triangle_ids.npy (the triangle id), each 4294967295 on a miss.
`--timings FILE` writes the phases' wall times in ms (load, build (Embree builds its BVH at the
first cast: one ray forces it), cast, write).

Set-up: python3 -m venv target/peers && target/peers/bin/pip install embreex numpy trimesh
"""

import argparse
import json
import os
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from peer_inputs import read_glb

MISS = np.uint32(0xFFFFFFFF)


def sibling(out, suffix):
    """`<stem>_<suffix>` next to `out`, as `tuvcast rays` names its files."""
    d, name = os.path.split(out)
    stem = os.path.splitext(name)[0] or "hits"
    return os.path.join(d, f"{stem}_{suffix}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene", help="the GLB")
    ap.add_argument("rays", help="float32 .npy, (N, 6) or (N, 8)")
    ap.add_argument("--out", required=True, help="HITS.npy")
    ap.add_argument("--t-min", type=float, default=0.0, help="must be 0 (embreex has no tnear)")
    ap.add_argument("--t-max", type=float, default=np.inf)
    ap.add_argument("--timings")
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()

    t0 = time.perf_counter()
    positions, triangles = read_glb(a.scene)
    rays = np.load(a.rays)
    if rays.dtype != np.float32 or rays.ndim != 2 or rays.shape[1] not in (6, 8):
        raise SystemExit(f"{a.rays}: rays must be float32 of shape (N, 6) or (N, 8)")
    origins = np.ascontiguousarray(rays[:, :3])
    dirs = np.ascontiguousarray(rays[:, 3:6])
    n = len(rays)
    t1 = time.perf_counter()

    from embreex import rtcore_scene
    from embreex.mesh_construction import TriangleMesh

    # As embree_render.py: a robust scene (watertight), committed by one ray (embreex builds
    # on the first query), then --threads contiguous parts of the rays traced by as many
    # Python threads (embreex releases the GIL while tracing).
    scene = rtcore_scene.EmbreeScene(robust=True)
    TriangleMesh(scene, positions, triangles)
    scene.run(np.zeros((1, 3), np.float32), np.array([[0, 0, 1]], np.float32), output=1)
    t_built = time.perf_counter()

    # embreex takes tfar ("dists") but no tnear: t_min must be 0, as the bench's rays have.
    t_min = rays[:, 6] if rays.shape[1] == 8 else np.full(n, a.t_min, np.float32)
    t_max = rays[:, 7] if rays.shape[1] == 8 else np.full(n, a.t_max, np.float32)
    if np.any(t_min != 0):
        raise SystemExit("embreex has no tnear: only t_min = 0 is supported")
    dists = np.ascontiguousarray(t_max, dtype=np.float32)

    def cast(ix):
        lo, hi = ix[0], ix[-1] + 1
        return scene.run(origins[lo:hi], dirs[lo:hi], dists=dists[lo:hi].copy(), output=1)

    parts = [p for p in np.array_split(np.arange(n), a.threads) if len(p)]
    with ThreadPoolExecutor(a.threads) as pool:
        runs = list(pool.map(cast, parts))
    res = {k: np.concatenate([r[k] for r in runs]) for k in ("geomID", "primID", "tfar", "u", "v", "Ng")}
    t2 = time.perf_counter()

    hit = res["geomID"] != -1
    miss = ~hit
    out = np.zeros((n, 6), np.float32)
    out[:, 0] = res["tfar"]
    out[:, 1] = res["u"]
    out[:, 2] = res["v"]
    # Embree's Ng is cross(B - A, C - A), unnormalised (checked on one triangle).
    ng = res["Ng"].astype(np.float32)
    out[:, 3:6] = ng / np.maximum(np.linalg.norm(ng, axis=1, keepdims=True), np.float32(1e-30))
    out[miss] = 0
    out[miss, 0] = np.inf
    ids = res["primID"].astype(np.uint32)
    ids[miss] = MISS
    zero = np.where(hit, np.uint32(0), MISS).astype(np.uint32)
    os.makedirs(os.path.dirname(a.out) or ".", exist_ok=True)
    np.save(a.out, out)
    for suffix, arr in [
        ("ids.npy", ids),
        ("instance_ids.npy", zero),
        ("mesh_ids.npy", zero),
        ("primitive_ids.npy", zero),
        ("primitive_triangle_ids.npy", ids),
    ]:
        np.save(sibling(a.out, suffix), arr)
    t3 = time.perf_counter()
    print(f"rays: {n}, hits: {int(hit.sum())}, misses: {int(miss.sum())}")

    if a.timings:
        ms = lambda x, y: (y - x) * 1e3  # noqa: E731
        t = {"load": ms(t0, t1), "build": ms(t1, t_built), "cast": ms(t_built, t2), "write": ms(t2, t3)}
        json.dump(t, open(a.timings, "w"), indent=1)


if __name__ == "__main__":
    main()
