"""The learning features of a grasp (paper §7, Fig. 19), vectorised over grasps.

F1 h: height of P_TCP above the floor [m]; F2 φ_v: angle between the common-plane normal n_p
and world up [rad]; F3 d_p: distance between the parent primitives [m]; F4 d_cam: distance from
the (left) camera centre to P_TCP [m]; F5 φ_cam: angle between the camera ray to P_TCP and the
optical axis [rad]. The EGA type is kept beside them (a categorical input).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ega.geometry.oppositions import Oppositions

FEATURE_NAMES = ("height", "normal_angle", "parent_distance", "camera_distance", "camera_angle")
"""F1–F5, in order (column names in the memory and in a learned model)."""


def _angle(a: NDArray, b: NDArray) -> NDArray[np.float64]:
    na = np.linalg.norm(a, axis=-1)
    nb = np.linalg.norm(b, axis=-1)
    cos = np.einsum("...k,...k->...", a, b) / np.maximum(na * nb, 1e-12)
    return np.arccos(np.clip(cos, -1.0, 1.0))


def grasp_features(grasps: Oppositions, camera_position: ArrayLike,
                   optical_axis: ArrayLike | None = None) -> NDArray[np.float64]:
    """(N, 5) F1–F5 of each grasp; F5 is NaN when the optical axis is unknown."""
    P = grasps.position
    C = np.asarray(camera_position, float)
    ray = P - C
    up = np.array([0.0, 0.0, 1.0])
    f1 = P[:, 2]
    f2 = _angle(grasps.normal, np.broadcast_to(up, grasps.normal.shape))
    f3 = grasps.parent_distance
    f4 = np.linalg.norm(ray, axis=1)
    if optical_axis is None:
        f5 = np.full(len(P), np.nan)
    else:
        f5 = _angle(ray, np.broadcast_to(np.asarray(optical_axis, float), ray.shape))
    return np.column_stack([f1, f2, f3, f4, f5]) if len(P) else np.zeros((0, 5))
