#!/usr/bin/env python3
"""Generates tuvcast's small glTF 2.0 test assets into assets/ (Python 3 standard library only).

Run from anywhere: `python3 scripts/make_assets.py`. The output is deterministic (same bytes on
every run), so the generated files are committed and a re-run must leave `git status` clean.

One file per loader feature; assets/README.md (also written by this script, from ASSETS below)
lists what each file tests and how many triangles its default scene draws. The Rust tests
(tests/loader_assets.rs) hold the same facts; keep both in step when changing a file here.
"""

import base64
import json
import math
import os
import struct

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
OUT = os.path.join(ROOT, "assets")

# glTF constants
BYTE, UBYTE, SHORT, USHORT, UINT, FLOAT = 5120, 5121, 5122, 5123, 5125, 5126
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963
POINTS, LINES, LINE_LOOP, LINE_STRIP, TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN = range(7)
FMT = {BYTE: "b", UBYTE: "B", SHORT: "h", USHORT: "H", UINT: "I", FLOAT: "f"}
NCOMP = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}


def f32(x):
    """Rounds a Python float to the nearest f32, as stored in the buffer."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


# --------------------------------------------------------------------------------------------
# Building buffers, views and accessors
# --------------------------------------------------------------------------------------------


class Builder:
    """Accumulates one binary buffer plus the bufferViews and accessors that point into it."""

    def __init__(self):
        self.bin = bytearray()
        self.views = []
        self.accessors = []

    def pad(self, align=4):
        while len(self.bin) % align:
            self.bin.append(0)

    def view(self, data, stride=None, target=None, align=4):
        self.pad(align)
        v = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if stride is not None:
            v["byteStride"] = stride
        if target is not None:
            v["target"] = target
        self.bin += data
        self.views.append(v)
        return len(self.views) - 1

    def accessor(self, acc):
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def positions(self, pts):
        """A tightly packed FLOAT VEC3 accessor, with the min/max that POSITION requires."""
        data = b"".join(struct.pack("<3f", *p) for p in pts)
        view = self.view(data, target=ARRAY_BUFFER)
        return self.accessor(
            {
                "bufferView": view,
                "componentType": FLOAT,
                "count": len(pts),
                "type": "VEC3",
                "min": [min(f32(p[i]) for p in pts) for i in range(3)],
                "max": [max(f32(p[i]) for p in pts) for i in range(3)],
            }
        )

    def indices(self, idx, ctype=USHORT, lead_pad=0):
        """A SCALAR index accessor; `lead_pad` bytes in front exercise accessor.byteOffset."""
        fmt = FMT[ctype]
        data = bytes(lead_pad) + b"".join(struct.pack("<" + fmt, i) for i in idx)
        view = self.view(data, target=ELEMENT_ARRAY_BUFFER)
        acc = {
            "bufferView": view,
            "componentType": ctype,
            "count": len(idx),
            "type": "SCALAR",
            "min": [min(idx)],
            "max": [max(idx)],
        }
        if lead_pad:
            acc["byteOffset"] = lead_pad
        return self.accessor(acc)

    def buffer_entry(self, uri=None):
        b = {"byteLength": len(self.bin)}
        if uri is not None:
            b["uri"] = uri
        return b


def data_uri(data):
    return "data:application/octet-stream;base64," + base64.b64encode(bytes(data)).decode("ascii")


def gltf_doc(b, **fields):
    """A glTF document around builder `b` (buffers are added by the writers)."""
    doc = {"asset": {"version": "2.0", "generator": "tuvcast scripts/make_assets.py"}}
    doc.update(fields)
    if b is not None:
        if b.views:
            doc["bufferViews"] = b.views
        if b.accessors:
            doc["accessors"] = b.accessors
    return doc


def write_json(name, doc):
    path = os.path.join(OUT, name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write(json.dumps(doc, indent=1) + "\n")


def write_embedded(name, b, **fields):
    """Writes a .gltf with its buffer embedded as a base64 data URI."""
    doc = gltf_doc(b, **fields)
    b.pad()
    doc["buffers"] = [b.buffer_entry(data_uri(b.bin))]
    write_json(name, doc)


def write_external(name, b, bin_name, **fields):
    """Writes a .gltf plus the external .bin it names."""
    doc = gltf_doc(b, **fields)
    b.pad()
    doc["buffers"] = [b.buffer_entry(bin_name)]
    write_json(name, doc)
    with open(os.path.join(OUT, os.path.dirname(name), bin_name), "wb") as f:
        f.write(bytes(b.bin))


def glb_bytes(b, **fields):
    doc = gltf_doc(b, **fields)
    b.pad()
    doc["buffers"] = [b.buffer_entry()]
    js = json.dumps(doc, separators=(",", ":")).encode("utf-8")
    js += b" " * (-len(js) % 4)
    binc = bytes(b.bin) + bytes(-len(b.bin) % 4)
    total = 12 + 8 + len(js) + 8 + len(binc)
    out = struct.pack("<III", 0x46546C67, 2, total)
    out += struct.pack("<II", len(js), 0x4E4F534A) + js
    out += struct.pack("<II", len(binc), 0x004E4942) + binc
    return out


def write_bytes(name, data):
    path = os.path.join(OUT, name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data)


# --------------------------------------------------------------------------------------------
# Math helpers
# --------------------------------------------------------------------------------------------


def quat_axis_angle(axis, deg):
    x, y, z = axis
    n = math.sqrt(x * x + y * y + z * z)
    h = math.radians(deg) / 2
    s = math.sin(h) / n
    return [round(x * s, 9), round(y * s, 9), round(z * s, 9), round(math.cos(h), 9)]


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


def normalize(a):
    n = math.sqrt(dot(a, a))
    return [x / n for x in a]


def quat_from_basis(r, u, back):
    """Quaternion (x, y, z, w) of the rotation whose matrix columns are r, u, back."""
    m00, m10, m20 = r
    m01, m11, m21 = u
    m02, m12, m22 = back
    tr = m00 + m11 + m22
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        q = [(m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s, 0.25 * s]
    elif m00 > m11 and m00 > m22:
        s = math.sqrt(1.0 + m00 - m11 - m22) * 2
        q = [0.25 * s, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s]
    elif m11 > m22:
        s = math.sqrt(1.0 + m11 - m00 - m22) * 2
        q = [(m01 + m10) / s, 0.25 * s, (m12 + m21) / s, (m02 - m20) / s]
    else:
        s = math.sqrt(1.0 + m22 - m00 - m11) * 2
        q = [(m02 + m20) / s, (m12 + m21) / s, 0.25 * s, (m10 - m01) / s]
    return [round(c, 9) for c in q]


def look_at_quat(eye, target, up=(0.0, 1.0, 0.0)):
    f = normalize(sub(target, eye))
    r = normalize(cross(f, up))
    u = cross(r, f)
    return quat_from_basis(r, u, [-c for c in f])


def quat_rotate(q, v):
    x, y, z, w = q
    qv = [x, y, z]
    t = [2 * c for c in cross(qv, v)]
    c2 = cross(qv, t)
    return [v[i] + w * t[i] + c2[i] for i in range(3)]


# --------------------------------------------------------------------------------------------
# Shapes (all counter-clockwise seen from outside)
# --------------------------------------------------------------------------------------------


def icosphere(subdiv):
    t = (1 + math.sqrt(5)) / 2
    verts = [normalize(v) for v in [
        [-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0],
        [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
        [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1],
    ]]
    faces = [
        (0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11),
        (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6), (7, 1, 8),
        (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9),
        (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1),
    ]
    for _ in range(subdiv):
        cache = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                verts.append(normalize([(verts[a][i] + verts[b][i]) / 2 for i in range(3)]))
                cache[key] = len(verts) - 1
            return cache[key]

        new = []
        for a, b, c in faces:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = new
    return verts, [i for f in faces for i in f]


def cube(h=1.0):
    v = [[x, y, z] for z in (-h, h) for y in (-h, h) for x in (-h, h)]
    # vertex index = x + 2y + 4z with 0 = negative side
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    idx = []
    for a, b, c, d in quads:
        idx += [a, b, c, a, c, d]
    return v, idx


def torus(big_r, small_r, nu, nv):
    """Torus around the Y axis."""
    v = []
    for i in range(nu):
        a = 2 * math.pi * i / nu
        for j in range(nv):
            b = 2 * math.pi * j / nv
            rr = big_r + small_r * math.cos(b)
            v.append([rr * math.cos(a), small_r * math.sin(b), -rr * math.sin(a)])
    idx = []
    for i in range(nu):
        for j in range(nv):
            a = i * nv + j
            b = ((i + 1) % nu) * nv + j
            c = ((i + 1) % nu) * nv + (j + 1) % nv
            d = i * nv + (j + 1) % nv
            idx += [a, b, c, a, c, d]
    return v, idx


def quad_xy(x0, y0, x1, y1, z=0.0):
    return [[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]], [0, 1, 2, 0, 2, 3]


def shift(pts, d):
    return [[p[0] + d[0], p[1] + d[1], p[2] + d[2]] for p in pts]


def flat_tris(n, x0=0.0):
    """`n` separate non-indexed triangles in a row (3n vertices)."""
    pts = []
    for k in range(n):
        x = x0 + 1.2 * k
        pts += [[x, 0, 0], [x + 1, 0, 0], [x, 1, 0]]
    return pts


def prim(pos, indices=None, mode=None):
    p = {"attributes": {"POSITION": pos}}
    if indices is not None:
        p["indices"] = indices
    if mode is not None:
        p["mode"] = mode
    return p


ASYM = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]]

ASSETS = []  # (file, triangles, what it tests) for the README


def asset(name, tris, what):
    ASSETS.append((name, tris, what))


# --------------------------------------------------------------------------------------------
# The assets
# --------------------------------------------------------------------------------------------


def make_default():
    b = Builder()
    meshes, nodes = [], []

    def mesh(name, pts, idx):
        meshes.append({"name": name, "primitives": [prim(b.positions(pts), b.indices(idx))]})
        return len(meshes) - 1

    def node(**n):
        nodes.append(n)
        return len(nodes) - 1

    sv, si = icosphere(2)
    cv, ci = cube(1.0)
    tv, ti = torus(0.6, 0.22, 20, 10)
    gv, gi = [[-4, 0, 4], [4, 0, 4], [4, 0, -4], [-4, 0, -4]], [0, 1, 2, 0, 2, 3]
    m_sphere = mesh("icosphere", sv, si)
    m_cube = mesh("cube", cv, ci)
    m_torus = mesh("torus", tv, ti)
    m_ground = mesh("ground", gv, gi)
    m_flag = mesh("asym_triangle", ASYM, [0, 1, 2])

    # Objects spread along the camera's right axis (about (0.8, 0, -0.6)), in depth order
    # sphere, torus (front), cube, with the triangle standing behind, turned to face the camera.
    sphere = node(name="sphere", mesh=m_sphere, translation=[-1.4, 0.8, 1.0], scale=[0.8, 0.8, 0.8])
    cube_n = node(name="cube", mesh=m_cube, scale=[0.5, 0.5, 0.5])
    cube_pivot = node(name="cube_pivot", children=[cube_n], translation=[1.34, 0.5, -1.68],
                      rotation=quat_axis_angle((0, 1, 0), 30))
    torus_n = node(name="torus", mesh=m_torus, translation=[0.62, 0.82, 0.36],
                   rotation=quat_axis_angle((1, 0, 0), 90))
    flag = node(name="asym_triangle", mesh=m_flag, translation=[-2.76, 0.0, -1.48],
                rotation=quat_axis_angle((0, 1, 0), 37), scale=[1.5, 1.5, 1.5])
    objects = node(name="objects", children=[sphere, cube_pivot, torus_n, flag],
                   translation=[0.0, 0.0, 0.3])
    ground = node(name="ground", mesh=m_ground)
    eye, target = [3.5, 2.7, 4.7], [0.0, 0.6, 0.0]
    cam = node(name="default_camera", camera=0, translation=eye, rotation=look_at_quat(eye, target))
    root = node(name="root", children=[ground, objects, cam])
    mesh_pts = {m_sphere: sv, m_cube: cv, m_torus: tv, m_flag: ASYM}
    check_framing(nodes, root, mesh_pts, cam, yfov=0.75, aspect=1.5)

    tris = (len(si) + len(ci) + len(ti) + len(gi) + 3) // 3
    data = glb_bytes(
        b,
        scene=0,
        scenes=[{"name": "default", "nodes": [root]}],
        nodes=nodes,
        meshes=meshes,
        cameras=[{"name": "default", "type": "perspective",
                  "perspective": {"yfov": 0.75, "aspectRatio": 1.5, "znear": 0.1, "zfar": 100.0}}],
    )
    write_bytes("default.glb", data)
    asset("default.glb", tris,
          "Bundled default scene of `tuvcast render`: icosphere (subdiv 2), cube, torus, ground "
          "plane and an asymmetric triangle, placed by nested TRS nodes; perspective camera "
          "`default`. GLB container.")


def make_triangle_asym():
    b = Builder()
    pos = b.positions(ASYM)
    eye = [0.7, 0.35, 3.0]
    write_embedded(
        "triangle_asym.gltf", b,
        scene=0,
        scenes=[{"nodes": [0, 1]}],
        nodes=[{"name": "triangle", "mesh": 0},
               {"name": "front_node", "camera": 0, "translation": eye}],
        meshes=[{"name": "asym", "primitives": [prim(pos)]}],
        cameras=[{"name": "front", "type": "perspective",
                  "perspective": {"yfov": 0.7, "aspectRatio": 1.0, "znear": 0.1, "zfar": 10.0}}],
    )
    asset("triangle_asym.gltf", 1,
          "One asymmetric triangle A=(0,0,0), B=(2,0,0), C=(0,1,0) (non-indexed, data URI), "
          "camera `front` at (0.7, 0.35, 3) looking down -Z. Pins barycentric (u, v) order.")


# Shuffled storage: stored[k] = zigzag[PERM[k]], so the index list that restores the zigzag is
# the inverse permutation. The Rust tests hardcode the resulting index lists.
STRIP_PERM = [4, 0, 6, 2, 5, 1, 3]
FAN_PERM = [3, 6, 0, 5, 1, 4, 2]


def shuffled(points, perm):
    stored = [points[j] for j in perm]
    inv = [perm.index(j) for j in range(len(points))]
    return stored, inv


def zigzag(n, x0=0.0, y0=0.0):
    return [[x0 + (k // 2), y0 + (1 if k % 2 == 0 else 0), 0.0] for k in range(n)]


def make_strip():
    b = Builder()
    p0 = b.positions(zigzag(6))
    stored, idx = shuffled(zigzag(7, 0.0, -2.0), STRIP_PERM)
    assert idx == [1, 5, 3, 6, 0, 4, 2], idx
    p1 = b.positions(stored)
    i1 = b.indices(idx, USHORT)
    write_embedded(
        "strip.gltf", b,
        scene=0, scenes=[{"nodes": [0]}], nodes=[{"mesh": 0}],
        meshes=[{"name": "strips", "primitives": [prim(p0, mode=TRIANGLE_STRIP),
                                                  prim(p1, i1, mode=TRIANGLE_STRIP)]}],
    )
    asset("strip.gltf", 9,
          "TRIANGLE_STRIP (mode 5): primitive 0 non-indexed, 6 vertices (4 triangles); primitive 1 "
          "indexed (UNSIGNED_SHORT) [1,5,3,6,0,4,2] over shuffled vertices (5 triangles).")


def fan_points(n, c):
    pts = [list(c)]
    for k in range(n - 1):
        a = math.pi * k / (n - 2)
        pts.append([c[0] + math.cos(a), c[1] + math.sin(a), c[2]])
    return pts


def make_fan():
    b = Builder()
    p0 = b.positions(fan_points(6, (0.0, 0.0, 0.0)))
    stored, idx = shuffled(fan_points(7, (3.0, 0.0, 0.0)), FAN_PERM)
    assert idx == [2, 4, 6, 0, 5, 3, 1], idx
    p1 = b.positions(stored)
    i1 = b.indices(idx, UBYTE)
    write_embedded(
        "fan.gltf", b,
        scene=0, scenes=[{"nodes": [0]}], nodes=[{"mesh": 0}],
        meshes=[{"name": "fans", "primitives": [prim(p0, mode=TRIANGLE_FAN),
                                                prim(p1, i1, mode=TRIANGLE_FAN)]}],
    )
    asset("fan.gltf", 9,
          "TRIANGLE_FAN (mode 6): primitive 0 non-indexed, 6 vertices (4 triangles); primitive 1 "
          "indexed (UNSIGNED_BYTE) [2,4,6,0,5,3,1] over shuffled vertices (5 triangles).")


def make_indices():
    b = Builder()
    # u8: 1 triangle, accessor.byteOffset = 1 inside its view
    p0 = b.positions([[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    i0 = b.indices([2, 0, 1], UBYTE, lead_pad=1)
    # u16: 2 triangles
    p1 = b.positions(quad_xy(2, 0, 3, 1)[0])
    i1 = b.indices([3, 1, 2, 1, 3, 0], USHORT)
    # u32: 3 triangles; positions interleaved with a second VEC3 (byteStride 24)
    pts = [[4, 0, 0], [5, 0, 0], [6, 0, 0], [4, 1, 0], [5, 1, 0]]
    inter = b"".join(struct.pack("<6f", *p, 0.0, 0.0, 1.0) for p in pts)
    view = b.view(inter, stride=24, target=ARRAY_BUFFER)
    p2 = b.accessor({"bufferView": view, "componentType": FLOAT, "count": len(pts), "type": "VEC3",
                     "min": [4.0, 0.0, 0.0], "max": [6.0, 1.0, 0.0]})
    n2 = b.accessor({"bufferView": view, "byteOffset": 12, "componentType": FLOAT,
                     "count": len(pts), "type": "VEC3"})
    i2 = b.indices([0, 1, 4, 1, 2, 4, 0, 4, 3], UINT)
    # non-indexed: 4 triangles
    p3 = b.positions(flat_tris(4, 8.0))
    prims = [prim(p0, i0), prim(p1, i1), prim(p2, i2), prim(p3)]
    prims[2]["attributes"]["NORMAL"] = n2
    write_embedded(
        "indices_u8_u16_u32.gltf", b,
        scene=0, scenes=[{"nodes": [0]}], nodes=[{"mesh": 0}],
        meshes=[{"name": "index_types", "primitives": prims}],
    )
    asset("indices_u8_u16_u32.gltf", 10,
          "Index component types: UNSIGNED_BYTE [2,0,1] at accessor byteOffset 1 (1 triangle), "
          "UNSIGNED_SHORT [3,1,2,1,3,0] (2), UNSIGNED_INT [0,1,4,1,2,4,0,4,3] with positions "
          "interleaved at byteStride 24 (3), and a non-indexed primitive (4).")


def make_sparse():
    b = Builder()
    off = [-2.0, 0.0, 0.0]
    base = shift([[7, 7, 7], [1, 0, 0], [9, 9, 9], [0, 1, 0]], off)
    final = shift([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], off)
    bview = b.view(b"".join(struct.pack("<3f", *p) for p in base), target=ARRAY_BUFFER)
    sidx = b.view(bytes([0, 2]), align=4)
    sval = b.view(b"".join(struct.pack("<3f", *p) for p in (final[0], final[2])))
    p0 = b.accessor({
        "bufferView": bview, "componentType": FLOAT, "count": 4, "type": "VEC3",
        "min": [min(p[i] for p in final) for i in range(3)],
        "max": [max(p[i] for p in final) for i in range(3)],
        "sparse": {"count": 2, "indices": {"bufferView": sidx, "componentType": UBYTE},
                   "values": {"bufferView": sval}},
    })
    i0 = b.indices([0, 1, 2, 0, 2, 3], USHORT)
    # no bufferView: all zeros, then two values substituted
    sidx1 = b.view(struct.pack("<2I", 1, 2))
    sval1 = b.view(struct.pack("<6f", 1, 0, 0, 0, 1, 0))
    p1 = b.accessor({
        "componentType": FLOAT, "count": 3, "type": "VEC3",
        "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0],
        "sparse": {"count": 2, "indices": {"bufferView": sidx1, "componentType": UINT},
                   "values": {"bufferView": sval1}},
    })
    write_embedded(
        "sparse.gltf", b,
        scene=0, scenes=[{"nodes": [0]}], nodes=[{"mesh": 0}],
        meshes=[{"name": "sparse", "primitives": [prim(p0, i0), prim(p1)]}],
    )
    asset("sparse.gltf", 3,
          "Sparse accessors. Primitive 0: base positions (7,7,7),(1,0,0),(9,9,9),(0,1,0) shifted by "
          "x-2, UNSIGNED_BYTE sparse indices [0,2] give (-2,0,0),(-1,0,0),(-1,1,0),(-2,1,0) "
          "(2 triangles). Primitive 1: no bufferView (zeros) + UNSIGNED_INT sparse [1,2] gives "
          "(0,0,0),(1,0,0),(0,1,0) (1 triangle).")


# (mesh name, component type, normalized, raw vertices, node scale, node translation)
QUANT = [
    ("short_norm", SHORT, True, [(-32768, 0, 8192), (32767, 0, 0), (0, 16384, -16384)], 0.5, 0.0),
    ("byte_norm", BYTE, True, [(-128, 0, 32), (127, 0, 0), (0, 64, -64)], 0.5, 3.0),
    ("ushort_norm", USHORT, True, [(0, 0, 16384), (65535, 0, 0), (0, 32768, 0)], 1.0, 6.0),
    ("ushort", USHORT, False, [(0, 0, 250), (1000, 0, 0), (0, 500, 0)], 0.001, 9.0),
    ("byte", BYTE, False, [(-3, 0, 1), (3, 0, 0), (0, 2, -2)], 0.25, 12.0),
    ("ubyte_norm", UBYTE, True, [(0, 0, 51), (255, 0, 0), (0, 255, 0)], 1.0, 15.0),
    ("short", SHORT, False, [(-100, 0, 25), (100, 0, 0), (0, 50, -50)], 0.01, 18.0),
]


def make_quantized():
    b = Builder()
    meshes, nodes = [], []
    for name, ct, norm, raw, scale, tx in QUANT:
        fmt = FMT[ct]
        size = struct.calcsize(fmt) * 3
        stride = (size + 3) // 4 * 4  # KHR_mesh_quantization: 4-byte aligned elements
        data = b"".join(struct.pack("<3" + fmt, *v) + bytes(stride - size) for v in raw)
        view = b.view(data, stride=stride, target=ARRAY_BUFFER)
        acc = {"bufferView": view, "componentType": ct, "count": 3, "type": "VEC3",
               "min": [min(v[i] for v in raw) for i in range(3)],
               "max": [max(v[i] for v in raw) for i in range(3)]}
        if norm:
            acc["normalized"] = True
        meshes.append({"name": name, "primitives": [prim(b.accessor(acc))]})
        nodes.append({"name": name, "mesh": len(meshes) - 1, "translation": [tx, 0.0, 0.0],
                      "scale": [scale] * 3})
    write_embedded(
        "quantized.gltf", b,
        extensionsUsed=["KHR_mesh_quantization"],
        extensionsRequired=["KHR_mesh_quantization"],
        scene=0, scenes=[{"nodes": list(range(len(nodes)))}], nodes=nodes, meshes=meshes,
    )
    asset("quantized.gltf", len(QUANT),
          "KHR_mesh_quantization (used and required): one triangle per position type: SHORT, "
          "BYTE, UNSIGNED_SHORT, UNSIGNED_BYTE normalized, and UNSIGNED_SHORT, BYTE, SHORT not "
          "normalized, at byteStride 8 or 4 (includes -32768 and -128, which clamp to -1); each "
          "node's scale undoes the quantization.")


TRS_ROOT = {"translation": [1.0, 2.0, 3.0], "rotation": quat_axis_angle((0, 0, 1), 90),
            "scale": [2.0, 2.0, 2.0]}
# column-major: rotation of +90 degrees about X, non-uniform scale (1, 3, 1), translation (0.5, 0, 1)
CHILD_MATRIX = [1, 0, 0, 0,
                0, 0, 3, 0,
                0, -1, 0, 0,
                0.5, 0, 1, 1]


def make_transforms():
    b = Builder()
    p0 = b.positions(ASYM)
    qv, qi = quad_xy(0, 0, 1, 1)
    p1 = b.positions(qv)
    i1 = b.indices(qi)
    nodes = [
        dict(name="root_trs", children=[1, 3], **TRS_ROOT),
        {"name": "child_matrix", "mesh": 0, "matrix": CHILD_MATRIX},
        {"name": "second_instance", "mesh": 0, "translation": [-4.0, 0.0, 0.0]},
        {"name": "mirror", "mesh": 1, "translation": [0.0, -1.0, 0.0], "scale": [-1.0, 1.0, 1.0]},
        {"name": "double_negative", "mesh": 1, "translation": [0.0, 5.0, 0.0],
         "scale": [-1.0, -1.0, 1.0]},
    ]
    write_embedded(
        "transforms.gltf", b,
        scene=0, scenes=[{"nodes": [0, 2, 4]}], nodes=nodes,
        meshes=[{"name": "asym", "primitives": [prim(p0)]},
                {"name": "quad", "primitives": [prim(p1, i1)]}],
    )
    asset("transforms.gltf", 6,
          "Node transforms: `root_trs` (TRS, 90 degrees about Z, scale 2) > `child_matrix` "
          "(column-major matrix) draws mesh 0, which `second_instance` draws again; `mirror` "
          "(scale (-1,1,1) under root_trs: negative determinant) and `double_negative` (scale "
          "(-1,-1,1): positive determinant, not mirrored) draw mesh 1.")


def make_multi_scene():
    b = Builder()
    qv, qi = quad_xy(0, 0, 1, 1)
    m0 = prim(b.positions(qv), b.indices(qi))
    m1 = prim(b.positions(flat_tris(3)))
    m2 = prim(b.positions(flat_tris(5)))
    m3 = prim(b.positions(flat_tris(7)))
    write_embedded(
        "multi_scene.gltf", b,
        scene=1,
        scenes=[{"name": "first", "nodes": [0]}, {"name": "second", "nodes": [3]}],
        nodes=[{"name": "quad", "mesh": 0},
               {"name": "three", "mesh": 1},
               {"name": "orphan", "mesh": 2},
               {"name": "group", "children": [1], "translation": [0.0, 2.0, 0.0]}],
        meshes=[{"name": "quad_2", "primitives": [m0]},
                {"name": "tris_3", "primitives": [m1]},
                {"name": "orphan_5", "primitives": [m2]},
                {"name": "unused_7", "primitives": [m3]}],
    )
    asset("multi_scene.gltf", 3,
          "Two scenes, `scene: 1` the default: scene 0 draws mesh 0 (2 triangles), scene 1 draws "
          "mesh 1 (3 triangles) through a group node. Mesh 2 (5) hangs on a node outside every "
          "scene and mesh 3 (7) on no node: neither may be loaded.")


CAMERAS = [
    {"name": "persp_aspect", "type": "perspective",
     "perspective": {"yfov": 0.6, "aspectRatio": 1.5, "znear": 0.1, "zfar": 100.0}},
    {"name": "persp_noaspect", "type": "perspective",
     "perspective": {"yfov": 1.0, "znear": 0.05}},
    {"name": "ortho", "type": "orthographic",
     "orthographic": {"xmag": 2.0, "ymag": 1.5, "znear": 0.01, "zfar": 50.0}},
    {"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}},
]


def make_cameras():
    b = Builder()
    qv, qi = quad_xy(-1, -1, 1, 1)
    m0 = prim(b.positions(qv), b.indices(qi))
    nodecam_eye = [3.0, 3.0, 3.0]
    nodes = [
        {"name": "model", "mesh": 0},
        {"name": "rig", "translation": [0.0, 1.0, 0.0], "rotation": quat_axis_angle((0, 1, 0), 90),
         "children": [2, 3]},
        {"name": "cam_persp_node", "camera": 0, "translation": [0.0, 0.0, 5.0]},
        {"name": "ortho_parent", "translation": [1.0, 0.0, 0.0], "scale": [2.0, 2.0, 2.0],
         "children": [4]},
        {"name": "cam_ortho_node", "camera": 2, "translation": [0.0, 0.0, 4.0],
         "rotation": quat_axis_angle((1, 0, 0), -30)},
        {"name": "cam_noaspect_node", "camera": 1, "translation": [0.0, 0.0, 10.0]},
        {"name": "nodecam", "camera": 3, "translation": nodecam_eye,
         "rotation": look_at_quat(nodecam_eye, [0.0, 0.0, 0.0])},
        {"name": "orphan_cam", "camera": 0, "translation": [0.0, 0.0, -7.0]},
    ]
    write_embedded(
        "cameras.gltf", b,
        scene=0, scenes=[{"nodes": [0, 1, 5, 6]}], nodes=nodes,
        meshes=[{"name": "quad", "primitives": [m0]}], cameras=CAMERAS,
    )
    asset("cameras.gltf", 2,
          "Cameras: `persp_aspect` (yfov 0.6, aspectRatio 1.5) on node 2 under `rig` (translation "
          "(0,1,0), 90 degrees about Y): world eye (5,1,0); `ortho` (xmag 2, ymag 1.5) on node 4 "
          "under `ortho_parent` (scale 2, itself under `rig`): eye (8,1,-1), scale removed; `persp_noaspect` (yfov 1, "
          "no aspectRatio, no zfar) at (0,0,10); an unnamed camera on node `nodecam` at (3,3,3) "
          "looking at the origin (takes the node's name). `orphan_cam` is outside the scene.")


def make_external():
    b = Builder()
    cv, ci = cube(0.5)
    m0 = prim(b.positions(cv), b.indices(ci))
    write_external(
        "external_bin.gltf", b, "external_bin.bin",
        scene=0, scenes=[{"nodes": [0]}], nodes=[{"name": "cube", "mesh": 0}],
        meshes=[{"name": "cube", "primitives": [m0]}],
    )
    asset("external_bin.gltf", 12, "Cube (12 triangles) whose buffer is the external file "
          "`external_bin.bin` (relative URI).")


def make_points_lines():
    b = Builder()
    qv, qi = quad_xy(0, 0, 1, 1)
    tri = prim(b.positions(qv), b.indices(qi))
    pts = b.positions([[2, 0, 0], [3, 0, 0], [3, 1, 0], [2, 1, 0]])
    prims = [tri] + [prim(pts, mode=m) for m in (POINTS, LINES, LINE_LOOP, LINE_STRIP)]
    write_embedded(
        "points_lines.gltf", b,
        scene=0, scenes=[{"nodes": [0]}], nodes=[{"mesh": 0}],
        meshes=[{"name": "mixed", "primitives": prims}],
    )
    asset("points_lines.gltf", 2, "Primitive 0 is TRIANGLES (2 triangles); primitives 1-4 are "
          "POINTS, LINES, LINE_LOOP and LINE_STRIP, which are skipped (with one warning).")


def make_no_triangles():
    b = Builder()
    pts = b.positions([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]])
    write_embedded(
        "no_triangles.gltf", b,
        scene=0, scenes=[{"nodes": [0]}], nodes=[{"mesh": 0}],
        meshes=[{"name": "points", "primitives": [prim(pts, mode=POINTS)]}],
    )
    asset("no_triangles.gltf", 0, "The scene draws only POINTS: loads with a warning and "
          "renders an all-miss image.")


BROKEN = []  # (file, expected error, why)


def broken(name, err, why):
    BROKEN.append(("broken/" + name, err, why))


def simple_tri_doc(b, pos, indices=None, **extra):
    p = prim(pos, indices)
    fields = dict(scene=0, scenes=[{"nodes": [0]}], nodes=[{"mesh": 0}],
                  meshes=[{"primitives": [p]}])
    fields.update(extra)
    return fields


def make_broken():
    # A valid cube GLB, cut in half.
    b = Builder()
    cv, ci = cube(0.5)
    full = glb_bytes(b, **simple_tri_doc(b, b.positions(cv), b.indices(ci)))
    write_bytes("broken/truncated.glb", full[: len(full) // 2])
    broken("truncated.glb", "InvalidGltf", "A valid cube GLB cut to half its length: the header "
           "length and chunk lengths run past the end of the file.")

    write_bytes("broken/not_gltf.gltf",
                b"This is not a glTF file.\nIt is plain text with a .gltf name, and no JSON.\n")
    broken("not_gltf.gltf", "InvalidGltf", "Plain text, not JSON.")

    b = Builder()
    write_embedded("broken/index_oob.gltf", b,
                   **simple_tri_doc(b, b.positions(ASYM), b.indices([0, 1, 3])))
    broken("index_oob.gltf", "BadScene", "Index 3 with only 3 vertices.")

    b = Builder()
    pos = b.positions(ASYM + [[1.0, 1.0, 0.0]])
    b.views[-1]["byteLength"] = 36  # 3 vertices' worth, but the accessor says 4
    write_embedded("broken/accessor_oob.gltf", b, **simple_tri_doc(b, pos, b.indices([0, 1, 2])))
    broken("accessor_oob.gltf", "BadScene", "POSITION accessor of 4 VEC3 (48 bytes) in a "
           "36-byte bufferView.")

    b = Builder()
    view = b.view(struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, float("nan"), 0), target=ARRAY_BUFFER)
    pos = b.accessor({"bufferView": view, "componentType": FLOAT, "count": 3, "type": "VEC3"})
    write_embedded("broken/nan_position.gltf", b, **simple_tri_doc(b, pos))
    broken("nan_position.gltf", "BadScene", "Vertex 2 has y = NaN; POSITION min/max are omitted "
           "so only the data reveals it.")

    b = Builder()
    pos = b.positions(ASYM)
    write_embedded("broken/cycle.gltf", b, scene=0, scenes=[{"nodes": [0]}],
                   nodes=[{"name": "a", "children": [1]}, {"name": "b", "children": [0], "mesh": 0}],
                   meshes=[{"primitives": [prim(pos)]}])
    broken("cycle.gltf", "BadScene", "Node 0 -> node 1 -> node 0.")

    b = Builder()
    dv = b.view(bytes(range(16)))
    pos = b.accessor({"componentType": FLOAT, "count": 3, "type": "VEC3",
                      "min": [0.0, 0.0, 0.0], "max": [2.0, 1.0, 0.0]})
    idx = b.accessor({"componentType": USHORT, "count": 3, "type": "SCALAR"})
    p = prim(pos, idx)
    p["extensions"] = {"KHR_draco_mesh_compression": {"bufferView": dv, "attributes": {"POSITION": 0}}}
    write_embedded("broken/draco_required.gltf", b, scene=0, scenes=[{"nodes": [0]}],
                   nodes=[{"mesh": 0}], meshes=[{"primitives": [p]}],
                   extensionsUsed=["KHR_draco_mesh_compression"],
                   extensionsRequired=["KHR_draco_mesh_compression"])
    broken("draco_required.gltf", "UnsupportedExtension", "KHR_draco_mesh_compression in "
           "extensionsRequired.")

    b = Builder()
    comp = b.view(bytes(range(20)))
    view = b.view(bytes(36), target=ARRAY_BUFFER)
    b.views[view]["extensions"] = {"EXT_meshopt_compression": {
        "buffer": 0, "byteOffset": b.views[comp]["byteOffset"], "byteLength": 20,
        "byteStride": 12, "count": 3, "mode": "ATTRIBUTES"}}
    pos = b.accessor({"bufferView": view, "componentType": FLOAT, "count": 3, "type": "VEC3",
                      "min": [0.0, 0.0, 0.0], "max": [2.0, 1.0, 0.0]})
    write_embedded("broken/meshopt_required.gltf", b, **simple_tri_doc(
        b, pos, extensionsUsed=["EXT_meshopt_compression"],
        extensionsRequired=["EXT_meshopt_compression"]))
    broken("meshopt_required.gltf", "UnsupportedExtension", "EXT_meshopt_compression in "
           "extensionsRequired.")

    b = Builder()
    pos = b.positions(ASYM)
    doc = gltf_doc(b, **simple_tri_doc(b, pos))
    doc["buffers"] = [{"byteLength": len(b.bin), "uri": "missing_bin.bin"}]
    write_json("broken/missing_bin.gltf", doc)
    broken("missing_bin.gltf", "Buffer", "Buffer 0 is `missing_bin.bin`, which does not exist.")

    b = Builder()
    pos = b.positions(ASYM)
    doc = gltf_doc(b, **simple_tri_doc(b, pos))
    doc["buffers"] = [{"byteLength": len(b.bin),
                       "uri": "data:application/octet-stream;base64,@@not*base64@@"}]
    write_json("broken/bad_base64.gltf", doc)
    broken("bad_base64.gltf", "Buffer", "Buffer 0 is a data URI whose payload is not base64.")


def write_readme():
    lines = [
        "# tuvcast test assets",
        "",
        "Generated by `scripts/make_assets.py` (Python 3, standard library only); do not edit by",
        "hand: change the script and re-run it. The output is deterministic, so a re-run leaves",
        "`git status` clean. `tests/loader_assets.rs` checks every file against these facts and",
        "against an independent triangle counter (`tests/common/gltf_count.rs`).",
        "",
        "Triangles are those the default scene draws, counting each node instance.",
        "",
        "| File | Triangles | Tests |",
        "| --- | ---: | --- |",
    ]
    for name, tris, what in ASSETS:
        lines.append(f"| `{name}` | {tris} | {what} |")
    lines += [
        "",
        "## Broken files",
        "",
        "Each must fail to load with the given `tuvcast::Error` variant, and the message must name",
        "the file.",
        "",
        "| File | Error | Why |",
        "| --- | --- | --- |",
    ]
    for name, err, why in BROKEN:
        lines.append(f"| `{name}` | `{err}` | {why} |")
    with open(os.path.join(OUT, "README.md"), "w", encoding="utf-8", newline="\n") as f:
        f.write("\n".join(lines) + "\n")


def trs_matrix(n):
    """Row-major 3x4 [R*S | t] of a node (TRS or matrix)."""
    if "matrix" in n:
        m = n["matrix"]
        return [[m[c * 4 + r] for c in range(4)] for r in range(3)]
    x, y, z, w = n.get("rotation", [0, 0, 0, 1])
    rot = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
           [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
           [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    s = n.get("scale", [1, 1, 1])
    t = n.get("translation", [0, 0, 0])
    return [[rot[r][c] * s[c] for c in range(3)] + [t[r]] for r in range(3)]


def mat_mul(a, b):
    out = []
    for r in range(3):
        row = [sum(a[r][k] * b[k][c] for k in range(3)) for c in range(4)]
        row[3] += a[r][3]
        out.append(row)
    return out


def apply(m, p):
    return [sum(m[r][c] * p[c] for c in range(3)) + m[r][3] for r in range(3)]


def check_framing(nodes, root, mesh_pts, cam_node, yfov, aspect):
    """Asserts that the camera sees every object vertex inside the central 90% of its frame (a
    cheap stand-in for looking at the picture; the ground plane may run off the edges)."""
    world = {}

    def walk(i, parent):
        world[i] = mat_mul(parent, trs_matrix(nodes[i]))
        for c in nodes[i].get("children", []):
            walk(c, world[i])

    walk(root, [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]])
    cam = world[cam_node]
    eye = [cam[r][3] for r in range(3)]
    axes = [[cam[r][c] for r in range(3)] for c in range(3)]  # right, up, back
    tan_v = math.tan(yfov / 2)
    tan_h = tan_v * aspect
    for i, n in enumerate(nodes):
        for p in mesh_pts.get(n.get("mesh"), []):
            d = sub(apply(world[i], p), eye)
            zc = -dot(d, axes[2])
            x, y = dot(d, axes[0]) / zc / tan_h, dot(d, axes[1]) / zc / tan_v
            assert zc > 0 and abs(x) < 0.9 and abs(y) < 0.9, (n.get("name"), p, x, y)


def main():
    make_default()
    make_triangle_asym()
    make_strip()
    make_fan()
    make_indices()
    make_sparse()
    make_quantized()
    make_transforms()
    make_multi_scene()
    make_cameras()
    make_external()
    make_points_lines()
    make_no_triangles()
    make_broken()
    write_readme()


if __name__ == "__main__":
    main()
