"""Edge primitives against a ground-truth disparity map (``ega perceive --truth-disparity``).

Any backend's primitives can be checked against a rectified pair's true disparity (Middlebury,
KITTI, or a rendered scene's f·B/z): each primitive's 3D position is projected into both
cameras, and the disparity it implies, d = u_left − u_right [px], is compared with the truth
at its left pixel. An edge lies between two pixels whose true disparities differ at a depth
jump (a silhouette belongs to the near side), so besides the error at the nearest pixel the
report gives the smallest error over its 3 × 3 neighbourhood (``best of 3×3``); pixels
without a truth value are left out.

Truth files: ``.pfm`` (Middlebury 2014; ``inf`` = unknown), ``.png`` (8 or 16 bit, value =
disparity × ``scale``, 0 = unknown: Middlebury 2001–2006 with their scale factor, KITTI with
256) and ``.npy`` (float disparity, non-finite or ≤ 0 = unknown).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ega.camera import StereoCalibration
from ega.errors import InputError
from ega.primitives import PrimitiveSet

F32 = NDArray[np.float32]
WITHIN = 1.0
"""The tolerance of :attr:`DisparityErrors.within` [px]."""


def _read_pfm(path: Path) -> F32:
    with path.open("rb") as f:
        kind = f.readline().strip()
        if kind not in (b"Pf", b"PF"):
            raise InputError(str(path), "header", f"expected 'Pf' or 'PF', got {kind[:8]!r}")
        try:
            width, height = (int(x) for x in f.readline().split())
            scale = float(f.readline().strip())
        except ValueError:
            raise InputError(str(path), "header",
                             "expected 'width height' and a scale") from None
        channels = 3 if kind == b"PF" else 1
        count = width * height * channels
        data = np.fromfile(f, dtype="<f4" if scale < 0 else ">f4", count=count)
    if data.size != count:
        raise InputError(str(path), "data", f"expected {count} floats, got {data.size}")
    image = data.reshape(height, width, channels)[::-1, :, 0]  # PFM rows run bottom-up
    return np.ascontiguousarray(image, dtype=np.float32)


def read_disparity(path: str | Path, scale: float = 1.0) -> F32:
    """(H, W) true disparity [px] of the left image, NaN where unknown (see the module
    docstring for the formats; ``scale``: stored value per pixel of disparity, PNG only)."""
    p = Path(path)
    if not p.is_file():
        raise InputError(str(p), "truth disparity", "no such file")
    if not scale > 0:
        raise InputError(str(p), "truth scale", f"expected a positive number, got {scale}")
    suffix = p.suffix.lower()
    if suffix == ".pfm":
        d = _read_pfm(p)
    elif suffix == ".npy":
        try:
            d = np.asarray(np.load(p, allow_pickle=False), dtype=np.float32)
        except (ValueError, OSError) as exc:
            raise InputError(str(p), "data", f"not a numpy array ({exc})") from None
    elif suffix == ".png":
        import cv2

        raw = cv2.imread(str(p), cv2.IMREAD_UNCHANGED)
        if raw is None:
            raise InputError(str(p), "data", "not a readable PNG")
        raw = raw if raw.ndim == 2 else raw[:, :, 0]
        d = np.where(raw > 0, raw.astype(np.float32) / np.float32(scale), np.nan)
    else:
        raise InputError(str(p), "truth disparity", f"expected .pfm, .png or .npy, got "
                                                    f"{suffix or 'no suffix'!r}")
    if d.ndim != 2:
        raise InputError(str(p), "data", f"expected a 2-D disparity map, got shape {d.shape}")
    return np.where(np.isfinite(d) & (d > 0), d, np.nan).astype(np.float32)


@dataclass(frozen=True)
class DisparityErrors:
    """Primitives against a true disparity map.

    Attributes:
        count: primitives with a true disparity at (or, for the 3×3 figures, around) their
            left pixel.
        within: share with |error| ≤ :data:`WITHIN` at the nearest pixel.
        median: median |error| at the nearest pixel [px].
        within_3x3, median_3x3: the same with the smallest error over the 3 × 3
            neighbourhood.
        total: all primitives given.
    """

    count: int
    within: float
    median: float
    within_3x3: float
    median_3x3: float
    total: int

    def line(self, name: str) -> str:
        """One line of the ``ega perceive`` report."""
        return (f"{name}: {self.count} of {self.total} with a true disparity; "
                f"{100 * self.within:.1f} % within {WITHIN:g} px, median "
                f"{self.median:.2f} px (best of 3x3: {100 * self.within_3x3:.1f} %, "
                f"{self.median_3x3:.2f} px)")


def implied_disparity(positions: NDArray, calibration: StereoCalibration
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(N, 2) left pixels and (N,) disparities u_left − u_right [px] of world points (N, 3)
    seen by a rectified pair."""
    left = calibration.left.project(positions)
    right = calibration.right.project(positions)
    return left, left[:, 0] - right[:, 0]


