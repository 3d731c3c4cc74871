#!/usr/bin/env python3
"""Peer check, outside CI: tuvcast against Embree on an instanced scene (issue 12).

"64 instances of a 20k-triangle sphere agree with Embree on the flattened triangles (mask, t)":

1. `tuvcast bench peer-scene` writes the lab's instanced scene as GLB in both forms (one node
   per placement; EXT_mesh_gpu_instancing), each with its framing camera, and the flattened
   world-space triangles that `tuvcast::load` reads from them (flat_*.npy).
2. `tuvcast render` renders each form (`--accel` as given: `bvh` flattens; `two-level` once it
   exists) and writes t.npy, mask.npy, ids.npy, uv.npy and render.json (K and the pose).
3. Embree (embreex) casts the same pixel rays, built from render.json by the README's
   conventions (OpenCV K, pixel centres at integer coordinates, unit directions), against the
   flattened triangles.
4. Also reads the node form with trimesh, an independent glTF reader, and compares its
   triangles (count, total area, centroid moments) with tuvcast's flattened ones.
5. Prints mask and triangle-id disagreements (and how many sit at a triangle edge, where a
   ray's f32 rounding on either side, and a non-watertight method's cracks, decide), and the
   relative error of t (median, p99, max) over the pixels both hit, and over those where both
   hit the same triangle; and the node form against the EXT form (they must agree exactly).

Python's rays are made in f64 and rounded to f32; tuvcast makes its own in f32 on the GPU, so
the two differ by a few f32 ulps of direction: t differs by about that much relative (1e-6),
and a ray within that of an edge or silhouette may hit on one side and miss on the other.
Exit code 1 where t's median relative error exceeds --max-median-rel, or the share of rays
whose mask or triangle differs off any edge exceeds --max-mask-fraction, or the two forms
disagree.

Set-up (Debian's python refuses system pip):
    python3 -m venv target/peers && target/peers/bin/pip install embreex numpy trimesh
    cargo build --release
    target/peers/bin/python scripts/peers/embree_instanced.py --accel bvh
"""

import argparse
import json
import os
import subprocess
import sys

import numpy as np

from peer_inputs import pixel_rays


def run(cmd):
    print("+", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)


def embree_cast(positions, triangles, origins, dirs):
    from embreex import rtcore_scene
    from embreex.mesh_construction import TriangleMesh

    scene = rtcore_scene.EmbreeScene()
    TriangleMesh(scene, positions.astype(np.float32), triangles.astype(np.int32))
    res = scene.run(origins, dirs, output=1)
    hit = res["geomID"] != -1
    t = np.where(hit, res["tfar"], np.inf).astype(np.float64)
    uv = np.stack([res["u"], res["v"]], axis=-1)
    return hit, t, res["primID"].astype(np.int64), uv


def bary_min(uv):
    """Each hit's barycentric distance to its triangle's nearest edge."""
    u, v = uv[:, 0], uv[:, 1]
    return np.minimum(np.minimum(u, v), 1.0 - u - v)


def load_render(d):
    return {
        "t": np.load(os.path.join(d, "t.npy")).reshape(-1).astype(np.float64),
        "mask": np.load(os.path.join(d, "mask.npy")).reshape(-1) == 1,
        "ids": np.load(os.path.join(d, "ids.npy")).reshape(-1).astype(np.int64),
        "uv": np.load(os.path.join(d, "uv.npy")).reshape(-1, 2),
        "json": json.load(open(os.path.join(d, "render.json"))),
    }


def trimesh_check(glb, positions, triangles):
    """An independent glTF reader (trimesh) on the node form: the same triangle count, total
    area and centroid moments as tuvcast's flattened triangles (order-free sums, since the
    two readers need not flatten in the same order). trimesh does not read
    EXT_mesh_gpu_instancing, so the EXT form is checked against the node form instead."""
    import trimesh

    m = trimesh.load(glb, force="scene").to_geometry()
    ours = positions.astype(np.float64)[triangles]

    def moments(tri):
        area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
        c = tri.mean(axis=1)
        return area.sum(), c.mean(axis=0), (c * c).mean(axis=0)

    (a1, c1, q1), (a2, c2, q2) = moments(np.asarray(m.triangles)), moments(ours)
    size = np.abs(ours).max()
    print(
        f"trimesh on the node form: {len(m.faces)} triangles (tuvcast {len(triangles)}); total "
        f"area relative difference {abs(a1 - a2) / a2:.2e}; centroid mean difference "
        f"{np.abs(c1 - c2).max() / size:.2e}, second moment {np.abs(q1 - q2).max() / size**2:.2e} "
        "(relative to the scene's size)"
    )
    return len(m.faces) == len(triangles) and abs(a1 - a2) / a2 < 1e-5


