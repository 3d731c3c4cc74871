#!/usr/bin/env python3
"""The numpy + Embree peer of `tuvcast render`, for `tuvcast bench cli` (issue 13).

Does what a user's script would do in place of `tuvcast render --outputs t,z,uv,ids,mask`:
reads the GLB (trimesh), makes the camera's pixel rays (the README's conventions, from the
camera JSON that `tuvcast bench cli` writes in render.json's `camera` form), casts them with
Embree (embreex), and saves the same NPY files: t.npy, z.npy (f32, H x W; +inf on a miss),
uv.npy (f32, H x W x 2; 0 on a miss), ids.npy (u32; 4294967295 on a miss), mask.npy (u8).
`--timings FILE` writes the phases' wall times in ms (load, rays, cast (Embree builds its BVH
at the first cast, so the build is in it), write), as `tuvcast render` writes its own.

Set-up: python3 -m venv target/peers && target/peers/bin/pip install embreex numpy trimesh
"""

import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from embree_instanced import pixel_rays  # noqa: E402  (the one place rays are made)

MISS = np.uint32(0xFFFFFFFF)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene", help="the GLB")
    ap.add_argument("--camera", required=True, help="JSON: {camera: ..., image: {width, height}}")
    ap.add_argument("--out", required=True)
    ap.add_argument("--timings")
    a = ap.parse_args()

    t0 = time.perf_counter()
    import trimesh

    mesh = trimesh.load(a.scene, force="scene", process=False).to_geometry()
    positions = np.ascontiguousarray(mesh.vertices, dtype=np.float32)
    triangles = np.ascontiguousarray(mesh.faces, dtype=np.int32)
    cam = json.load(open(a.camera))
    t1 = time.perf_counter()

    origins, dirs = pixel_rays(cam)
    h, w = cam["image"]["height"], cam["image"]["width"]
    t2 = time.perf_counter()

    from embreex import rtcore_scene
    from embreex.mesh_construction import TriangleMesh

    scene = rtcore_scene.EmbreeScene()
    TriangleMesh(scene, positions, triangles)
    res = scene.run(origins, dirs, output=1)
    t3 = time.perf_counter()

    hit = res["geomID"] != -1
    t = np.where(hit, res["tfar"], np.float32(np.inf)).astype(np.float32)
    forward = np.array(cam["camera"]["cam_to_world_opencv"], dtype=np.float64)[:3, 2]
    z = np.where(hit, t.astype(np.float64) * (dirs.astype(np.float64) @ forward), np.inf)
    uv = np.where(hit[:, None], np.stack([res["u"], res["v"]], axis=-1), 0).astype(np.float32)
    ids = np.where(hit, res["primID"].astype(np.uint32), MISS)
    os.makedirs(a.out, exist_ok=True)
    for name, arr in [
        ("t", t.reshape(h, w)),
        ("z", z.astype(np.float32).reshape(h, w)),
        ("uv", uv.reshape(h, w, 2)),
        ("ids", ids.reshape(h, w)),
        ("mask", hit.astype(np.uint8).reshape(h, w)),
    ]:
        np.save(os.path.join(a.out, f"{name}.npy"), arr)
    t4 = time.perf_counter()

    if a.timings:
        ms = lambda x, y: (y - x) * 1e3  # noqa: E731
        out = {"load": ms(t0, t1), "rays": ms(t1, t2), "cast": ms(t2, t3), "write": ms(t3, t4)}
        json.dump(out, open(a.timings, "w"), indent=1)


if __name__ == "__main__":
    main()
