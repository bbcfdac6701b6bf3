"""Write a :class:`~ega.camera.StereoCalibration` as an OpenCV stereo calibration file (YAML).

Nodes: ``image_width``, ``image_height``, ``K1 D1 K2 D2 R T`` (as ``cv2.stereoCalibrate``; T in
metres), the rectification ``R1 R2 P1 P2 Q`` (as ``cv2.stereoRectify``; identity rotations for
the already rectified simulated pair) and ``T_world_left`` (4 × 4 pose of the left camera in the
world [m], an ega extension).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ega.camera import StereoCalibration


def write_stereo_yml(path: str | Path, calib: StereoCalibration) -> None:
    """Write ``calib`` to ``path`` with ``cv2.FileStorage``."""
    import cv2

    left, right = calib.left, calib.right
    R, T = calib.R, calib.T.reshape(3, 1)
    size = (left.width, left.height)
    R1, R2, P1, P2, Q, _, _ = cv2.stereoRectify(left.K, left.distortion, right.K,
                                                right.distortion, size, R, T, alpha=0,
                                                flags=cv2.CALIB_ZERO_DISPARITY)
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    try:
        fs.write("image_width", int(left.width))
        fs.write("image_height", int(left.height))
        for name, value in (("K1", left.K), ("D1", left.distortion.reshape(1, -1)),
                            ("K2", right.K), ("D2", right.distortion.reshape(1, -1)),
                            ("R", R), ("T", T), ("R1", R1), ("R2", R2), ("P1", P1),
                            ("P2", P2), ("Q", Q), ("T_world_left", left.T_world_camera)):
            fs.write(name, np.asarray(value, dtype=np.float64))
        if calib.depth_range is not None:
            fs.write("depth_range", np.reshape(np.asarray(calib.depth_range, float), (1, 2)))
    finally:
        fs.release()
