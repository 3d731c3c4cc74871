"""What the peer scripts read, written once: a GLB's triangles as Embree takes them (read by
trimesh, an independent glTF reader, flattened into one mesh in world space, unprocessed: no
merging or reordering, so triangle i is the file's triangle i), and the pixel rays of a
render.json camera."""

import sys

import numpy as np


def read_glb(path):
    """(positions float32 (V, 3), triangles int32 (T, 3)) of the GLB at `path`."""
    import trimesh

    mesh = trimesh.load(path, force="scene", process=False).to_geometry()
    positions = np.ascontiguousarray(mesh.vertices, dtype=np.float32)
    triangles = np.ascontiguousarray(mesh.faces, dtype=np.int32)
    return positions, triangles


def pixel_rays(cam):
    """Origins and unit directions (f32, H*W x 3), row-major from the top, by the README's
    conventions, written element-wise (no matrix product: with
    OpenBLAS on a busy 2-core machine its product took seconds at 2048x1536)."""
    c = cam["camera"]
    if c["projection"] != "perspective":
        sys.exit("only perspective cameras are supported")
    w, h = cam["image"]["width"], cam["image"]["height"]
    p = c["params"]
    c2w = np.array(c["cam_to_world_opencv"], dtype=np.float64)
    x = ((np.arange(w, dtype=np.float64) - p["cx"]) / p["fx"])[None, :]
    y = ((np.arange(h, dtype=np.float64) - p["cy"]) / p["fy"])[:, None]
    d = np.empty((h, w, 3), np.float64)
    for k in range(3):
        d[..., k] = c2w[k, 0] * x + c2w[k, 1] * y + c2w[k, 2]
    d /= np.sqrt((d * d).sum(axis=-1, keepdims=True))
    d = d.reshape(-1, 3).astype(np.float32)
    o = np.empty_like(d)
    o[:] = c2w[:3, 3].astype(np.float32)
    return o, d
