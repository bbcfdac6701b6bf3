"""Dense depth of the rectified pair for the planning world (:class:`~ega.surfaces.SeenSurface`).

OpenCV's semi-global matcher (``cv2.StereoSGBM``) on the rectified pair (grey by default),
box-averaged first by an integer factor when it is wider than ``max_width``; SGBM's uniqueness test,
speckle filter and left–right check (``disp12MaxDiff``; optionally a second, mirrored run)
reject the unmatched pixels. Then a texture-support mask: SGBM fills a textureless area with
the disparity of the nearest edge — right inside a face bounded by its own edges, wrong on the
floor beside an object — so a depth is kept only at textured pixels and inside row spans
between two textured pixels whose disparities agree, there interpolated linearly
(:class:`~ega.vision_backends.stereo.params.DenseParams`). Depth z = f·B / d.

The depth is along the optical axis of the *rectified* left camera, on its pixel grid: the
surface's camera is the rectified left camera (:func:`rectified_left_camera`), which on the
identity path (the simulator's rigs) is the left camera itself. That is exact; resampling the
depth onto the original, distorted left image would not be.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import reduce

import cv2
import numpy as np
from numpy.typing import NDArray

from ega.api import CameraModel, InputError, SeenSurface
from ega.vision_backends.stereo.params import DenseParams
from ega.vision_backends.stereo.rectify import Rectification

F32 = NDArray[np.float32]
SOURCE = "disparity"
"""``SeenSurface.source`` of the stereo backend's surface."""


@dataclass(frozen=True, eq=False)
class DenseDepth:
    """One dense match (at the matching scale unless stated).

    Attributes:
        disparity: (h, w) disparity [px at the matching scale], NaN where SGBM found no
            consistent match.
        textured: (h, w) textured pixels (``min_texture``), the support of the depth.
        depth: (H, W) depth [m] on the full rectified left grid, NaN = not measured.
        camera: the camera ``depth`` refers to (the rectified left camera).
        scale: the box-averaging factor of the matching scale (:func:`matching_scale`).
        disparity_range: (min, count) of SGBM's search [px at the matching scale].
    """

    disparity: F32
    textured: NDArray[np.bool_]
    depth: F32
    camera: CameraModel
    scale: int
    disparity_range: tuple[int, int]

    def full_disparity(self, shape: tuple[int, int]) -> F32:
        """(H, W) disparity [px at full scale] on the full left grid (each matching-scale
        pixel's value × ``scale`` over its scale² block; NaN = none)."""
        return to_full_grid(self.disparity * np.float32(self.scale), self.scale, shape, np.nan)

    def surface(self) -> SeenSurface:
        """The depth as a :class:`SeenSurface` (``source="disparity"``)."""
        return SeenSurface(self.depth, self.camera, SOURCE)


def to_full_grid(values: NDArray, scale: int, shape: tuple[int, int], fill: float) -> F32:
    """(H, W) ``values`` of the matching scale repeated over each pixel's scale² block of the
    full grid; ``fill`` where the matching grid (cut to a multiple of ``scale``) does not
    reach."""
    up = np.repeat(np.repeat(values, scale, axis=0), scale, axis=1)
    out = np.full(shape, fill, np.float32)
    hh, ww = min(shape[0], up.shape[0]), min(shape[1], up.shape[1])
    out[:hh, :ww] = up[:hh, :ww]
    return out


def rectified_left_camera(rect: Rectification) -> CameraModel:
    """The rectified left camera: intrinsics K_r, no distortion, pose ``T_world_rect``."""
    width, height = rect.size
    return CameraModel(rect.K.copy(), int(width), int(height), rect.T_world_rect,
                       np.zeros(5))


def rectified_baseline(rect: Rectification) -> float:
    """Baseline B [m] of the rectified pair, from P2 = K_r [I | (−B, 0, 0)ᵀ]: d = f·B / z."""
    return float(-rect.P2[0, 3] / rect.P2[0, 0])


