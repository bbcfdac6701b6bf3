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
        coverage_grid: (cols, rows) of the grid over each image in which the corners' coverage
            is counted.
        min_coverage: below this fraction of grid cells with a corner in some view, the result
            carries a warning (distortion is extrapolated where the board never was).
        outlier_factor: a view whose reprojection RMS exceeds this × the median of all views
            is named in a warning (a blurred or misdetected board).
    """

    subpix_half_window: int = 5
    fix_k3: bool = True
    min_pairs: int = 3
    same_pose_angle: float = 0.035
    same_pose_distance: float = 0.005
    min_baseline: float = 1e-4
    coverage_grid: tuple[int, int] = (3, 3)
    min_coverage: float = 0.5
    outlier_factor: float = 3.0


@dataclass(frozen=True, eq=False)
class CalibrationResult:
    """The calibration and how well it fits.

    Attributes:
        calibration: the stereo calibration (world frame = left camera frame).
        rms_left, rms_right: per-camera RMS reprojection errors [px].
        rms_stereo: RMS reprojection error of ``cv2.stereoCalibrate`` [px].
        pairs_used: the (left, right) files used.
        pairs_rejected: (left, right, reason) of the pairs skipped.
        per_view: RMS reprojection error of each used pair, both images together, under the
            stereo calibration [px] (in the order of ``pairs_used``).
        coverage_left, coverage_right: fraction of the cells of
            :attr:`CalibrationParams.coverage_grid` holding a corner in some view.
        warnings: one line each: coverage too low, outlier views.
    """

    calibration: StereoCalibration
    rms_left: float
    rms_right: float
    rms_stereo: float
    pairs_used: tuple[tuple[str, str], ...]
    pairs_rejected: tuple[tuple[str, str, str], ...]
    per_view: tuple[float, ...] = ()
    coverage_left: float = 1.0
    coverage_right: float = 1.0
    warnings: tuple[str, ...] = ()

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
            "per_view": [{"left": a, "right": b, "rms": e}
                         for (a, b), e in zip(self.pairs_used, self.per_view, strict=True)],
            "coverage": {"left": self.coverage_left, "right": self.coverage_right},
            "warnings": list(self.warnings),
        }


def coverage(corners: Sequence[NDArray], size: tuple[int, int], grid: tuple[int, int]
             ) -> float:
    """Fraction of the cells of a ``grid`` (cols, rows) over an image of ``size`` (w, h) [px]
    that hold a detected corner in some view (``corners``: each (N, 1, 2) or (N, 2) [px])."""
    cols, rows = grid
    hit = np.zeros((rows, cols), dtype=bool)
    for c in corners:
        uv = np.asarray(c, float).reshape(-1, 2)
        i = np.clip((uv[:, 0] / size[0] * cols).astype(int), 0, cols - 1)
        j = np.clip((uv[:, 1] / size[1] * rows).astype(int), 0, rows - 1)
        hit[j, i] = True
    return float(hit.mean())


def _per_view_rms(obj: NDArray, pts_l: Sequence[NDArray], pts_r: Sequence[NDArray],
                  rvecs: Sequence[NDArray], tvecs: Sequence[NDArray], K1: NDArray, D1: NDArray,
                  K2: NDArray, D2: NDArray, R: NDArray, T: NDArray) -> tuple[float, ...]:
    """RMS reprojection error of each view in both images [px]: the board at its left pose
    (``rvecs``, ``tvecs``) and, through (R, T), in the right camera."""
    import cv2

    out = []
    for pl, pr, rv, tv in zip(pts_l, pts_r, rvecs, tvecs, strict=True):
        Rl = cv2.Rodrigues(rv)[0]
        rr = cv2.Rodrigues(R @ Rl)[0]
        tr = R @ np.asarray(tv).reshape(3) + np.asarray(T).reshape(3)
        el = cv2.projectPoints(obj, rv, tv, K1, D1)[0].reshape(-1, 2) - pl.reshape(-1, 2)
        er = cv2.projectPoints(obj, rr, tr, K2, D2)[0].reshape(-1, 2) - pr.reshape(-1, 2)
        out.append(float(np.sqrt(np.mean(np.concatenate([el, er]) ** 2) * 2)))
    return tuple(out)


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
    f64 = np.float64
    calib = StereoCalibration(
        CameraModel(np.asarray(K1, dtype=f64), w, h, np.eye(4),
                    np.asarray(D1, dtype=f64).reshape(-1)),
        CameraModel(np.asarray(K2, dtype=f64), w, h, np.asarray(np.linalg.inv(T_rl), dtype=f64),
                    np.asarray(D2, dtype=f64).reshape(-1)))
    per_view = _per_view_rms(obj, pts_l, pts_r, rvecs, tvecs, K1, D1, K2, D2, R, T)
    cover = (coverage(pts_l, size, p.coverage_grid), coverage(pts_r, size, p.coverage_grid))
    warnings = [f"the board covered {c:.0%} of the {name} image (cells of a "
                f"{p.coverage_grid[0]}x{p.coverage_grid[1]} grid with a corner; expected at "
                f"least {p.min_coverage:.0%}): distortion is extrapolated where it never was"
                for name, c in zip(("left", "right"), cover, strict=True) if c < p.min_coverage]
    median = float(np.median(per_view))
    warnings += [f"{a} + {b}: reprojection RMS {e:.3f} px, more than {p.outlier_factor:g} x the "
                 f"median {median:.3f} px (blurred or misdetected board?)"
                 for (a, b), e in zip(used, per_view, strict=True)
                 if e > p.outlier_factor * median]
    return CalibrationResult(calib, float(rms_l), float(rms_r), float(rms_s), tuple(used),
                             tuple(rejected), per_view, cover[0], cover[1], tuple(warnings))
