"""Projection into the left camera and the two visibility tests.

Every sample must project into the image, away from the border. Then:

- ``ray`` (default): MuJoCo casts the ray from the camera centre C to the sample X
  (``mj_multiRay``, the geoms of the visible groups with non-zero alpha, as the renderer draws
  them); X is visible when the first surface hit is not nearer than |X − C| − tolerance. Exact,
  and independent of the pixel grid (an outline seen at a grazing angle stays visible).
- ``depth``: some pixel in a small window around the projection shows a surface at the sample's
  own camera depth z (``capture.depth``, the z-depth MuJoCo renders [m]) and, with a
  segmentation image, that pixel belongs to the sample's own geom. Coarser at grazing angles,
  where the depth changes by more than the tolerance from one pixel to the next.

In both, tolerance = ``depth_tolerance + depth_tolerance_relative`` × distance; it also absorbs
the millimetre an object sinks into its support in the soft contact model.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from ega.api import CameraModel

FloatArray = NDArray[np.float64]


def camera_points(camera: CameraModel, X: FloatArray) -> FloatArray:
    """(N, 3) world points in the camera frame (OpenCV: x right, y down, z forward) [m]."""
    T_cw = np.linalg.inv(camera.T_world_camera)
    return X @ T_cw[:3, :3].T + T_cw[:3, 3]


def project(camera: CameraModel, X: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Pixels (N, 2) [px] and camera depths z (N,) [m] of world points (NaN pixel if z ≤ 0)."""
    pc = camera_points(camera, X)
    z = pc[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = (pc @ camera.K.T)[:, :2] / z[:, None]
    uv[z <= 0] = np.nan
    return uv, z


def image_directions(camera: CameraModel, X: FloatArray, v: FloatArray) -> FloatArray:
    """(N, 2) unit image directions of small world displacements v (N, 3) at X (N, 3).

    The derivative of the pinhole projection: d(u, v) = K₂ₓ₂ (dx/z − x dz/z², dy/z − y dz/z²).
    Zero where the displacement projects to nothing (v along the ray).
    """
    pc = camera_points(camera, X)
    vc = v @ np.linalg.inv(camera.T_world_camera)[:3, :3].T
    z = pc[:, 2:3]
    d = vc[:, :2] / z - pc[:, :2] * vc[:, 2:3] / z**2
    duv = d @ camera.K[:2, :2].T
    n = np.linalg.norm(duv, axis=1, keepdims=True)
    return np.divide(duv, n, out=np.zeros_like(duv), where=n > 1e-12)


def in_image(uv: FloatArray, width: int, height: int, border: float) -> NDArray[np.bool_]:
    """(N,) True for pixels at least ``border`` [px] inside the image (pixel centres at integer
    coordinates, OpenCV convention)."""
    ok = np.all(np.isfinite(uv), axis=1)
    u, v = np.nan_to_num(uv[:, 0], nan=-1e9), np.nan_to_num(uv[:, 1], nan=-1e9)
    inside_u = (u >= border) & (u <= width - 1 - border)
    return ok & inside_u & (v >= border) & (v <= height - 1 - border)


def window_visible(
    uv: FloatArray,
    z: FloatArray,
    geom: NDArray[np.int64],
    depth: NDArray,
    segmentation: NDArray | None,
    window: int,
    tolerance: float,
    tolerance_relative: float,
) -> NDArray[np.bool_]:
    """(N,) the visibility test of the module docstring for pixels ``uv`` already in the image.

    Args:
        uv: (N, 2) pixels [px]; z: (N,) camera depths [m]; geom: (N,) geom ids.
        depth: (H, W) rendered z-depth [m]; segmentation: (H, W) geom ids (−1: none) or None.
        window: half-size of the searched window [px].
        tolerance, tolerance_relative: depth tolerance = tolerance + tolerance_relative · z.
    """
    h, w = depth.shape
    r = np.arange(-window, window + 1)
    du, dv = (a.reshape(-1) for a in np.meshgrid(r, r))
    ui = np.clip(np.rint(uv[:, 0]).astype(np.int64)[:, None] + du, 0, w - 1)
    vi = np.clip(np.rint(uv[:, 1]).astype(np.int64)[:, None] + dv, 0, h - 1)
    tol = tolerance + tolerance_relative * z
    ok = np.abs(depth[vi, ui] - z[:, None]) <= tol[:, None]
    if segmentation is not None:
        ok &= segmentation[vi, ui] == geom[:, None]
    return ok.any(axis=1)


def ray_visible(model: mujoco.MjModel, data: mujoco.MjData, C: FloatArray, X: FloatArray,
                groups: tuple[int, ...], tolerance: float, tolerance_relative: float
                ) -> NDArray[np.bool_]:
    """(N,) True where nothing lies on the segment from camera centre C (3,) to X (N, 3) [m]
    nearer than |X − C| − (tolerance + tolerance_relative · |X − C|)."""
    n = len(X)
    if n == 0:
        return np.zeros(0, dtype=bool)
    vec = X - C
    dist = np.linalg.norm(vec, axis=1)
    unit = np.ascontiguousarray(vec / np.maximum(dist, 1e-12)[:, None]).reshape(-1)
    group_mask = np.zeros(6, dtype=np.uint8)
    group_mask[[g for g in groups if 0 <= g < 6]] = 1
    hit_geom = np.zeros(n, dtype=np.int32)
    hit = np.zeros(n)
    mujoco.mj_multiRay(model, data, np.asarray(C, dtype=float), unit, group_mask, True, -1,
                       hit_geom, hit, None, n, float(dist.max()) + 1.0)
    return (hit < 0) | (hit >= dist - (tolerance + tolerance_relative * dist))
