"""tuvcast's Python package against Open3D's RaycastingScene, outside CI (the peers venv has
open3d; install the tuvcast wheel there first, see docs/python.md):

    target/peers/bin/python scripts/peers/open3d_python.py --out docs

The same meshes (a generated UV sphere of about 100k triangles, and assets/default.glb read by
trimesh) are added to both, with the same triangles in the same order; the same rays (random
rays aimed at the mesh, with directions of random lengths, and the pinhole rays of a camera
made by each library's own create_rays_pinhole) are cast by both. A ray agrees when both give
the same primitive id and t_hit within 1e-5 relative (or both miss). Each ray on which they
differ is settled by an f64 reference: Möller–Trumbore in float64 with no epsilon on the two
triangles named (the ray and the vertices are f32 values, exact in f64): where both are hit at
the same point (t equal to 1e-6) both are right (coincident triangles, or neighbours across an
edge), else the nearer valid hit is right; the distance of the hit to the triangle's nearest
edge (the smallest barycentric) says whether it lies at an edge. Speed: median of --repeat casts of the same 1M rays, side by side
in one run, after one untimed cast (each scene's BVH built and, for tuvcast, uploaded).

The queries beyond the nearest hit (test_occlusions, count and list, occupancy, distances,
closest points) run on the closed sphere with --queries rays or points each (aimed rays;
points in the mesh's box grown by a quarter), tuvcast's with its flat BVH (`accel="bvh"`; one
row with the default `auto`, which takes two levels for a mesh this size) and its ray queries
with the watertight method;
they agree when equal (a list: the same triangles per ray), distances and closest points within
1e-5 of the mesh's size (closest points also where both are equally near: points deep inside
the sphere have many surface points at nearly one distance, and each library names one). Which library is right where they differ is settled per query by the
f64 references of `tuvcast bench hits` and `tuvcast bench points` (docs/rays.md, docs/query.md).

Writes OUT/python_open3d.json (the tables of docs/python.md; `tuvcast bench tables` renders
them) and prints them.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import open3d as o3d

import tuvcast

sys.path.insert(0, str(Path(__file__).resolve().parent))
from peer_inputs import read_glb  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
INVALID = np.uint32(0xFFFFFFFF)


def uv_sphere(n_lat: int, n_lon: int):
    lat = np.linspace(0, np.pi, n_lat + 1)[1:-1]
    lon = np.linspace(0, 2 * np.pi, n_lon, endpoint=False)
    ring = np.stack(
        [np.sin(lat)[:, None] * np.cos(lon), np.cos(lat)[:, None] + 0 * lon, np.sin(lat)[:, None] * np.sin(lon)],
        axis=-1,
    ).reshape(-1, 3)
    v = np.vstack([[0, 1, 0], ring, [0, -1, 0]])
    idx = lambda r, c: 1 + r * n_lon + (c % n_lon)  # noqa: E731
    c = np.arange(n_lon)
    tris = [np.stack([np.zeros(n_lon, int), idx(0, c + 1), idx(0, c)], 1)]
    tris.append(np.stack([np.full(n_lon, len(v) - 1), idx(n_lat - 2, c), idx(n_lat - 2, c + 1)], 1))
    for r in range(n_lat - 2):
        a, b, cc, d = idx(r, c), idx(r, c + 1), idx(r + 1, c), idx(r + 1, c + 1)
        tris += [np.stack([a, b, d], 1), np.stack([a, d, cc], 1)]
    return v.astype(np.float32), np.vstack(tris).astype(np.uint32)


def aimed_rays(n, v, seed):
    rng = np.random.default_rng(seed)
    lo, hi = v.min(0).astype(np.float64), v.max(0).astype(np.float64)
    c, r = (lo + hi) / 2, np.linalg.norm(hi - lo)
    o = rng.normal(size=(n, 3))
    o = c + 2 * r * o / np.linalg.norm(o, axis=1, keepdims=True)
    target = lo + rng.random((n, 3)) * (hi - lo)
    d = (target - o) * rng.uniform(0.25, 4.0, size=(n, 1))
    return np.hstack([o, d]).astype(np.float32)


def box_points(n, v, seed):
    """``n`` random points in the mesh's box grown by a quarter of its size on each side."""
    rng = np.random.default_rng(seed)
    lo, hi = v.min(0).astype(np.float64), v.max(0).astype(np.float64)
    pad = (hi - lo) / 4
    return (lo - pad + rng.random((n, 3)) * (hi - lo + 2 * pad)).astype(np.float32)


