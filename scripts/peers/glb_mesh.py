"""The peers' common reader: a GLB's triangles as Embree takes them, read by trimesh (an
independent glTF reader), flattened into one mesh in world space, unprocessed (no merging or
reordering, so triangle i is the file's triangle i)."""

import numpy as np


def read_glb(path):
    """(positions float32 (V, 3), triangles int32 (T, 3)) of the GLB at `path`."""
    import trimesh

    mesh = trimesh.load(path, force="scene", process=False).to_geometry()
    positions = np.ascontiguousarray(mesh.vertices, dtype=np.float32)
    triangles = np.ascontiguousarray(mesh.faces, dtype=np.int32)
    return positions, triangles
