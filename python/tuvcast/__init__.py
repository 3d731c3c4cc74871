"""tuvcast: GPU ray casting with Open3D's ``RaycastingScene`` names.

Switch from Open3D with one import::

    import tuvcast
    scene = tuvcast.RaycastingScene()
    scene.add_triangles(vertices, triangles)          # (N, 3) float32, (M, 3) uint32
    rays = tuvcast.RaycastingScene.create_rays_pinhole(
        fov_deg=60, center=[0, 0, 0], eye=[2, 2, 2], up=[0, 1, 0],
        width_px=640, height_px=480)
    ans = scene.cast_rays(rays)                       # t_hit, geometry_ids, primitive_ids, ...

The work runs on a GPU through wgpu (Vulkan, Metal, DX12), or on the CPU through Mesa's
lavapipe (``WGPU_ADAPTER_NAME=llvmpipe``). Arrays come in and go out as numpy; the GIL is
released while the GPU works. See docs/python.md for the conventions and the differences from
Open3D.
"""

from __future__ import annotations

from typing import Any, overload

import numpy as np

from . import _tuvcast
from ._tuvcast import INVALID_ID, METHODS, Camera, GpuError

__all__ = ["RaycastingScene", "Camera", "GpuError", "INVALID_ID", "METHODS"]


class RaycastingScene(_tuvcast.NativeScene):
    """A scene of triangle meshes on one GPU device, queried with Open3D's names.

    ``RaycastingScene(nthreads=0, *, method="mt", accel="auto")``: the intersection method
    and acceleration every query uses unless its own ``method=`` or ``accel=`` says otherwise
    (names as the CLI's ``--method`` and ``--accel``; ``tuvcast.METHODS`` lists the methods).
    ``nthreads`` is Open3D's, accepted and unused: the device schedules the work.

    Geometry ids are the ``add_*`` calls' order (0, 1, ...); ``primitive_ids`` count triangles
    within each geometry; ``instance_ids`` number the placements across the scene (one per
    ``add_triangles`` call, one per glTF node instance).
    """

    INVALID_ID = INVALID_ID

    def add_triangles(self, vertex_positions: Any, triangle_indices: Any = None) -> int:
        """Adds a triangle mesh; returns its geometry id (0, 1, ... in ``add_*`` order).

        ``add_triangles(vertex_positions, triangle_indices)``: (N, 3) float32 and (M, 3)
        uint32 (int32 and int64 too); or, as Open3D's second overload,
        ``add_triangles(mesh)`` with an ``open3d.t.geometry.TriangleMesh`` (its
        ``vertex.positions`` and ``triangle.indices``).
        """
        if triangle_indices is None:
            mesh = vertex_positions
            try:
                vertex_positions = mesh.vertex.positions.numpy()
                triangle_indices = mesh.triangle.indices.numpy()
            except AttributeError:
                raise TypeError(
                    "add_triangles takes (vertex_positions, triangle_indices) or an "
                    "open3d.t.geometry.TriangleMesh"
                ) from None
        return super().add_triangles(vertex_positions, triangle_indices)

    @overload
    @staticmethod
    def create_rays_pinhole(
        intrinsic_matrix: Any, extrinsic_matrix: Any, width_px: int, height_px: int
    ) -> np.ndarray: ...

    @overload
    @staticmethod
    def create_rays_pinhole(
        fov_deg: float, center: Any, eye: Any, up: Any, width_px: int, height_px: int
    ) -> np.ndarray: ...

    @staticmethod
    def create_rays_pinhole(*args: Any, **kwargs: Any) -> np.ndarray:
        """Rays of a pinhole camera, ``(height_px, width_px, 6)`` float32, as Open3D's.

        Two forms, positional or by keyword, as Open3D's overloads:

        - ``create_rays_pinhole(intrinsic_matrix, extrinsic_matrix, width_px, height_px)``:
          3x3 intrinsics (pixel centres at ``col + 0.5``) and 4x4 world-to-camera (OpenCV
          frame: +X right, +Y down, +Z ahead);
        - ``create_rays_pinhole(fov_deg, center, eye, up, width_px, height_px)``: a
          horizontal field of view in degrees, a look-at placement.

        Directions are scaled to a unit component along the optical axis, so ``t_hit`` of
        these rays is the camera-space depth.
        """
        names_fov = ("fov_deg", "center", "eye", "up", "width_px", "height_px")
        names_k = ("intrinsic_matrix", "extrinsic_matrix", "width_px", "height_px")
        fov_form = "fov_deg" in kwargs or (
            bool(args) and isinstance(args[0], (int, float, np.floating, np.integer))
        )
        names = names_fov if fov_form else names_k
        if len(args) > len(names):
            raise TypeError(
                f"create_rays_pinhole takes at most {len(names)} arguments in this form"
            )
        bound = dict(zip(names, args))
        for k, v in kwargs.items():
            if k not in names:
                raise TypeError(f"create_rays_pinhole got an unexpected argument {k!r}")
            if k in bound:
                raise TypeError(f"create_rays_pinhole got {k!r} twice")
            bound[k] = v
        missing = [n for n in names if n not in bound]
        if missing:
            raise TypeError(f"create_rays_pinhole is missing {', '.join(missing)}")
        if fov_form:
            return _tuvcast.rays_from_fov(*(bound[n] for n in names_fov))
        return _tuvcast.rays_from_matrices(*(bound[n] for n in names_k))

    def __repr__(self) -> str:
        return (
            f"tuvcast.RaycastingScene({self.geometry_count} geometries, "
            f"{self.triangle_count} triangles, on {self.adapter_name()})"
        )