def full_depth_range(focal: float, baseline: float, width: int) -> tuple[float, float]:
    """The depths [m] searched where nothing narrows them: from a disparity of half the image
    ``width`` [px] (focal [px], baseline [m]) out to infinity."""
    return focal * baseline / (width / 2), math.inf


def disparity_range(focal: float, baseline: float, z_range: tuple[float, float]
                    ) -> tuple[int, int]:
    """(minDisparity, numDisparities) covering depths ``z_range`` [m] for focal [px] and
    baseline [m] at one scale; numDisparities is a positive multiple of 16."""
    z_near, z_far = (float(z) for z in z_range)
    if not (0 < z_near < z_far):
        raise InputError("stereo options", "dense.z_range",
                         f"expected 0 < near < far [m], got {z_range}")
    d_min = max(0, math.floor(focal * baseline / z_far))
    d_max = math.ceil(focal * baseline / z_near)
    return d_min, max(16, 16 * math.ceil((d_max - d_min + 1) / 16))


def matching_scale(width: int, max_width: int) -> int:
    """The integer box-averaging factor that makes ``width`` at most ``max_width`` (1 for
    ``max_width`` <= 0)."""
    return max(1, math.ceil(width / max_width)) if max_width > 0 else 1


SGBM_MODES = (cv2.STEREO_SGBM_MODE_SGBM, cv2.STEREO_SGBM_MODE_HH, cv2.STEREO_SGBM_MODE_SGBM_3WAY,
              cv2.STEREO_SGBM_MODE_HH4)


def _check(p: DenseParams) -> None:
    if p.block_size < 1 or p.block_size % 2 == 0:
        raise InputError("stereo options", "dense.block_size",
                         f"expected an odd number of pixels, got {p.block_size}")
    if p.channels not in ("luminance", "rgb"):
        raise InputError("stereo options", "dense.channels",
                         f"expected luminance or rgb, got {p.channels!r}")
    if p.mode not in SGBM_MODES:
        raise InputError("stereo options", "dense.mode",
                         f"expected one of {', '.join(map(str, SGBM_MODES))}, got {p.mode}")


def _shrink(image: NDArray[np.uint8], scale: int) -> NDArray[np.uint8]:
    if scale == 1:
        return image
    h, w = image.shape[0] // scale, image.shape[1] // scale
    small = cv2.resize(image[:h * scale, :w * scale], (w, h), interpolation=cv2.INTER_AREA)
    return np.asarray(small, dtype=np.uint8)


def _match(matcher: cv2.StereoSGBM, left: NDArray[np.uint8], right: NDArray[np.uint8],
           d_min: int, pad: int) -> F32:
    """SGBM disparity of ``left`` [px] (NaN = invalid), the pair padded on the left by
    ``pad`` columns (edge values) so that its first columns are searched too."""
    if pad:
        border = ((0, 0), (pad, 0)) + (((0, 0),) if left.ndim == 3 else ())
        left, right = np.pad(left, border, mode="edge"), np.pad(right, border, mode="edge")
    raw = matcher.compute(np.ascontiguousarray(left), np.ascontiguousarray(right))[:, pad:]
    disparity = raw.astype(np.float32) / 16.0
    disparity[raw < d_min * 16] = np.nan  # OpenCV marks invalid pixels (minDisparity − 1)·16
    return disparity


def left_right_consistent(disparity: F32, right_disparity: F32, max_diff: float
                          ) -> NDArray[np.bool_]:
    """(h, w) left pixels whose disparity d agrees within ``max_diff`` [px] with the
    right-to-left disparity at the right pixel u − d they are matched to."""
    h, w = disparity.shape
    u = np.round(np.arange(w, dtype=np.float32)[None, :] - disparity)
    ok = np.isfinite(u) & (u >= 0) & (u < w)
    rows, cols = np.nonzero(ok)
    back = right_disparity[rows, u[rows, cols].astype(np.intp)]
    good = np.zeros((h, w), bool)
    good[rows, cols] = np.abs(back - disparity[rows, cols]) <= max_diff
    return good