def compare(name, r, em, edge):
    """Prints the comparison of a tuvcast render with Embree's hits `em`; returns the relative
    errors of t where both hit, and the shares of rays whose mask or triangle differ away from
    any edge."""
    em_hit, em_t, em_ids, em_uv = em
    n = r["mask"].size
    mask_diff = r["mask"] != em_hit
    # Near an edge: tuvcast's hit, or Embree's, is within `edge` (barycentric) of one, where
    # the two rays' f32 rounding, and a non-watertight method's cracks, decide.
    tv_edge = r["mask"] & (bary_min(r["uv"]) < edge)
    em_edge = em_hit & (bary_min(em_uv) < edge)
    at_edge = mask_diff & (tv_edge | em_edge)
    # Where tuvcast missed and Embree hit, its silhouette is on Embree's side: take the
    # neighbourhood test from tuvcast's neighbours (any 4-neighbour pixel hits).
    h, w = r["json"]["image"]["height"], r["json"]["image"]["width"]
    m2 = r["mask"].reshape(h, w)
    near = np.zeros_like(m2)
    near[1:, :] |= m2[:-1, :]
    near[:-1, :] |= m2[1:, :]
    near[:, 1:] |= m2[:, :-1]
    near[:, :-1] |= m2[:, 1:]
    at_silhouette = mask_diff & ~r["mask"] & near.reshape(-1)
    off_edge = mask_diff & ~at_edge & ~at_silhouette
    both = r["mask"] & em_hit
    rel = np.abs(r["t"][both] - em_t[both]) / em_t[both]
    ids_diff = both & (r["ids"] != em_ids)
    ids_off_edge = ids_diff & ~tv_edge & ~em_edge
    same = both & (r["ids"] == em_ids)
    rel_same = np.abs(r["t"][same] - em_t[same]) / em_t[same]
    print(f"{name}: {n} rays, tuvcast hit {r['mask'].sum()}, Embree hit {em_hit.sum()}")
    print(
        f"  mask disagreements: {mask_diff.sum()} ({mask_diff.sum() / n:.2e}); "
        f"at an edge (min barycentric < {edge:g}) {at_edge.sum()}, "
        f"at tuvcast's silhouette {at_silhouette.sum()}, elsewhere {off_edge.sum()}"
    )
    print(
        f"  triangle id disagreements where both hit: {ids_diff.sum()} of {both.sum()}; "
        f"at an edge {ids_diff.sum() - ids_off_edge.sum()}, elsewhere {ids_off_edge.sum()}"
    )
    for what, e in [("both hit", rel), ("both hit the same triangle", rel_same)]:
        if e.size:
            print(
                f"  t relative error where {what}: median {np.median(e):.3e}, "
                f"p99 {np.quantile(e, 0.99):.3e}, max {e.max():.3e}"
            )
    return rel, off_edge.sum() / n, ids_off_edge.sum() / n


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    default_bin = os.path.join(os.environ.get("CARGO_TARGET_DIR", "target"), "release", "tuvcast")
    ap.add_argument("--tuvcast", default=os.environ.get("TUVCAST", default_bin))
    ap.add_argument("--out", default="target/peers/embree_instanced")
    ap.add_argument("--accel", default="bvh")
    ap.add_argument("--method", default="mt")
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=480)
    ap.add_argument("--instances", type=int, default=64)
    ap.add_argument("--triangles", type=int, default=20000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--mirror-every", type=int, default=5)
    ap.add_argument("--random", action="store_true", help="overlapping random placements")
    ap.add_argument("--nested", action="store_true", help="under a shearing parent transform")
    ap.add_argument("--no-trimesh", action="store_true", help="skip the trimesh loader check")
    ap.add_argument("--edge", type=float, default=1e-3)
    ap.add_argument("--max-median-rel", type=float, default=1e-5)
    ap.add_argument("--max-mask-fraction", type=float, default=1e-4)
    a = ap.parse_args()

    scene_cmd = [a.tuvcast, "bench", "peer-scene", "--out", a.out]
    scene_cmd += ["--instances", str(a.instances), "--triangles", str(a.triangles)]
    scene_cmd += ["--seed", str(a.seed), "--mirror-every", str(a.mirror_every)]
    scene_cmd += ["--width", str(a.width), "--height", str(a.height)]
    scene_cmd += ["--random"] * a.random + ["--nested"] * a.nested
    run(scene_cmd)
    renders = {}
    for form in ["nodes", "ext"]:
        d = os.path.join(a.out, f"render_{form}")
        run([a.tuvcast, "render", os.path.join(a.out, f"scene_{form}.glb"), "-o", d,
             "--width", str(a.width), "--height", str(a.height),
             "--accel", a.accel, "--method", a.method])
        renders[form] = load_render(d)

    positions = np.load(os.path.join(a.out, "flat_positions.npy"))
    triangles = np.load(os.path.join(a.out, "flat_triangles.npy"))
    print(f"flattened: {len(triangles)} triangles, {len(positions)} vertices")
    failures = []
    if not a.no_trimesh and not trimesh_check(
        os.path.join(a.out, "scene_nodes.glb"), positions, triangles
    ):
        failures.append("trimesh reads the node form to other triangles")
    origins, dirs = pixel_rays(renders["nodes"]["json"])
    em = embree_cast(positions, triangles, origins, dirs)

    for form, r in renders.items():
        rel, off, ids_off = compare(
            f"{form} form vs Embree (--accel {a.accel}, --method {a.method})", r, em, a.edge
        )
        if rel.size == 0 or np.median(rel) > a.max_median_rel:
            failures.append(f"{form}: t median relative error above {a.max_median_rel}")
        if off > a.max_mask_fraction:
            failures.append(f"{form}: {off:.2e} of the rays' masks disagree off any edge")
        if ids_off > a.max_mask_fraction:
            failures.append(f"{form}: {ids_off:.2e} of the rays' triangles differ off any edge")
    n, e = renders["nodes"], renders["ext"]
    same_t = np.array_equal(n["t"], e["t"])
    same_ids = np.array_equal(n["ids"], e["ids"])
    print(f"nodes vs ext form: t bit-identical {same_t}, triangle ids identical {same_ids}")
    if not (same_t and same_ids):
        failures.append("the node and EXT_mesh_gpu_instancing forms differ")
    for f in failures:
        print("FAIL:", f)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