def lists_agree(a, b, n):
    """Per ray, whether both lists hold the same triangles (as sorted id lists)."""
    ca, cb = np.diff(a["ray_splits"].astype(np.int64)), np.diff(b["ray_splits"].astype(np.int64))
    same_count = ca == cb
    def keyed(d):
        ray, prim = d["ray_ids"].astype(np.int64), d["primitive_ids"].astype(np.int64)
        keep = same_count[ray]
        order = np.lexsort((prim[keep], ray[keep]))
        return ray[keep][order], prim[keep][order]
    (ra, pa), (_, pb) = keyed(a), keyed(b)
    ok = same_count.copy()
    ok[np.unique(ra[pa != pb])] = False
    return ok


def query_rows(name, v, f, tv, o3, n, repeat):
    """Every query beyond the nearest hit on both libraries: (query, inputs, agree, tuvcast
    M/s, Open3D M/s, ratio). The ray queries run tuvcast's watertight method (one count per
    crossing at shared edges); distances agree within 1e-5 of the mesh's size."""
    T = o3d.core.Tensor
    rays = aimed_rays(n, v, seed=3)
    pts = box_points(n, v, seed=4)
    size = float(np.linalg.norm(v.max(0) - v.min(0)))
    close = lambda x, y: np.abs(x.astype(np.float64) - y) <= 1e-5 * size  # noqa: E731
    wt = {"method": "watertight", "accel": "bvh"}
    queries = [
        ("test_occlusions", rays, lambda: tv.test_occlusions(rays, **wt),
         lambda: o3.test_occlusions(T(rays)).numpy(), lambda x, y: x == y),
        ("count_intersections", rays, lambda: tv.count_intersections(rays, **wt),
         lambda: o3.count_intersections(T(rays)).numpy(), lambda x, y: x == y),
        ("list_intersections", rays, lambda: tv.list_intersections(rays, **wt),
         lambda: {k: t.numpy() for k, t in o3.list_intersections(T(rays)).items()},
         lambda x, y: lists_agree(x, y, n)),
        ("compute_occupancy", pts, lambda: tv.compute_occupancy(pts, **wt),
         lambda: o3.compute_occupancy(T(pts)).numpy(), lambda x, y: x == y),
        # The point queries with tuvcast's flat BVH: `auto` takes two levels for a mesh this
        # size (the crossover measured for rays), where the point query is far slower; one
        # row with the default shows it.
        ("compute_distance", pts, lambda: tv.compute_distance(pts),
         lambda: o3.compute_distance(T(pts)).numpy(), close),
        ('compute_distance(accel="bvh")', pts, lambda: tv.compute_distance(pts, accel="bvh"),
         lambda: o3.compute_distance(T(pts)).numpy(), close),
        ('compute_signed_distance(accel="bvh")', pts, lambda: tv.compute_signed_distance(pts, accel="bvh"),
         lambda: o3.compute_signed_distance(T(pts)).numpy(), close),
        ('compute_closest_points(accel="bvh")', pts, lambda: tv.compute_closest_points(pts, accel="bvh"),
         lambda: {k: t.numpy() for k, t in o3.compute_closest_points(T(pts)).items()},
         lambda x, y: np.all(close(x["points"], y["points"]), axis=1) | close(
             np.linalg.norm(x["points"] - pts, axis=1), np.linalg.norm(y["points"] - pts, axis=1))),
    ]
    rows = []
    for q, inputs, run_tv, run_o3, agree_fn in queries:
        ok = agree_fn(run_tv(), run_o3())  # untimed: pipelines made, BVHs built
        t_tv, t_o3 = median_time(run_tv, repeat), median_time(run_o3, repeat)
        what = "rays" if inputs is rays else "points"
        rows.append([
            name, f"{len(f):,}", f"`{q}`", f"{len(inputs):,} {what}", f"{100 * np.mean(ok):.4f} %",
            f"{len(inputs) / t_tv / 1e6:.3f}", f"{len(inputs) / t_o3 / 1e6:.3f}", f"{t_o3 / t_tv:.2f}×",
        ])
        print(rows[-1], flush=True)
    return rows