def sgbm_disparity(left: NDArray[np.uint8], right: NDArray[np.uint8], d_min: int, n_disp: int,
                   p: DenseParams) -> F32:
    """(h, w) SGBM disparity of a rectified pair (colour or grey) [px], NaN = no consistent
    match: invalid for SGBM (uniqueness, speckles, OpenCV's own ``disp12MaxDiff`` check) or,
    with ``right_matcher``, inconsistent with the right-to-left match."""
    channels = 1 if left.ndim == 2 else left.shape[2]
    block = int(p.block_size)
    matcher = cv2.StereoSGBM.create(
        minDisparity=int(d_min), numDisparities=int(n_disp), blockSize=block,
        P1=int(round(p.p1 * channels * block * block)),
        P2=int(round(p.p2 * channels * block * block)),
        disp12MaxDiff=int(p.lr_max_diff), preFilterCap=int(p.pre_filter_cap),
        uniquenessRatio=int(p.uniqueness_ratio), speckleWindowSize=int(p.speckle_window),
        speckleRange=int(p.speckle_range), mode=int(p.mode))
    pad = d_min + n_disp if p.pad_left else 0
    disparity = _match(matcher, left, right, d_min, pad)
    if p.right_matcher and p.lr_max_diff >= 0:
        # the right image's disparities: the pair mirrored (right ↔ left, u → w − 1 − u)
        mirrored = _match(matcher, right[:, ::-1], left[:, ::-1], d_min, pad)[:, ::-1]
        disparity[~left_right_consistent(disparity, mirrored, p.lr_max_diff)] = np.nan
    return disparity


def textured_pixels(image: NDArray[np.uint8], min_texture: float) -> NDArray[np.bool_]:
    """(h, w) pixels whose horizontal central difference, largest over the channels, is at
    least ``min_texture`` [grey levels / px]."""
    out = np.zeros(image.shape[:2], bool)
    if image.shape[1] < 3:
        return out
    diff = cv2.absdiff(image[:, 2:], image[:, :-2])
    if diff.ndim == 3:
        diff = reduce(np.maximum, np.moveaxis(diff, 2, 0))
    out[:, 1:-1] = diff >= 2.0 * min_texture
    return out


def supported_disparity(disparity: F32, textured: NDArray[np.bool_], p: DenseParams) -> F32:
    """``disparity`` where texture supports it, NaN elsewhere.

    Kept: pixels within ``texture_radius`` of a textured pixel, with SGBM's disparity; and the
    pixels of a row span between two textured pixels with a disparity, each at most ``span_max``
    away, whose disparities agree within ``span_tolerance`` (relative), with the linear
    interpolation of the two ends' disparities — the face between two edges taken as a plane
    (the disparity of a plane is affine in the pixel), where SGBM's own fill of a textureless
    face is a staircase biased towards one edge."""
    r = max(0, int(p.texture_radius))
    if r:
        kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))
        near = cv2.dilate(textured.astype(np.uint8), kernel).astype(bool)
    else:
        near = textured
    out = np.where(near, disparity, np.float32(np.nan)).astype(np.float32)
    if p.span_max > 0 and disparity.size:
        h, w = disparity.shape
        ends = textured & np.isfinite(disparity)
        col = np.broadcast_to(np.arange(w, dtype=np.int32), (h, w))
        none = np.int32(-(1 << 30))
        left = np.maximum.accumulate(np.where(ends, col, none), axis=1)
        right = (w - 1) - np.maximum.accumulate(np.where(ends[:, ::-1], col, none),
                                                axis=1)[:, ::-1]
        inside = (col - left <= p.span_max) & (right - col <= p.span_max) & ~near
        rows, cols = np.nonzero(inside)
        ul, ur = left[rows, cols], right[rows, cols]
        dl, dr = disparity[rows, ul], disparity[rows, ur]
        agree = np.abs(dl - dr) <= p.span_tolerance * np.maximum(dl, dr)
        rows, cols, ul, ur = rows[agree], cols[agree], ul[agree], ur[agree]
        dl, dr = dl[agree], dr[agree]
        t = (cols - ul).astype(np.float32) / (ur - ul).astype(np.float32)
        out[rows, cols] = dl + t * (dr - dl)
    return out


