"""Pinhole cameras and rectified stereo calibration (OpenCV conventions).

Camera frame: x right, y down, z forward (the optical axis); pixels (u, v), v down. A pose
``T_world_camera`` maps camera coordinates to the world frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True, eq=False)
class CameraModel:
    """A pinhole camera.

    Attributes:
        K: (3, 3) intrinsic matrix [px].
        width, height: image size [px].
        T_world_camera: (4, 4) pose of the camera frame in the world [m].
        distortion: OpenCV distortion coefficients (zeros for a rectified/simulated camera).
    """

    K: NDArray[np.float64]
    width: int
    height: int
    T_world_camera: NDArray[np.float64]
    distortion: NDArray[np.float64] = None  # type: ignore[assignment]

    def __post_init__(self) -> None:
        object.__setattr__(self, "K", np.asarray(self.K, dtype=float).reshape(3, 3))
        object.__setattr__(
            self, "T_world_camera", np.asarray(self.T_world_camera, dtype=float).reshape(4, 4)
        )
        dist = np.zeros(5) if self.distortion is None else self.distortion
        object.__setattr__(self, "distortion", np.asarray(dist, dtype=float).reshape(-1))

    @property
    def position(self) -> NDArray[np.float64]:
        """(3,) optical centre in the world [m]."""
        return self.T_world_camera[:3, 3].copy()

    @property
    def optical_axis(self) -> NDArray[np.float64]:
        """(3,) unit z axis of the camera in the world."""
        return self.T_world_camera[:3, 2].copy()

    def project(self, points: NDArray) -> NDArray[np.float64]:
        """(N, 2) pixels of world points (N, 3), ignoring distortion; NaN behind the camera."""
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        T_cw = np.linalg.inv(self.T_world_camera)
        pc = p @ T_cw[:3, :3].T + T_cw[:3, 3]
        uvw = pc @ self.K.T
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = uvw[:, :2] / uvw[:, 2:3]
        uv[pc[:, 2] <= 0] = np.nan
        return uv

    def rays(self, pixels: NDArray) -> NDArray[np.float64]:
        """(N, 3) unit world directions of the rays through pixels (N, 2)."""
        uv = np.asarray(pixels, dtype=float).reshape(-1, 2)
        d = np.column_stack([uv, np.ones(len(uv))]) @ np.linalg.inv(self.K).T
        d = d @ self.T_world_camera[:3, :3].T
        return d / np.linalg.norm(d, axis=1, keepdims=True)


@dataclass(frozen=True, eq=False)
class StereoCalibration:
    """A stereo pair; ``left`` is the reference camera.

    ``R``, ``T`` follow ``cv2.stereoCalibrate``: a point x_l in the left camera frame is
    x_r = R x_l + T in the right camera frame [m]. ``depth_range`` (near, far) [m] along the
    left optical axis, when known, is what the rig is set up to see (a stereo matcher searches
    those depths); None: unknown, search everything.
    """

    left: CameraModel
    right: CameraModel
    depth_range: tuple[float, float] | None = None

    @property
    def R(self) -> NDArray[np.float64]:
        """(3, 3) rotation left → right camera frame."""
        return self._T_right_left[:3, :3]

    @property
    def T(self) -> NDArray[np.float64]:
        """(3,) translation left → right camera frame [m]."""
        return self._T_right_left[:3, 3]

    @property
    def baseline(self) -> float:
        """Distance between the optical centres [m]."""
        return float(np.linalg.norm(self.T))

    @property
    def _T_right_left(self) -> NDArray[np.float64]:
        return np.linalg.inv(self.right.T_world_camera) @ self.left.T_world_camera
