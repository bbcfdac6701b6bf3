"""Real stereo pairs: two image files and an OpenCV stereo calibration → a :class:`Capture`."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ega.calibration.files import read_stereo_calibration
from ega.errors import InputError
from ega.specs import Capture

MAX_IMAGE_BYTES = 256_000_000
"""The largest image file read [bytes] (a 64-megapixel PNG is about 200 MB)."""


def read_rgb(path: str | Path) -> NDArray[np.uint8]:
    """(H, W, 3) uint8 RGB of an image file (grey images are repeated to three channels)."""
    import cv2

    p = Path(path)
    if not p.is_file():
        raise InputError(str(p), "file", "not found")
    size = p.stat().st_size
    if size > MAX_IMAGE_BYTES:
        raise InputError(str(p), "file", f"is {size / 1e6:.0f} MB; expected at most "
                                         f"{MAX_IMAGE_BYTES / 1e6:.0f} MB")
    try:
        img = cv2.imread(str(p), cv2.IMREAD_COLOR)
    except cv2.error as exc:  # e.g. a header claiming more pixels than OpenCV will allocate
        reason = str(exc).strip().splitlines()[-1].split(" in function")[0][-120:]
        raise InputError(str(p), "file", f"OpenCV cannot read it ({reason})") from None
    if img is None or img.ndim != 3 or img.shape[2] != 3:
        raise InputError(str(p), "file", "expected an image OpenCV can read (PNG, JPEG, ...)")
    return np.ascontiguousarray(img[:, :, ::-1])


def read_stereo_capture(left: str | Path, right: str | Path, calib: str | Path) -> Capture:
    """The capture of an image pair with its calibration (``stereo.yml`` or
    ``intrinsics.yml`` + ``extrinsics.yml``; see :mod:`ega.calibration.files`).

    The images must have the same size, and the size the calibration states (if it states one).
    """
    left_img, right_img = read_rgb(left), read_rgb(right)
    (hl, wl), (hr, wr) = left_img.shape[:2], right_img.shape[:2]
    if (hl, wl) != (hr, wr):
        raise InputError(str(right), "image size", f"expected {wl}x{hl} like the left image "
                                                   f"{left}, got {wr}x{hr}")
    calibration = read_stereo_calibration(calib, image_size=(wl, hl))
    if (calibration.left.width, calibration.left.height) != (wl, hl):
        raise InputError(str(left), "image size",
                         f"expected {calibration.left.width}x{calibration.left.height} as in "
                         f"the calibration {calib}, got {wl}x{hl}")
    return Capture(left=left_img, right=right_img, calibration=calibration)
