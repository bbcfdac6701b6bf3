"""Rectification from the stereo calibration (notes §7, step 1).

After rectification both images share the intrinsics K_r and the epipolar lines are the image
rows. Reconstruction happens in the *rectified left frame* x_rect = R1 · x_left (OpenCV camera
axes); :meth:`Rectification.to_world` maps results back. A pair that is already rectified (no
distortion, equal K, R = I, T along −x: the simulator's rig) takes the identity path: no
resampling at all.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from ega.api import EgaError, StereoCalibration

F64 = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Rectification:
    """How to rectify a pair and how to map rectified-frame results back.

    Attributes:
        K: (3, 3) rectified intrinsics of both images [px].
        P1, P2: (3, 4) rectified projection matrices (rectified left frame → pixels).
        R1: (3, 3) rotation of the left camera frame into the rectified left frame.
        T_world_left: (4, 4) pose of the (unrectified) left camera in the world [m].
        baseline: distance between the optical centres [m].
        size: (width, height) [px].
        maps: ((map1x, map1y), (map2x, map2y)) float32 remap tables, or None (identity).
        calibration: the calibration this was made from.
    """

    K: F64
    P1: F64
    P2: F64
    R1: F64
    T_world_left: F64
    baseline: float
    size: tuple[int, int]
    maps: tuple[tuple[NDArray, NDArray], tuple[NDArray, NDArray]] | None
    calibration: StereoCalibration

    @property
    def is_identity(self) -> bool:
        """True when the images are used as they are."""
        return self.maps is None

    @property
    def focal(self) -> float:
        """Rectified focal length f [px]."""
        return float(self.K[0, 0])

    def apply(self, left: NDArray, right: NDArray) -> tuple[NDArray, NDArray]:
        """The rectified images (the inputs themselves on the identity path)."""
        if self.maps is None:
            return left, right
        (m1x, m1y), (m2x, m2y) = self.maps
        return (cv2.remap(left, m1x, m1y, cv2.INTER_LINEAR),
                cv2.remap(right, m2x, m2y, cv2.INTER_LINEAR))

    @property
    def T_world_rect(self) -> F64:
        """(4, 4) pose of the rectified left frame in the world."""
        T = np.eye(4)
        T[:3, :3] = self.R1.T
        return self.T_world_left @ T

    def to_world(self, points: NDArray, directions: NDArray | None = None
                 ) -> tuple[F64, F64 | None]:
        """Rectified-frame points (N, 3) [m] (and directions (N, 3)) in the world frame."""
        T = self.T_world_rect
        X = np.asarray(points, float).reshape(-1, 3) @ T[:3, :3].T + T[:3, 3]
        D = None if directions is None else np.asarray(directions, float) @ T[:3, :3].T
        return X, D

    def left_pixels(self, points_world: NDArray) -> F64:
        """(N, 2) pixels of world points in the original (distorted) left image."""
        pts = np.asarray(points_world, float).reshape(-1, 3)
        if len(pts) == 0:
            return np.zeros((0, 2))
        cam = self.calibration.left
        T_cw = np.linalg.inv(cam.T_world_camera)
        pc = pts @ T_cw[:3, :3].T + T_cw[:3, 3]
        uv, _ = cv2.projectPoints(pc.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), cam.K,
                                  cam.distortion)
        return np.asarray(uv, dtype=float).reshape(-1, 2)


def _already_rectified(calib: StereoCalibration, tol: float = 1e-6) -> bool:
    left, right = calib.left, calib.right
    T = calib.T
    return bool(
        np.all(np.abs(left.distortion) < tol) and np.all(np.abs(right.distortion) < tol)
        and np.allclose(left.K, right.K, atol=1e-6 * max(1.0, abs(left.K[0, 0])))
        and abs(left.K[0, 0] - left.K[1, 1]) < 1e-6 * left.K[0, 0] and abs(left.K[0, 1]) < 1e-9
        and np.allclose(calib.R, np.eye(3), atol=tol)
        and abs(T[1]) < tol * abs(T[0]) + 1e-12 and abs(T[2]) < tol * abs(T[0]) + 1e-12
        and T[0] < 0
        and (left.width, left.height) == (right.width, right.height)
    )


def make_rectification(calib: StereoCalibration) -> Rectification:
    """The rectification of ``calib``: identity for a rectified pair, else ``cv2.stereoRectify``
    (alpha = 0, zero disparity at infinity) and ``cv2.initUndistortRectifyMap``.

    Raises :class:`EgaError` when the rig is not horizontal with the right camera on the right.
    """
    left, right = calib.left, calib.right
    size = (int(left.width), int(left.height))
    if _already_rectified(calib):
        K = left.K.copy()
        P1 = K @ np.hstack([np.eye(3), np.zeros((3, 1))])
        P2 = K @ np.hstack([np.eye(3), calib.T.reshape(3, 1)])
        return Rectification(K, P1, P2, np.eye(3), left.T_world_camera.copy(), calib.baseline,
                             size, None, calib)
    R1, R2, P1, P2 = (np.asarray(m, dtype=np.float64) for m in cv2.stereoRectify(
        left.K, left.distortion, right.K, right.distortion, size, calib.R, calib.T.reshape(3, 1),
        flags=cv2.CALIB_ZERO_DISPARITY, alpha=0)[:4])
    if abs(P2[1, 3]) > 1e-6 * abs(P2[0, 3]) or P2[0, 3] >= 0:
        raise EgaError("stereo calibration: the stereo backend needs a horizontal rig with the "
                       "right camera to the right of the left one (T[0] < 0)")
    maps = (cv2.initUndistortRectifyMap(left.K, left.distortion, R1, P1, size, cv2.CV_32FC1),
            cv2.initUndistortRectifyMap(right.K, right.distortion, R2, P2, size, cv2.CV_32FC1))
    return Rectification(P1[:, :3].copy(), P1.astype(float), P2.astype(float), R1.astype(float),
                         left.T_world_camera.copy(), calib.baseline, size, maps, calib)
