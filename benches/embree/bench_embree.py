#!/usr/bin/env python3
"""Embree (embreex, robust scenes) on exactly the scenes and primary rays tuvcast benchmarked.

    tuvcast bench accel --export /tmp/accel   # writes <scene>/{positions,triangles,origins,dirs,t,ids}.npy
    pip install -r benches/embree/requirements.txt
    python3 benches/embree/bench_embree.py /tmp/accel --threads 2 --json /tmp/accel/embree.json

Per scene: build time (scene + mesh + commit, forced by one ray), then the median of --repeat
traces of all rays (rtcIntersect1 per ray; embreex releases the GIL, so the rays are split into
--threads contiguous parts traced by as many Python threads), conversion of the results into
NumPy arrays included ("readback"). Rays per CPU second (process time, all threads) is reported
as well: it is robust to other processes on the same cores, which wall time is not.
Answers are compared with tuvcast's on the hit mask, the id and t.
"""
import argparse
import json
import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from embreex import rtcore_scene as rtcs
from embreex.mesh_construction import TriangleMesh


def build(positions, triangles):
    t0 = time.perf_counter()
    scene = rtcs.EmbreeScene(robust=True)
    TriangleMesh(scene, positions, triangles.astype(np.int32))
    # embreex commits on the first query.
    scene.run(np.zeros((1, 3), np.float32), np.array([[0, 0, 1]], np.float32), output=1)
    return scene, time.perf_counter() - t0


def trace(scene, origins, dirs, threads, pool):
    parts = np.array_split(np.arange(len(origins)), threads)
    def one(ix):
        return scene.run(origins[ix[0]:ix[-1] + 1], dirs[ix[0]:ix[-1] + 1], output=1)
    results = list(pool.map(one, parts))
    t = np.concatenate([r["tfar"] for r in results])
    ids = np.concatenate([r["primID"] for r in results])
    return t, ids


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("export_dir")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--json", help="write the results here")
    a = ap.parse_args()
    rows = []
    scenes = sorted(d for d in os.listdir(a.export_dir) if os.path.isfile(os.path.join(a.export_dir, d, "positions.npy")))
    if not scenes:
        sys.exit(f"no exported scenes under {a.export_dir}")
    with ThreadPoolExecutor(a.threads) as pool:
        for name in scenes:
            d = os.path.join(a.export_dir, name)
            load = lambda f: np.load(os.path.join(d, f))
            pos, tris = load("positions.npy").astype(np.float32), load("triangles.npy")
            o, dr = load("origins.npy").astype(np.float32), load("dirs.npy").astype(np.float32)
            ref_t, ref_ids = load("t.npy").ravel(), load("ids.npy").ravel()
            scene, build_s = build(pos, tris)
            trace(scene, o, dr, a.threads, pool)  # warm-up
            walls, cpus = [], []
            for _ in range(a.repeat):
                c0, t0 = time.process_time(), time.perf_counter()
                t, ids = trace(scene, o, dr, a.threads, pool)
                walls.append(time.perf_counter() - t0)
                cpus.append(time.process_time() - c0)
            wall, cpu = float(np.median(walls)), float(np.median(cpus))
            hit = ids >= 0
            ref_hit = ref_ids != 0xFFFFFFFF
            both = hit & ref_hit
            rel = np.abs(t[both] - ref_t[both]) / np.maximum(np.abs(ref_t[both]), 1e-30)
            row = {
                "scene": name, "triangles": int(len(tris)), "rays": int(len(o)), "threads": a.threads,
                "build_ms": build_s * 1e3, "median_wall_ms": wall * 1e3, "median_cpu_ms": cpu * 1e3,
                "mrays_per_s": len(o) / wall / 1e6, "mrays_per_cpu_s": len(o) / max(cpu, 1e-3) / 1e6,
                "hit_mask_agree": float(np.mean(hit == ref_hit)),
                "id_agree_on_common_hits": float(np.mean(ids[both].astype(np.int64) == ref_ids[both].astype(np.int64))) if both.any() else 1.0,
                "t_max_rel_diff": float(rel.max()) if both.any() else 0.0,
                "t_median_rel_diff": float(np.median(rel)) if both.any() else 0.0,
            }
            rows.append(row)
            print(f"{name:<16} {row['triangles']:>9} tris  build {row['build_ms']:8.1f} ms  {row['median_wall_ms']:8.1f} ms wall "
                  f"{row['median_cpu_ms']:8.1f} ms cpu  {row['mrays_per_s']:6.2f} Mrays/s {row['mrays_per_cpu_s']:6.2f} Mrays/cpu-s  "
                  f"mask agree {row['hit_mask_agree']:.5f}  id agree {row['id_agree_on_common_hits']:.5f}  t rel diff max {row['t_max_rel_diff']:.2e}",
                  flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"embree": "embreex (robust scene flag)", "threads": a.threads, "repeat": a.repeat, "rows": rows}, f, indent=2)


if __name__ == "__main__":
    main()