def nearest_within(disparity: F32, radius: int) -> F32:
    """``disparity`` with every measured pixel raised to the largest (nearest) measured
    disparity within ``radius`` [px] (NaN: not measured, stays so); ``radius`` 0: as is."""
    r = int(radius)
    if r <= 0 or not disparity.size:
        return disparity
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))
    near = cv2.dilate(np.nan_to_num(disparity, nan=0.0), kernel)
    return np.where(np.isfinite(disparity), np.maximum(disparity, near),
                    disparity).astype(np.float32)


def dense_depth(left: NDArray[np.uint8], right: NDArray[np.uint8], rect: Rectification,
                p: DenseParams) -> DenseDepth:
    """Dense depth of the *rectified* pair ``left``, ``right`` (RGB uint8, same size as
    ``rect.size``) in the rectified left camera (see the module docstring).

    Raises :class:`InputError` for images of different sizes or bad parameters.
    """
    _check(p)
    if left.shape != right.shape:
        raise InputError("right", "image size", f"expected {left.shape[1]}x{left.shape[0]} "
                                                f"like the left image, got {right.shape[1]}x"
                                                f"{right.shape[0]}")
    height, width = left.shape[:2]
    if (width, height) != tuple(rect.size):
        raise InputError("left", "image size", f"expected {rect.size[0]}x{rect.size[1]} as in "
                                               f"the calibration, got {width}x{height}")
    scale = matching_scale(width, int(p.max_width))
    focal, baseline = rect.focal, rectified_baseline(rect)
    z_range = p.z_range or full_depth_range(focal, baseline, width)
    d_min, n_disp = disparity_range(focal / scale, baseline, z_range)
    small_l, small_r = _shrink(left, scale), _shrink(right, scale)
    h, w = small_l.shape[:2]
    camera = rectified_left_camera(rect)
    searched = w if p.pad_left else w - (d_min + n_disp)  # columns SGBM can match
    if h < p.block_size or searched <= p.block_size // 2:  # OpenCV refuses: nothing to match
        empty = np.full((height, width), np.nan, np.float32)
        return DenseDepth(np.full((h, w), np.nan, np.float32), np.zeros((h, w), bool), empty,
                          camera, scale, (d_min, n_disp))
    pair = (small_l, small_r) if p.channels == "rgb" else tuple(
        np.asarray(cv2.cvtColor(img, cv2.COLOR_RGB2GRAY), dtype=np.uint8)
        for img in (small_l, small_r))
    disparity = sgbm_disparity(pair[0], pair[1], d_min, n_disp, p)
    textured = textured_pixels(small_l, p.min_texture)
    kept = nearest_within(supported_disparity(disparity, textured, p), p.foreground_radius)
    with np.errstate(divide="ignore", invalid="ignore"):
        z = (focal * baseline / (scale * kept)).astype(np.float32)
    depth = to_full_grid(z, scale, (height, width), np.nan)
    return DenseDepth(disparity, textured, depth, camera, scale, (d_min, n_disp))


def disparity_window(dense: DenseDepth, shape: tuple[int, int], radius: int
                     ) -> tuple[F32, F32]:
    """(H, W) lowest and highest of SGBM's disparities [px at full scale] within ``radius``
    [px] of each full-scale left pixel (+inf / −inf where it found none): the prior the edge
    matcher's candidates are gated with (:func:`~ega.vision_backends.stereo.match.match`).
    An edge lies between its two sides' disparities — a silhouette has the near side's — so
    the window's range, not one pixel's value, is what it must agree with."""
    d = dense.disparity * np.float32(dense.scale)
    k = cv2.getStructuringElement(cv2.MORPH_RECT, (2 * radius + 1, 2 * radius + 1))
    lo = cv2.erode(np.where(np.isfinite(d), d, np.inf).astype(np.float32), k)
    hi = cv2.dilate(np.where(np.isfinite(d), d, -np.inf).astype(np.float32), k)
    return (to_full_grid(lo, dense.scale, shape, np.inf),
            to_full_grid(hi, dense.scale, shape, -np.inf))