def mt_f64(rays, tri):
    """Float64 Möller–Trumbore with no epsilon: (t, u, v, valid) per ray against its triangle
    (rays (n, 6), tri (n, 3, 3))."""
    o, d = rays[:, :3].astype(np.float64), rays[:, 3:6].astype(np.float64)
    a, b, c = (tri[:, k].astype(np.float64) for k in range(3))
    e1, e2 = b - a, c - a
    p = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, p)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        s = o - a
        u = np.einsum("ij,ij->i", s, p) * inv
        q = np.cross(s, e1)
        w = np.einsum("ij,ij->i", d, q) * inv
        t = np.einsum("ij,ij->i", e2, q) * inv
    valid = (det != 0) & (u >= 0) & (w >= 0) & (u + w <= 1) & (t > 0)
    return t, u, w, valid


def settle(rays, v, f, ids_a, ids_b):
    """For rays where a and b differ, by the f64 reference: (tie, a right, b right, distance
    to the nearest edge). A tie: both named triangles are hit at the same point (f64 t equal
    to 1e-6 relative: back-to-back coincident triangles, or neighbours across an edge), so
    both are right. Else the nearer valid f64 hit is right; a side that names no triangle is
    right where the other's triangle is not hit in f64."""
    n = len(rays)
    t_of, edge_of = {}, {}
    for name, ids in (("a", ids_a), ("b", ids_b)):
        has = ids != INVALID
        t = np.full(n, np.inf)
        edge = np.full(n, np.inf)
        if has.any():
            tt, uu, ww, ok = mt_f64(rays[has], v[f[ids[has]]])
            t[has] = np.where(ok, tt, np.nan)  # nan: the named triangle is not hit in f64
            edge[has] = np.minimum(np.minimum(uu, ww), 1 - uu - ww)
        t_of[name], edge_of[name] = t, edge
    ta, tb = t_of["a"], t_of["b"]
    with np.errstate(invalid="ignore"):
        tie = np.isfinite(ta) & np.isfinite(tb) & (np.abs(ta - tb) <= 1e-6 * np.abs(tb))
        a_right = ~tie & ~np.isnan(ta) & ((ta < tb) | np.isnan(tb))
        b_right = ~tie & ~np.isnan(tb) & ((tb < ta) | np.isnan(ta))
    near = np.minimum(np.abs(edge_of["a"]), np.abs(edge_of["b"]))
    return tie, a_right, b_right, near


def agree(a, b):
    same_id = a["primitive_ids"] == b["primitive_ids"]
    ta, tb = a["t_hit"].astype(np.float64), b["t_hit"].astype(np.float64)
    both_miss = np.isinf(ta) & np.isinf(tb)
    with np.errstate(invalid="ignore"):
        close = np.abs(ta - tb) <= 1e-5 * np.abs(tb)
    return same_id & (both_miss | close)


def cast_both(tv, o3, rays, method="mt"):
    a = tv.cast_rays(rays, method=method)
    b = {k: v.numpy() for k, v in o3.cast_rays(o3d.core.Tensor(rays)).items()}
    return a, b


def median_time(f, repeat):
    ts = []
    for _ in range(repeat):
        s = time.perf_counter()
        f()
        ts.append(time.perf_counter() - s)
    return statistics.median(ts)


