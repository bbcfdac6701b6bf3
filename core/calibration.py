"""Stereo calibration from chessboard image pairs (OpenCV): what ``ega calibrate`` runs.

Per pair: ``cv2.findChessboardCorners`` in both images and ``cv2.cornerSubPix``; pairs where
the board is not found in both are reported and skipped. Then ``cv2.calibrateCamera`` per
camera and ``cv2.stereoCalibrate`` with the intrinsics fixed. The board is given by its *inner*
corners (COLS × ROWS, as OpenCV's ``patternSize``); use one odd and one even count so that the
corner order cannot flip between the two views. The world frame of the result is the left
camera frame; T is in the units of ``square`` (metres).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ega.camera import CameraModel, StereoCalibration
from ega.errors import EgaError, InputError


@dataclass(frozen=True)
class CalibrationParams:
    """Options of the chessboard calibration.

    Attributes:
        subpix_half_window: half size of the ``cornerSubPix`` search window [px]; keep it
            below half a square's size in the image.
        fix_k3: fix the radial coefficient k3 at 0 (usual for ordinary lenses).
        min_pairs: fewest usable pairs accepted, each showing the board in its own pose.
        same_pose_angle: two views whose board rotations differ by less than this [rad] and
            positions by less than ``same_pose_distance`` [m] show the same pose (a copied
            image adds nothing but false confidence).
        min_baseline: the smallest camera distance accepted [m] (identical left and right
            images give 0).
    """

    subpix_half_window: int = 5
    fix_k3: bool = True
    min_pairs: int = 3
    same_pose_angle: float = 0.035
    same_pose_distance: float = 0.005
    min_baseline: float = 1e-4


@dataclass(frozen=True, eq=False)
class CalibrationResult:
    """The calibration and how well it fits.

    Attributes:
        calibration: the stereo calibration (world frame = left camera frame).
        rms_left, rms_right: per-camera RMS reprojection errors [px].
        rms_stereo: RMS reprojection error of ``cv2.stereoCalibrate`` [px].
        pairs_used: the (left, right) files used.
        pairs_rejected: (left, right, reason) of the pairs skipped.
    """

    calibration: StereoCalibration
    rms_left: float
    rms_right: float
    rms_stereo: float
    pairs_used: tuple[tuple[str, str], ...]
    pairs_rejected: tuple[tuple[str, str, str], ...]

    @property
    def baseline(self) -> float:
        """Distance between the optical centres [m]."""
        return self.calibration.baseline

    def to_dict(self) -> dict[str, object]:
        """The ``--json`` summary."""
        return {
            "rms": {"left": self.rms_left, "right": self.rms_right, "stereo": self.rms_stereo},
            "baseline": self.baseline,
            "pairs_used": len(self.pairs_used),
            "pairs_rejected": [{"left": a, "right": b, "reason": r}
                               for a, b, r in self.pairs_rejected],
        }


def board_points(cols: int, rows: int, square: float) -> NDArray[np.float32]:
    """(cols·rows, 3) inner-corner coordinates on the board plane z = 0 [m], OpenCV order."""
    grid = np.mgrid[0:cols, 0:rows].T.reshape(-1, 2).astype(np.float32)
    return np.column_stack([grid * square, np.zeros(len(grid), np.float32)])


def find_corners(gray: NDArray[np.uint8], cols: int, rows: int,
                 half_window: int = 5) -> NDArray[np.float32] | None:
    """(cols·rows, 1, 2) sub-pixel inner corners of the board, or None if not found."""
    import cv2

    flags = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
    found, corners = cv2.findChessboardCorners(gray, (cols, rows), flags=flags)
    if not found:
        return None
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-4)
    refined = cv2.cornerSubPix(gray, corners, (half_window, half_window), (-1, -1), criteria)
    return np.asarray(refined, dtype=np.float32)


def _gray(path: str) -> NDArray[np.uint8]:
    import cv2

    if not Path(path).is_file():
        raise InputError(path, "file", "not found")
    img = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
    if img is None:
        raise InputError(path, "file", "expected an image OpenCV can read (PNG, JPEG, ...)")
    return np.asarray(img, dtype=np.uint8)


def _distinct_poses(rvecs: Sequence[NDArray], tvecs: Sequence[NDArray], angle: float,
                    distance: float) -> int:
    """How many of the board poses (``cv2.calibrateCamera``'s rvecs, tvecs) differ from every
    earlier one by at least ``angle`` [rad] or ``distance`` [m]."""
    import cv2

    kept: list[tuple[NDArray, NDArray]] = []
    for r, t in zip(rvecs, tvecs, strict=True):
        R, tt = cv2.Rodrigues(np.asarray(r, float))[0], np.asarray(t, float).reshape(3)
        same = any(np.linalg.norm(tt - t0) < distance and
                   np.arccos(np.clip((np.trace(R0.T @ R) - 1.0) / 2.0, -1.0, 1.0)) < angle
                   for R0, t0 in kept)
        if not same:
            kept.append((R, tt))
    return len(kept)


def calibrate_stereo(left: Sequence[str], right: Sequence[str], board: tuple[int, int],
                     square: float, params: CalibrationParams | None = None
                     ) -> CalibrationResult:
    """Calibrate a stereo pair from chessboard images ``left[k]`` ↔ ``right[k]``.

    ``board`` = (cols, rows) inner corners, ``square`` the square size [m].
    """
    import cv2

    p = params or CalibrationParams()
    cols, rows = board
    if len(left) != len(right):
        raise InputError("--right", "files", f"expected {len(left)} images like --left, got "
                                             f"{len(right)}")
    obj = board_points(cols, rows, square)
    size: tuple[int, int] | None = None
    pts_l, pts_r, used, rejected = [], [], [], []
    for a, b in zip(left, right, strict=True):
        ga, gb = _gray(a), _gray(b)
        for path, g in ((a, ga), (b, gb)):
            this = (g.shape[1], g.shape[0])
            if size is None:
                size = this
            elif this != size:
                raise InputError(path, "image size", f"expected {size[0]}x{size[1]} like "
                                                     f"{left[0]}, got {this[0]}x{this[1]}")
        ca = find_corners(ga, cols, rows, p.subpix_half_window)
        cb = find_corners(gb, cols, rows, p.subpix_half_window)
        if ca is None or cb is None:
            where = "either image" if ca is None and cb is None else (
                "the left image" if ca is None else "the right image")
            rejected.append((a, b, f"board {cols}x{rows} not found in {where}"))
            continue
        pts_l.append(ca)
        pts_r.append(cb)
        used.append((a, b))
    if len(used) < p.min_pairs:
        raise EgaError(f"calibration needs at least {p.min_pairs} pairs with the {cols}x{rows} "
                       f"board found in both images; found {len(used)} of {len(left)}")
    assert size is not None
    flags = cv2.CALIB_FIX_K3 if p.fix_k3 else 0
    objs = [obj] * len(used)
    rms_l, K1, D1, rvecs, tvecs = cv2.calibrateCamera(objs, pts_l, size, None, None,
                                                      flags=flags)
    distinct = _distinct_poses(rvecs, tvecs, p.same_pose_angle, p.same_pose_distance)
    if distinct < p.min_pairs:
        raise EgaError(f"calibration needs at least {p.min_pairs} views of the board in "
                       f"different poses; the {len(used)} usable pairs show {distinct} "
                       "(copies of one image?)")
    rms_r, K2, D2, _, _ = cv2.calibrateCamera(objs, pts_r, size, None, None, flags=flags)
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 100, 1e-6)
    out = cv2.stereoCalibrate(objs, pts_l, pts_r, K1, D1, K2, D2, size,
                              flags=cv2.CALIB_FIX_INTRINSIC, criteria=criteria)
    rms_s, R, T = out[0], out[5], out[6]
    baseline = float(np.linalg.norm(T))
    if not baseline >= p.min_baseline:
        raise EgaError(f"the left and right images show the board from the same place "
                       f"(baseline {baseline:.5f} m): a stereo calibration needs two cameras "
                       "at different positions")
    T_rl = np.eye(4)
    T_rl[:3, :3], T_rl[:3, 3] = R, np.asarray(T).reshape(3)
    w, h = size
    calib = StereoCalibration(CameraModel(K1, w, h, np.eye(4), D1.reshape(-1)),
                              CameraModel(K2, w, h, np.linalg.inv(T_rl), D2.reshape(-1)))
    return CalibrationResult(calib, float(rms_l), float(rms_r), float(rms_s), tuple(used),
                             tuple(rejected))
