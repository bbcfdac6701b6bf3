"""What a vision backend sees of the surfaces: a depth image of the reference (left) camera.

Edges are what the method hypothesises from; surfaces are what the planning world needs to know
where the fingers cannot go (docs/planning-world.md). Every backend may attach a
:class:`SeenSurface` to the :class:`~ega.primitives.PrimitiveSet` it returns: the ``oracle`` its
rendered left depth, ``stereo`` a dense disparity turned into depth, a third party its RGB-D
camera's depth. Pixels where nothing was measured are NaN.

The memory stores it compactly (:func:`encode_depth`: 16-bit millimetres, PNG-compressed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ega.camera import CameraModel

FloatArray = NDArray[np.float64]
DEPTH_UNIT = 0.001
"""Resolution of the stored depth [m]: 16-bit millimetres (up to 65.5 m)."""


@dataclass(frozen=True, eq=False)
class SeenSurface:
    """A depth image along the optical axis of ``camera`` (OpenCV frame).

    Attributes:
        depth: (H, W) float32 depth z [m] of every pixel, NaN where nothing was measured.
        camera: the camera the depth refers to (its size must be W × H).
        source: how it was measured (``rendered``, ``disparity``, ``faces``, ...), for reports.
    """

    depth: NDArray[np.float32]
    camera: CameraModel
    source: str = "unknown"

    def __post_init__(self) -> None:
        depth = np.asarray(self.depth, dtype=np.float32)
        if depth.ndim != 2:
            raise ValueError(f"surface depth must be an (H, W) image, got shape {depth.shape}")
        if depth.shape != (self.camera.height, self.camera.width):
            raise ValueError(f"surface depth is {depth.shape[1]}x{depth.shape[0]} px, the "
                             f"camera {self.camera.width}x{self.camera.height}")
        depth = np.where(np.isfinite(depth) & (depth > 0), depth, np.nan).astype(np.float32)
        object.__setattr__(self, "depth", depth)

    @property
    def valid(self) -> NDArray[np.bool_]:
        """(H, W) pixels with a measured depth."""
        return np.isfinite(self.depth)

    @property
    def coverage(self) -> float:
        """Fraction of the pixels with a measured depth."""
        return float(self.valid.mean()) if self.depth.size else 0.0

    def points(self, window: tuple[int, int, int, int] | None = None,
               stride: int = 1) -> FloatArray:
        """(N, 3) world points of the measured pixels [m], optionally only those in the pixel
        ``window`` (u0, v0, u1, v1), upper bounds excluded, every ``stride``-th row and
        column."""
        u0, v0, u1, v1 = window if window is not None else (0, 0, self.camera.width,
                                                            self.camera.height)
        u0, v0 = max(0, int(u0)), max(0, int(v0))
        u1, v1 = min(self.camera.width, int(u1)), min(self.camera.height, int(v1))
        if u1 <= u0 or v1 <= v0:
            return np.zeros((0, 3))
        stride = max(1, int(stride))
        crop = self.depth[v0:v1:stride, u0:u1:stride]
        v, u = np.nonzero(np.isfinite(crop))
        z = crop[v, u].astype(float)
        u, v = u * stride, v * stride
        K = self.camera.K
        x = (u + (u0 - K[0, 2])) / K[0, 0] * z
        y = (v + (v0 - K[1, 2])) / K[1, 1] * z
        T = self.camera.T_world_camera
        R = T[:3, :3]
        return (x[:, None] * R[:, 0] + y[:, None] * R[:, 1] + z[:, None] * R[:, 2]) + T[:3, 3]

    def window_of(self, lower: NDArray, upper: NDArray) -> tuple[int, int, int, int] | None:
        """The pixel window (u0, v0, u1, v1) holding the image of the box [lower, upper] [m],
        or None when part of the box lies behind the camera (then take the whole image)."""
        corners = np.array([[x, y, z] for x in (lower[0], upper[0]) for y in (lower[1], upper[1])
                            for z in (lower[2], upper[2])])
        uv = self.camera.project(corners)
        if not np.all(np.isfinite(uv)):
            return None
        lo, hi = np.floor(uv.min(axis=0)), np.ceil(uv.max(axis=0)) + 1
        return int(lo[0]), int(lo[1]), int(hi[0]), int(hi[1])

    def depth_at(self, points: FloatArray) -> tuple[FloatArray, FloatArray]:
        """For world ``points`` (N, 3): their own depth z [m] in the camera and the measured
        depth at their pixel (NaN outside the image or where nothing was measured)."""
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        T_cw = np.linalg.inv(self.camera.T_world_camera)
        pc = p @ T_cw[:3, :3].T + T_cw[:3, 3]
        z = pc[:, 2]
        K = self.camera.K
        with np.errstate(divide="ignore", invalid="ignore"):
            u = np.floor(K[0, 0] * pc[:, 0] / z + K[0, 2] + 0.5)
            v = np.floor(K[1, 1] * pc[:, 1] / z + K[1, 2] + 0.5)
        inside = (z > 0) & (u >= 0) & (v >= 0) & (u < self.camera.width) & \
            (v < self.camera.height)
        seen = np.full(len(p), np.nan)
        seen[inside] = self.depth[v[inside].astype(np.int64), u[inside].astype(np.int64)]
        return z, seen

    def moved(self, T: NDArray) -> SeenSurface:
        """The same depth seen by the camera moved by the rigid motion ``T`` (4×4)."""
        c = self.camera
        moved = CameraModel(c.K, c.width, c.height, np.asarray(T, float) @ c.T_world_camera,
                            c.distortion)
        return SeenSurface(self.depth, moved, self.source)


def encode_depth(depth: NDArray[np.float32]) -> bytes:
    """``depth`` [m] as a 16-bit PNG of millimetres (0 = not measured)."""
    import cv2

    mm = np.nan_to_num(np.asarray(depth, dtype=float) / DEPTH_UNIT, nan=0.0)
    mm = np.clip(np.round(mm), 0, 65535).astype(np.uint16)
    ok, buf = cv2.imencode(".png", mm)
    if not ok:  # pragma: no cover - OpenCV always encodes a uint16 image
        raise ValueError("could not encode the depth image")
    return buf.tobytes()


def decode_depth(blob: bytes) -> NDArray[np.float32]:
    """The depth [m] stored by :func:`encode_depth` (NaN where not measured)."""
    import cv2

    mm = cv2.imdecode(np.frombuffer(blob, dtype=np.uint8), cv2.IMREAD_UNCHANGED)
    if mm is None or mm.dtype != np.uint16 or mm.ndim != 2:
        raise ValueError("not a 16-bit depth PNG")
    depth = mm.astype(np.float32) * DEPTH_UNIT
    depth[mm == 0] = np.nan
    return depth