def main():
    ap = argparse.ArgumentParser(description="tuvcast's Python package against Open3D's RaycastingScene")
    ap.add_argument("--rays", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", type=Path, default=None, help="folder for python_open3d.json (docs)")
    ap.add_argument("--methods", default="mt,watertight", help="tuvcast's methods for the agreement table")
    ap.add_argument("--queries", type=int, default=20_000, help="rays or points per query beyond cast_rays")
    a = ap.parse_args()

    meshes = [("UV sphere", uv_sphere(224, 224)), ("assets/default.glb", read_glb(ROOT / "assets/default.glb"))]
    agreement_rows, speed_rows, notes = [], [], []
    for name, (v, f) in meshes:
        f = f.astype(np.uint32)
        tv = tuvcast.RaycastingScene()
        tv.add_triangles(v, f)
        o3 = o3d.t.geometry.RaycastingScene()
        o3.add_triangles(o3d.core.Tensor(v), o3d.core.Tensor(f))
        lo, hi = v.min(0), v.max(0)
        c, r = (lo + hi) / 2, float(np.linalg.norm(hi - lo))
        eye = (c + np.array([0.55, 0.45, 1.0]) * r).astype(np.float64)
        pin_tv = tuvcast.RaycastingScene.create_rays_pinhole(60.0, c, eye, [0, 1, 0], 640, 480)
        pin_o3 = o3d.t.geometry.RaycastingScene.create_rays_pinhole(
            60.0, o3d.core.Tensor(c.astype(np.float32)), o3d.core.Tensor(eye.astype(np.float32)),
            o3d.core.Tensor(np.float32([0, 1, 0])), 640, 480,
        ).numpy()
        ray_err = float(np.max(np.abs(pin_tv - pin_o3) / np.maximum(np.abs(pin_o3), 1)))
        for kind, rays, method in (
            (k, r, m)
            for k, r in (
                (f"{a.rays:,} aimed rays", aimed_rays(a.rays, v, seed=1)),
                ("640×480 pinhole rays (fov form)", pin_tv.reshape(-1, 6)),
            )
            for m in a.methods.split(",")
        ):
            ans_tv, ans_o3 = cast_both(tv, o3, rays, method)
            ok = agree(ans_tv, ans_o3)
            bad = ~ok
            tie, a_right, b_right, near = settle(
                rays[bad], v, f, ans_tv["primitive_ids"][bad], ans_o3["primitive_ids"][bad]
            )
            hits = (ans_tv["primitive_ids"] != INVALID).mean()
            agreement_rows.append([
                name, f"{len(f):,}", kind, f"`{method}`", f"{100 * hits:.1f} %", f"{100 * ok.mean():.4f} %",
                f"{100 * (ok.sum() + tie.sum()) / len(ok):.4f} %",
                f"{int(bad.sum()):,}", f"{int(tie.sum()):,}", f"{int(a_right.sum()):,}",
                f"{int(b_right.sum()):,}", f"{int((~tie & ~a_right & ~b_right).sum()):,}",
                f"{int((near < 1e-4).sum()):,}",
            ])
        notes.append(f"{name}: the two libraries' fov-form pinhole rays differ by at most {ray_err:.1e} (relative)")
        rays = aimed_rays(a.rays, v, seed=2)
        cast_both(tv, o3, rays)  # BVHs built, tuvcast's pipelines made and the scene uploaded
        t_tv = median_time(lambda: tv.cast_rays(rays), a.repeat)
        t_o3 = median_time(lambda: o3.cast_rays(o3d.core.Tensor(rays)), a.repeat)
        speed_rows.append([
            name, f"{len(f):,}", "`cast_rays`", f"{len(rays):,} rays", f"{100 * agree(*cast_both(tv, o3, rays)).mean():.4f} %",
            f"{len(rays) / t_tv / 1e6:.3f}", f"{len(rays) / t_o3 / 1e6:.3f}", f"{t_o3 / t_tv:.2f}×",
        ])
        if name == "UV sphere":  # closed, so occupancy and signed distance are defined
            speed_rows += query_rows(name, v, f, tv, o3, a.queries, a.repeat)

    adapter = tuvcast.RaycastingScene().adapter_name()
    doc = {
        "_about": "Written by scripts/peers/open3d_python.py; rendered into docs/python.md by `tuvcast bench tables`.",
        "adapter": adapter,
        "open3d": o3d.__version__,
        "cpus": os.cpu_count(),
        "notes": notes,
        "python_open3d_agreement": {
            "columns": ["mesh", "triangles", "rays", "tuvcast method", "hit", "agree", "agree or same point", "differ", "same point (both right)", "tuvcast right", "Open3D right", "neither", "within 1e-4 of an edge (barycentric)"],
            "align": ["---", "---:", "---", "---", "---:", "---:", "---:", "---:", "---:", "---:", "---:", "---:", "---:"],
            "rows": agreement_rows,
        },
        "python_open3d_speed": {
            "columns": ["mesh", "triangles", "query", "inputs", "agree", f"tuvcast M/s ({adapter.split(' (')[0]})", f"Open3D {o3d.__version__} M/s (Embree, CPU)", "tuvcast / Open3D"],
            "align": ["---", "---:", "---", "---:", "---:", "---:", "---:", "---:"],
            "rows": speed_rows,
        },
    }
    text = json.dumps(doc, indent=2, ensure_ascii=False) + "\n"
    if a.out:
        (a.out / "python_open3d.json").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
