"""Middlebury stereo ``calib.txt`` → :class:`~ega.camera.StereoCalibration`.

The Middlebury stereo datasets (2014 and later; vision.middlebury.edu/stereo) describe a
rectified pair in ``key=value`` lines::

    cam0=[3979.911 0 1244.772; 0 3979.911 1019.507; 0 0 1]
    cam1=[3979.911 0 1369.115; 0 3979.911 1019.507; 0 0 1]
    doffs=124.343
    baseline=193.001
    width=2964
    height=1988
    ndisp=270

``cam0``, ``cam1``: the left and right camera matrices [px] (their principal points differ by
``doffs`` in x); ``baseline`` [mm]; ``ndisp``: a bound on the disparities x_left − x_right
[px] of the scene. The cameras are parallel (R = I, T = (−baseline, 0, 0)), undistorted; the
world frame is the left camera's. ``ndisp`` gives the depths the pair can hold,
z = f·B / (d + doffs) for d in 0 … ndisp, as the calibration's ``depth_range``. Other keys are
ignored. Every problem is one :class:`~ega.errors.InputError` naming the file and the key.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ega.camera import CameraModel, StereoCalibration
from ega.errors import InputError

REQUIRED = ("cam0", "cam1", "baseline", "width", "height")


def is_middlebury_calib(path: Path) -> bool:
    """True for a text file whose first meaningful line is ``cam0=[...]``."""
    try:
        with path.open("rb") as f:
            head = f.read(512).decode("utf-8", "replace")
    except OSError:
        return False
    return head.lstrip().startswith("cam0=")


def _entries(path: Path) -> dict[str, str]:
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise InputError(str(path), "file", "expected a Middlebury calib.txt (key=value text "
                                            "lines)") from None
    out: dict[str, str] = {}
    for k, line in enumerate(text.splitlines(), start=1):
        line = line.strip()
        if not line:
            continue
        key, sep, value = line.partition("=")
        if not sep:
            raise InputError(str(path), f"line {k}", f"expected key=value, got {line[:40]!r}")
        out[key.strip()] = value.strip()
    missing = [key for key in REQUIRED if key not in out]
    if missing:
        raise InputError(str(path), missing[0], "missing; a Middlebury calib.txt needs "
                                                + ", ".join(REQUIRED))
    return out


def _number(path: Path, key: str, value: str, positive: bool = True) -> float:
    try:
        x = float(value)
    except ValueError:
        x = math.nan
    if not math.isfinite(x) or (positive and x <= 0):
        what = "a positive number" if positive else "a number"
        raise InputError(str(path), key, f"expected {what}, got {value!r}")
    return x


def _camera_matrix(path: Path, key: str, value: str) -> NDArray[np.float64]:
    what = "a 3x3 camera matrix [f 0 cx; 0 f cy; 0 0 1] [px]"
    rows = value.strip().removeprefix("[").removesuffix("]").split(";")
    try:
        K = np.array([[float(x) for x in row.split()] for row in rows], dtype=float)
    except ValueError:
        raise InputError(str(path), key, f"expected {what}, got {value!r}") from None
    if K.shape != (3, 3) or not np.all(np.isfinite(K)) or K[0, 0] <= 0 or K[1, 1] <= 0 \
            or not np.allclose(K[2], [0, 0, 1]) or abs(K[1, 0]) > 1e-9:
        raise InputError(str(path), key, f"expected {what}, got {value!r}")
    return K


def read_middlebury_calib(path: str | Path) -> StereoCalibration:
    """The rectified pair ``calib.txt`` describes (see the module docstring)."""
    path = Path(path)
    if not path.is_file():
        raise InputError(str(path), "file", "not found")
    e = _entries(path)
    K0, K1 = _camera_matrix(path, "cam0", e["cam0"]), _camera_matrix(path, "cam1", e["cam1"])
    if not (np.isclose(K0[1, 1], K1[1, 1]) and np.isclose(K0[1, 2], K1[1, 2])):
        raise InputError(str(path), "cam1", "expected a rectified pair: the same fy and cy as "
                                            "cam0")
    baseline = _number(path, "baseline", e["baseline"]) / 1000.0  # mm → m
    w, h = (_number(path, key, e[key]) for key in ("width", "height"))
    if not (w.is_integer() and h.is_integer()):
        raise InputError(str(path), "width", f"expected whole pixels, got {w:g} x {h:g}")
    depth_range = None
    if "ndisp" in e:
        ndisp = _number(path, "ndisp", e["ndisp"])
        doffs = K1[0, 2] - K0[0, 2]
        fB = K0[0, 0] * baseline
        depth_range = (float(fB / (ndisp + max(doffs, 0.0))),
                       float(fB / doffs) if doffs > 0 else math.inf)
    T_right = np.eye(4)
    T_right[0, 3] = baseline  # the right camera at +x of the left: OpenCV T = (−B, 0, 0)
    return StereoCalibration(CameraModel(K0, int(w), int(h), np.eye(4), np.zeros(5)),
                             CameraModel(K1, int(w), int(h), T_right, np.zeros(5)),
                             depth_range)
