"""Debug images of a perception run (``ega perceive --debug-dir``), drawn with OpenCV.

- ``primitives.png``: the left image with each 2D primitive as a short line segment along its
  image tangent, coloured by orientation (hue = θ / π; θ ∈ [0, π) from +u towards +v).
- ``contours.png``: each contour as a polyline through its primitives' pixels, one colour each.
- ``matches.png`` (backends that match, e.g. stereo): left and right images side by side, a
  line between the primitives of each accepted match (:func:`draw_matches`).

:func:`primitive_views` draws from any :class:`~ega.primitives.PrimitiveSet` with ``pixel``
(e.g. the oracle's), the image orientation coming from projecting X and X + εΘ into the left
camera; a backend with views of its own offers ``perceive_debug``
(:class:`~ega.specs.DebugViews`). All images are BGR uint8 of the input size (``matches``:
twice the width).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

from ega.primitives import PrimitiveSet
from ega.specs import Capture

U8 = NDArray[np.uint8]
F64 = NDArray[np.float64]

HALF_LENGTH = 3.0
"""Half length of a drawn primitive segment [px]."""


def _bgr(rgb: NDArray) -> U8:
    img = np.asarray(rgb)
    if img.ndim == 2:
        img = np.repeat(img[:, :, None], 3, axis=2)
    return np.ascontiguousarray(img[:, :, 2::-1], dtype=np.uint8)


def dimmed(rgb: NDArray, factor: float = 0.6) -> U8:
    """BGR copy of ``rgb`` darkened, so that the drawing stands out."""
    return (_bgr(rgb).astype(np.float32) * factor).astype(np.uint8)


def orientation_colours(theta: NDArray) -> U8:
    """(N, 3) BGR colours with hue θ / π (θ in radians, axial) at full saturation."""
    hue = (np.mod(np.asarray(theta, float).ravel(), np.pi) / np.pi * 180.0).astype(np.uint8)
    if hue.size == 0:
        return np.zeros((0, 3), np.uint8)
    hsv = np.stack([hue, np.full_like(hue, 255), np.full_like(hue, 255)], axis=-1)
    return np.asarray(cv2.cvtColor(hsv.reshape(-1, 1, 3), cv2.COLOR_HSV2BGR),
                      np.uint8).reshape(-1, 3)


def distinct_colours(n: int, seed: int = 0) -> U8:
    """(n, 3) bright BGR colours, well spread in hue (golden-ratio steps)."""
    if n <= 0:
        return np.zeros((0, 3), np.uint8)
    hue = (np.mod(np.arange(n) * 0.618034 + 0.1 * seed, 1.0) * 180).astype(np.uint8)
    val = np.where(np.arange(n) % 2 == 0, 255, 200).astype(np.uint8)
    hsv = np.stack([hue, np.full(n, 255, np.uint8), val], axis=-1)
    return np.asarray(cv2.cvtColor(hsv.reshape(-1, 1, 3), cv2.COLOR_HSV2BGR),
                      np.uint8).reshape(-1, 3)


def _point(p: NDArray) -> tuple[int, int]:
    """Pixel (u, v) as OpenCV's fixed-point (4 fractional bits) integers."""
    return int(round(p[0] * 16)), int(round(p[1] * 16))


def draw_primitives(rgb: NDArray, uv: NDArray, theta: NDArray,
                    half_length: float = HALF_LENGTH) -> U8:
    """The image (BGR) with a segment of ±``half_length`` [px] along each tangent θ [rad]."""
    out = dimmed(rgb)
    uv, theta = np.asarray(uv, float).reshape(-1, 2), np.asarray(theta, float).ravel()
    ok = np.all(np.isfinite(uv), axis=1) & np.isfinite(theta)
    d = half_length * np.column_stack([np.cos(theta), np.sin(theta)])
    for p, q, c in zip(uv[ok] - d[ok], uv[ok] + d[ok], orientation_colours(theta[ok]),
                       strict=True):
        cv2.line(out, _point(p), _point(q), tuple(int(x) for x in c), 1, cv2.LINE_AA, 4)
    return out


