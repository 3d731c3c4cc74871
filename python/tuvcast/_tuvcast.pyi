"""Type stubs of the compiled module ``tuvcast._tuvcast`` (python/src/)."""

from os import PathLike
from typing import Dict, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

ArrayLike = Union[npt.ArrayLike, np.ndarray]

INVALID_ID: int
"""``2**32 - 1``: the id of a miss (``geometry_ids``, ``primitive_ids``, ``instance_ids``)."""

METHODS: Sequence[str]
"""The intersection methods' names, for ``method=``."""

class GpuError(RuntimeError):
    """The GPU, its driver or its limits refused the work."""

class Camera:
    """A camera for ``RaycastingScene.render``: placement and projection."""

    @staticmethod
    def look_at(
        eye: ArrayLike,
        center: ArrayLike,
        up: Optional[ArrayLike] = None,
        fov_deg: float = 45.0,
    ) -> "Camera":
        """A pinhole at ``eye`` looking at ``center``, ``up`` up in the image (default
        +Y), with a vertical field of view of ``fov_deg`` degrees."""
    @staticmethod
    def from_matrices(intrinsic_matrix: ArrayLike, extrinsic_matrix: ArrayLike) -> "Camera":
        """A pinhole from Open3D's matrices (3x3 K, 4x4 world-to-camera), as
        ``create_rays_pinhole`` takes them."""

class NativeScene:
    """The compiled base of ``tuvcast.RaycastingScene``."""

    def __init__(self, nthreads: int = 0, *, method: str = "mt", accel: str = "auto") -> None:
        """``nthreads`` is Open3D's, accepted and unused."""
    def add_triangles(self, vertex_positions: ArrayLike, triangle_indices: ArrayLike) -> int:
        """Adds a mesh: ``vertex_positions`` (N, 3) float32, ``triangle_indices`` (M, 3)
        uint32, int32 or int64. Returns its geometry id."""
    def add_gltf(self, path: Union[str, PathLike[str]], scene: Optional[int] = None) -> int:
        """Adds glTF scene ``scene`` of the file (default: its default scene) as one
        geometry. Returns its geometry id."""
    def cast_rays(
        self,
        rays: ArrayLike,
        nthreads: int = 0,
        *,
        method: Optional[str] = None,
        accel: Optional[str] = None,
    ) -> Dict[str, np.ndarray]:
        """The nearest hit of each ray of ``rays`` (float32 ``(..., 6)`` or ``(..., 8)``):
        ``t_hit``, ``geometry_ids``, ``primitive_ids``, ``primitive_uvs``,
        ``primitive_normals``, ``instance_ids``."""
    def test_occlusions(
        self,
        rays: ArrayLike,
        tnear: float = 0.0,
        tfar: float = float("inf"),
        nthreads: int = 0,
        *,
        method: Optional[str] = None,
        accel: Optional[str] = None,
    ) -> np.ndarray:
        """Per ray, whether anything lies in ``(tnear, tfar)`` (both exclusive; ``(..., 8)``
        rays: their own range narrowed to it), with early exit: bool, the rays' leading
        shape."""
    def count_intersections(
        self,
        rays: ArrayLike,
        nthreads: int = 0,
        *,
        method: Optional[str] = None,
        accel: Optional[str] = None,
    ) -> np.ndarray:
        """Per ray, the surface crossings in its range (once each across shared edges and
        vertices with ``method="watertight"``): int32, the rays' leading shape."""
    def list_intersections(
        self,
        rays: ArrayLike,
        nthreads: int = 0,
        *,
        method: Optional[str] = None,
        accel: Optional[str] = None,
    ) -> Dict[str, np.ndarray]:
        """Every crossing of every ray, sorted per ray by (t, id), as flat arrays:
        ``ray_splits`` (rays + 1), ``ray_ids`` (into the flattened rays), ``t_hit``,
        ``geometry_ids``, ``primitive_ids``, ``primitive_uvs`` ``(M, 2)``,
        ``instance_ids``."""
    def compute_occupancy(
        self,
        query_points: ArrayLike,
        nthreads: int = 0,
        nsamples: int = 1,
        *,
        method: Optional[str] = None,
        accel: Optional[str] = None,
    ) -> np.ndarray:
        """Inside (1.0) or outside (0.0) per point of ``query_points`` (float32
        ``(..., 3)``): one ray's crossing parity for a closed scene, else a vote of
        ``nsamples`` (odd) rays; float32, the points' leading shape."""
    def occupancy_method(self, nsamples: int = 1) -> str:
        """How ``compute_occupancy(..., nsamples)`` decides here: ``"parity"`` or
        ``"vote"``."""
    def compute_distance(
        self, query_points: ArrayLike, nthreads: int = 0, *, accel: Optional[str] = None
    ) -> np.ndarray:
        """The unsigned distance to the surface per point: float32, the points' leading
        shape (``inf`` for an empty scene)."""
    def compute_signed_distance(
        self,
        query_points: ArrayLike,
        nthreads: int = 0,
        nsamples: int = 1,
        *,
        sign: str = "pseudo-normal",
        method: Optional[str] = None,
        accel: Optional[str] = None,
    ) -> np.ndarray:
        """The signed distance (negative inside) per point; ``sign="pseudo-normal"`` (the
        closest feature's angle-weighted pseudo-normal) or ``"occupancy"`` (Open3D's, with
        ``nsamples``)."""
    def compute_closest_points(
        self, query_points: ArrayLike, nthreads: int = 0, *, accel: Optional[str] = None
    ) -> Dict[str, np.ndarray]:
        """The closest surface point per point: ``points`` ``(..., 3)``, ``geometry_ids``,
        ``primitive_ids``, ``primitive_uvs`` ``(..., 2)``, ``primitive_normals``
        ``(..., 3)``, ``instance_ids``."""
    def render(
        self,
        camera: Camera,
        width: int,
        height: int,
        *,
        method: Optional[str] = None,
        accel: Optional[str] = None,
    ) -> Dict[str, np.ndarray]:
        """One view: ``t_hit``, ``z``, ``geometry_ids``, ``primitive_ids``,
        ``instance_ids`` (``(height, width)``) and ``primitive_uvs``
        (``(height, width, 2)``)."""
    def render_many(
        self,
        cameras: Sequence[Camera],
        width: int,
        height: int,
        *,
        method: Optional[str] = None,
        accel: Optional[str] = None,
    ) -> Dict[str, np.ndarray]:
        """Every camera in one call: ``render``'s keys, arrays ``(len(cameras), height,
        width)`` (``primitive_uvs``: ``(..., 2)``), view k being ``render(cameras[k], width,
        height)``."""
    def adapter_name(self) -> str:
        """The GPU adapter: "name (backend, driver info)"."""
    @property
    def geometry_count(self) -> int:
        """How many ``add_*`` calls the scene has had."""
    @property
    def triangle_count(self) -> int:
        """Triangles in the scene, each instance's counted."""

def rays_from_matrices(
    intrinsic_matrix: ArrayLike, extrinsic_matrix: ArrayLike, width_px: int, height_px: int
) -> np.ndarray:
    """Open3D's ``create_rays_pinhole`` (matrix form)."""

def rays_from_fov(
    fov_deg: float,
    center: ArrayLike,
    eye: ArrayLike,
    up: ArrayLike,
    width_px: int,
    height_px: int,
) -> np.ndarray:
    """Open3D's ``create_rays_pinhole`` (horizontal fov form)."""

