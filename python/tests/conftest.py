"""Fixtures of the tuvcast package's tests: the CLI (the Rust library's own answers to compare
against), GLB files of hand-made meshes (so the CLI sees exactly what ``add_triangles`` got),
and the scenes.

The CLI is ``$TUVCAST_BIN``, else ``$CARGO_TARGET_DIR/debug/tuvcast``, else
``target/debug/tuvcast`` at the repository's root (scripts/test.sh builds it first). A missing
CLI fails the tests that need it rather than skipping them.
"""

from __future__ import annotations

import json
import os
import struct
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
ASSETS = ROOT / "assets"


def cli_path() -> Path:
    if os.environ.get("TUVCAST_BIN"):
        return Path(os.environ["TUVCAST_BIN"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return target / "debug" / "tuvcast"


@pytest.fixture(scope="session")
def cli() -> Path:
    p = cli_path()
    assert p.is_file(), f"the tuvcast CLI is not built at {p} (cargo build, or set TUVCAST_BIN)"
    return p


def run_cli(cli: Path, *args: object) -> str:
    out = subprocess.run(
        [str(cli), *map(str, args)], capture_output=True, text=True, timeout=300
    )
    assert out.returncode == 0, f"tuvcast {args} failed: {out.stderr}"
    return out.stdout


def cli_rays(cli: Path, tmp: Path, scene: Path, rays: np.ndarray, *opts: str) -> dict:
    """``tuvcast rays`` on ``rays`` (N, 6 or 8): its columns by name."""
    np.save(tmp / "rays.npy", np.ascontiguousarray(rays, np.float32))
    run_cli(cli, "rays", scene, tmp / "rays.npy", "-o", tmp / "hits.npy", *opts)
    hits = np.load(tmp / "hits.npy")
    return {
        "t": hits[:, 0],
        "uv": hits[:, 1:3],
        "normal": hits[:, 3:6],
        "ids": np.load(tmp / "hits_ids.npy"),
        "instance_ids": np.load(tmp / "hits_instance_ids.npy"),
    }


def cli_render(cli: Path, tmp: Path, scene: Path, *opts: object) -> dict:
    """``tuvcast render`` with ``opts``: t, z, uv, ids, instance_ids and render.json."""
    out = tmp / "render"
    run_cli(cli, "render", scene, "-o", out, "--outputs", "t,z,uv,ids,sources,json", *opts)
    res = {k: np.load(out / f"{k}.npy") for k in ("t", "z", "uv", "ids", "instance_ids")}
    res["json"] = json.loads((out / "render.json").read_text())
    return res


def write_glb(path: Path, meshes: list[tuple[np.ndarray, np.ndarray]]) -> Path:
    """A GLB with one node per mesh, in order, each with the given float32 positions and
    uint32 triangles (no transform): the scene ``add_triangles`` builds from the same
    meshes, for the CLI."""
    blob = bytearray()
    views, accessors, gl_meshes = [], [], []
    for i, (v, f) in enumerate(meshes):
        v = np.ascontiguousarray(v, np.float32)
        f = np.ascontiguousarray(f, np.uint32)
        for data, target in ((v, 34962), (f, 34963)):
            views.append(
                {"buffer": 0, "byteOffset": len(blob), "byteLength": data.nbytes, "target": target}
            )
            blob += data.tobytes()
            while len(blob) % 4:
                blob += b"\0"
        accessors.append(
            {
                "bufferView": 2 * i,
                "componentType": 5126,
                "count": len(v),
                "type": "VEC3",
                "min": v.min(axis=0).tolist(),
                "max": v.max(axis=0).tolist(),
            }
        )
        accessors.append(
            {"bufferView": 2 * i + 1, "componentType": 5125, "count": f.size, "type": "SCALAR"}
        )
        gl_meshes.append({"primitives": [{"attributes": {"POSITION": 2 * i}, "indices": 2 * i + 1}]})
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": list(range(len(meshes)))}],
        "nodes": [{"mesh": i} for i in range(len(meshes))],
        "meshes": gl_meshes,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob)}],
    }
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    body = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(blob), 0x004E4942) + bytes(blob)
    path.write_bytes(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)
    return path


def uv_sphere(n_lat: int, n_lon: int, radius: float, center) -> tuple[np.ndarray, np.ndarray]:
    """A closed UV sphere (float32 vertices, uint32 triangles), poles shared."""
    lat = np.linspace(0, np.pi, n_lat + 1)[1:-1]
    lon = np.linspace(0, 2 * np.pi, n_lon, endpoint=False)
    ring = np.stack(
        [np.sin(lat)[:, None] * np.cos(lon), np.cos(lat)[:, None] + 0 * lon, np.sin(lat)[:, None] * np.sin(lon)],
        axis=-1,
    ).reshape(-1, 3)
    v = np.vstack([[0, 1, 0], ring, [0, -1, 0]]) * radius + np.asarray(center)
    tris = []
    idx = lambda r, c: 1 + r * n_lon + (c % n_lon)
    for c in range(n_lon):
        tris.append([0, idx(0, c + 1), idx(0, c)])
        tris.append([len(v) - 1, idx(n_lat - 2, c), idx(n_lat - 2, c + 1)])
    for r in range(n_lat - 2):
        for c in range(n_lon):
            a, b, cc, d = idx(r, c), idx(r, c + 1), idx(r + 1, c), idx(r + 1, c + 1)
            tris += [[a, b, d], [a, d, cc]]
    return v.astype(np.float32), np.asarray(tris, np.uint32)


def aimed_rays(n: int, lo, hi, seed: int) -> np.ndarray:
    """``n`` rays from a sphere around the box [lo, hi] towards random points in it, with
    directions of random lengths (t is in units of the direction)."""
    rng = np.random.default_rng(seed)
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    c, r = (lo + hi) / 2, np.linalg.norm(hi - lo)
    o = rng.normal(size=(n, 3))
    o = c + 2 * r * o / np.linalg.norm(o, axis=1, keepdims=True)
    target = lo + rng.random((n, 3)) * (hi - lo)
    d = (target - o) * rng.uniform(0.25, 4.0, size=(n, 1))
    return np.hstack([o, d]).astype(np.float32)


@pytest.fixture(scope="session")
def two_spheres(tmp_path_factory):
    """Two meshes (a coarse and a finer sphere) and the GLB holding both, for the CLI."""
    meshes = [uv_sphere(12, 16, 1.0, (0, 0, 0)), uv_sphere(20, 24, 0.7, (1.5, 0.2, -0.3))]
    glb = write_glb(tmp_path_factory.mktemp("glb") / "two_spheres.glb", meshes)
    return meshes, glb


@pytest.fixture(scope="session")
def default_scene():
    """assets/default.glb in one scene (pipelines and upload reused between tests)."""
    import tuvcast

    s = tuvcast.RaycastingScene()
    s.add_gltf(ASSETS / "default.glb")
    return s