def draw_contours(rgb: NDArray, uv: NDArray, contours: Sequence[NDArray]) -> U8:
    """The image (BGR) with each contour as a polyline through ``uv[contour]`` [px]."""
    out = dimmed(rgb)
    uv = np.asarray(uv, float).reshape(-1, 2)
    for c, colour in zip(contours, distinct_colours(len(contours)), strict=True):
        pts = uv[np.asarray(c, dtype=np.int64)]
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        if len(pts) == 0:
            continue
        fixed = np.round(pts * 16).astype(np.int32).reshape(-1, 1, 2)
        col = tuple(int(x) for x in colour)
        cv2.polylines(out, [fixed], False, col, 1, cv2.LINE_AA, 4)
        for p in (pts[0], pts[-1]):
            cv2.circle(out, _point(p), 2 * 16, col, -1, cv2.LINE_AA, 4)
    return out


def draw_matches(left: NDArray, right: NDArray, uv_left: NDArray, uv_right: NDArray) -> U8:
    """Left and right (BGR) side by side, a line between each matched pair of pixels [px]."""
    h, w = np.asarray(left).shape[:2]
    out = np.concatenate([dimmed(left), dimmed(right)], axis=1)
    uv_l = np.asarray(uv_left, float).reshape(-1, 2)
    uv_r = np.asarray(uv_right, float).reshape(-1, 2) + [w, 0.0]
    for p, q, c in zip(uv_l, uv_r, distinct_colours(len(uv_l), seed=3), strict=True):
        col = tuple(int(x) for x in c)
        cv2.line(out, _point(p), _point(q), col, 1, cv2.LINE_AA, 4)
        cv2.circle(out, _point(p), 2 * 16, col, 1, cv2.LINE_AA, 4)
        cv2.circle(out, _point(q), 2 * 16, col, 1, cv2.LINE_AA, 4)
    return out


def image_orientation(prims: PrimitiveSet, capture: Capture, step: float = 1e-3) -> F64:
    """(N,) image tangent θ ∈ [0, π) [rad] of 3D primitives: the left-camera projections of
    X and X + ``step``·Θ [m]."""
    cam = capture.calibration.left
    if len(prims) == 0:
        return np.zeros(0)
    a = cam.project(prims.position)
    b = cam.project(prims.position + step * prims.direction)
    d = b - a
    return np.mod(np.arctan2(d[:, 1], d[:, 0]), np.pi)


def primitive_views(prims: PrimitiveSet, capture: Capture) -> dict[str, U8]:
    """``primitives`` and ``contours`` images of any primitive set with ``pixel``, drawn on
    the capture's left image (black when it has none)."""
    cam = capture.calibration.left
    left = capture.left if capture.left is not None else \
        np.zeros((cam.height, cam.width, 3), np.uint8)
    assert prims.pixel is not None  # PrimitiveSet.__post_init__ fills it
    theta = image_orientation(prims, capture)
    return {"primitives": draw_primitives(left, prims.pixel, theta),
            "contours": draw_contours(left, prims.pixel, prims.contours)}


def prepare_directory(directory: str | Path) -> Path:
    """Create ``directory`` (and parents); a one-line :class:`InputError` when impossible."""
    from ega.errors import InputError

    d = Path(directory)
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(str(d), "--debug-dir", f"cannot create the directory "
                         f"({exc.strerror or exc})") from None
    return d


def write_views(directory: str | Path, views: Mapping[str, U8]) -> list[Path]:
    """Write each view as ``DIRECTORY/NAME.png`` (the directory is created); the paths."""
    from ega.errors import InputError

    d = prepare_directory(directory)
    paths = []
    for name, img in views.items():
        path = d / f"{name}.png"
        if not cv2.imwrite(str(path), img):
            raise InputError(str(path), "--debug-dir", "cannot write the image")
        paths.append(path)
    return paths