def errors_at(pixels: NDArray, disparity: NDArray, truth: NDArray) -> DisparityErrors:
    """:class:`DisparityErrors` of disparities (N,) at left ``pixels`` (N, 2) against ``truth``
    (H, W, NaN = unknown)."""
    h, w = truth.shape
    n = len(disparity)
    uv = np.asarray(pixels, float).reshape(-1, 2)
    ok = np.all(np.isfinite(uv), axis=1) & np.isfinite(disparity)
    u = np.clip(np.rint(np.nan_to_num(uv[:, 0])).astype(np.int64), 0, w - 1)
    v = np.clip(np.rint(np.nan_to_num(uv[:, 1])).astype(np.int64), 0, h - 1)
    inside = ok & (uv[:, 0] > -0.5) & (uv[:, 0] < w - 0.5) & (uv[:, 1] > -0.5) & \
        (uv[:, 1] < h - 0.5)
    around = np.column_stack([
        np.abs(disparity - truth[np.clip(v + dv, 0, h - 1), np.clip(u + du, 0, w - 1)])
        for dv in (-1, 0, 1) for du in (-1, 0, 1)])
    at = around[:, 4]  # the pixel itself
    with np.errstate(all="ignore"):
        best = np.where(np.isfinite(around).any(axis=1), np.nanmin(
            np.where(np.isfinite(around), around, np.inf), axis=1), np.nan)
    near = at[inside & np.isfinite(at)]
    best = best[inside & np.isfinite(best)]
    if len(near) == 0:
        return DisparityErrors(0, float("nan"), float("nan"), float("nan"), float("nan"), n)
    return DisparityErrors(len(near), float(np.mean(near <= WITHIN)), float(np.median(near)),
                           float(np.mean(best <= WITHIN)), float(np.median(best)), n)


def primitive_disparity_errors(prims: PrimitiveSet, calibration: StereoCalibration,
                               truth: NDArray) -> DisparityErrors:
    """Any backend's primitives against a true disparity map of the calibration's pair."""
    truth = np.asarray(truth, dtype=np.float32)
    cam = calibration.left
    if truth.shape != (cam.height, cam.width):
        raise InputError("truth disparity", "size", f"expected {cam.width}x{cam.height} like "
                         f"the left image, got {truth.shape[1]}x{truth.shape[0]}")
    pixels, d = implied_disparity(prims.position, calibration)
    return errors_at(pixels, d, truth)


def canny_pixels(image: NDArray[np.uint8]) -> NDArray[np.float64]:
    """(N, 2) pixels (u, v) of OpenCV's Canny edges of an RGB image (thresholds from the
    median grey level), where a dense matcher is compared with the edge primitives."""
    import cv2

    grey = cv2.cvtColor(np.ascontiguousarray(image[:, :, :3]), cv2.COLOR_RGB2GRAY)
    m = float(np.median(grey))
    edges = cv2.Canny(grey, int(max(0, 0.66 * m)), int(min(255, 1.33 * m)))
    v, u = np.nonzero(edges)
    return np.column_stack([u, v]).astype(np.float64)


def sgbm_reference(left: NDArray[np.uint8], right: NDArray[np.uint8], max_disparity: float
                   ) -> F32:
    """(H, W) disparity [px] of OpenCV's semi-global matcher at full resolution with its
    usual settings (5 px blocks, P1/P2 = 8/32 · 3 · 25, 3-way, uniqueness 10, speckle filter,
    left–right check 1 px), searched over 0 … ``max_disparity``; NaN where it gives none.
    The side-by-side reference of ``ega perceive --truth-disparity``."""
    import cv2

    n = max(16, 16 * int(np.ceil((max_disparity + 1) / 16)))
    sgbm = cv2.StereoSGBM.create(minDisparity=0, numDisparities=n, blockSize=5,
                                 P1=8 * 3 * 25, P2=32 * 3 * 25, disp12MaxDiff=1,
                                 uniquenessRatio=10, speckleWindowSize=100, speckleRange=2,
                                 mode=cv2.STEREO_SGBM_MODE_SGBM_3WAY)
    raw = sgbm.compute(np.ascontiguousarray(left[:, :, :3]), np.ascontiguousarray(right[:, :, :3]))
    d = raw.astype(np.float32) / 16.0
    d[raw < 0] = np.nan
    return d
