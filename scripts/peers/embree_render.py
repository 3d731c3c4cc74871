#!/usr/bin/env python3
"""The numpy + Embree peer of `tuvcast render`, for `tuvcast bench cli` (issue 13).

Does what a user's script would do in place of `tuvcast render --outputs t,z,uv,ids,mask`:
reads the GLB (trimesh), makes the camera's pixel rays (the README's conventions, from the
camera JSON that `tuvcast bench cli` writes in render.json's `camera` form), casts them with
Embree (embreex), and saves the same NPY files: t.npy, z.npy (f32, H x W; +inf on a miss),
uv.npy (f32, H x W x 2; 0 on a miss), ids.npy (u32; 4294967295 on a miss), mask.npy (u8).
Rays and z are made in f64 and rounded to f32, as embree_instanced.py makes them.
`--timings FILE` writes the phases' wall times in ms (load, rays, build (Embree builds its BVH
at the first cast: one ray forces it), write), as `tuvcast render` writes its own.

Set-up: python3 -m venv target/peers && target/peers/bin/pip install embreex numpy trimesh
"""

import argparse
import json
import os
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from peer_inputs import pixel_rays, read_glb

MISS = np.uint32(0xFFFFFFFF)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene", help="the GLB")
    ap.add_argument("--camera", required=True, help="JSON: {camera: ..., image: {width, height}}")
    ap.add_argument("--out", required=True)
    ap.add_argument("--timings")
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()

    t0 = time.perf_counter()
    positions, triangles = read_glb(a.scene)
    cam = json.load(open(a.camera))
    t1 = time.perf_counter()

    origins, dirs = pixel_rays(cam)
    h, w = cam["image"]["height"], cam["image"]["width"]
    t2 = time.perf_counter()

    from embreex import rtcore_scene
    from embreex.mesh_construction import TriangleMesh

    # As benches/embree/bench_embree.py: a robust scene (watertight), committed by one ray
    # (embreex builds on the first query), then --threads contiguous parts of the rays traced
    # by as many Python threads (embreex releases the GIL while tracing).
    scene = rtcore_scene.EmbreeScene(robust=True)
    TriangleMesh(scene, positions, triangles)
    scene.run(np.zeros((1, 3), np.float32), np.array([[0, 0, 1]], np.float32), output=1)
    t_built = time.perf_counter()
    parts = np.array_split(np.arange(len(origins)), a.threads)
    with ThreadPoolExecutor(a.threads) as pool:
        runs = list(
            pool.map(lambda ix: scene.run(origins[ix[0] : ix[-1] + 1], dirs[ix[0] : ix[-1] + 1], output=1), parts)
        )
    res = {k: np.concatenate([r[k] for r in runs]) for k in ("geomID", "primID", "tfar", "u", "v")}
    t3 = time.perf_counter()

    hit = res["geomID"] != -1
    miss = ~hit
    t = res["tfar"].astype(np.float32)
    t[miss] = np.inf
    fw = np.array(cam["camera"]["cam_to_world_opencv"], dtype=np.float64)[:3, 2]
    cos = dirs[:, 0] * fw[0] + dirs[:, 1] * fw[1] + dirs[:, 2] * fw[2]
    z = (t.astype(np.float64) * cos).astype(np.float32)
    uv = np.empty((len(t), 2), np.float32)
    uv[:, 0], uv[:, 1] = res["u"], res["v"]
    uv[miss] = 0
    ids = res["primID"].astype(np.uint32)
    ids[miss] = MISS
    os.makedirs(a.out, exist_ok=True)
    for name, arr in [
        ("t", t.reshape(h, w)),
        ("z", z.reshape(h, w)),
        ("uv", uv.reshape(h, w, 2)),
        ("ids", ids.reshape(h, w)),
        ("mask", hit.astype(np.uint8).reshape(h, w)),
    ]:
        np.save(os.path.join(a.out, f"{name}.npy"), arr)
    t4 = time.perf_counter()

    if a.timings:
        ms = lambda x, y: (y - x) * 1e3  # noqa: E731
        out = {
            "load": ms(t0, t1),
            "rays": ms(t1, t2),
            "build": ms(t2, t_built),
            "cast": ms(t_built, t3),
            "write": ms(t3, t4),
        }
        json.dump(out, open(a.timings, "w"), indent=1)


if __name__ == "__main__":
    main()
