"""OpenCV stereo calibration files → :class:`~ega.camera.StereoCalibration` (and back).

Two layouts are read with ``cv2.FileStorage`` (YAML or XML):

- a single ``stereo.yml``: ``K1 D1 K2 D2 R T`` as ``cv2.stereoCalibrate`` gives them (T in
  metres), the image size as ``image_width`` / ``image_height`` (or ``image_size: [w, h]``),
  optionally ``T_world_left`` (4 × 4 pose of the left camera in the world, an ega extension;
  without it the world frame is the left camera frame) and ``depth_range: [near, far]`` (the
  depths [m] the rig is set up to see, an ega extension: the stereo backend's dense matcher
  searches them, else every disparity). Written by ``ega calibrate`` and by the simulator's
  ``ega scene render``; rectification nodes (R1 R2 P1 P2 Q) are ignored.
- OpenCV's ``stereo_calib`` sample: ``intrinsics.yml`` (``M1 D1 M2 D2``) with
  ``extrinsics.yml`` (``R T R1 R2 P1 P2 Q``) beside it. These files hold no image size, so it
  comes from the images (``image_size``); T must be in metres (the sample's ``squareSize``).

Every problem is one :class:`~ega.errors.InputError` naming the file, the node and what was
expected.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ega.camera import CameraModel, StereoCalibration
from ega.errors import InputError

F64 = NDArray[np.float64]
DISTORTION_SIZES = (0, 4, 5, 8, 12, 14)
FOCAL_RANGE = (10.0, 100_000.0)
"""Focal lengths a camera matrix may hold [px] (a 1e-9 px focal length is a typo)."""
MAX_DISTORTION = 1000.0
"""Largest |coefficient| accepted (wide-angle rational models reach tens; 1e10 is a typo)."""
MAX_IMAGE_SIDE = 100_000
"""The largest image width or height a calibration may give [px]."""
BASELINE_RANGE = (1e-4, 100.0)
"""The stereo baseline |T| a calibration may give [m] (zero is no stereo; 1e300 is a typo)."""
MAX_MATRIX_SIDE = 16
"""The most rows or columns of a matrix node (the largest, a 14-coefficient distortion, is
1x14)."""


class _Storage:
    """A FileStorage opened for reading with typed, validated accessors."""

    def __init__(self, path: Path) -> None:
        import cv2

        self.path = str(path)
        if not path.is_file():
            raise InputError(self.path, "file", "not found")
        try:
            self.fs = cv2.FileStorage(self.path, cv2.FILE_STORAGE_READ)
            opened = self.fs.isOpened()
        except Exception:  # noqa: BLE001 - cv2 raises cv2.error or SystemError on bad syntax
            opened = False
        if not opened:
            raise InputError(self.path, "file", "expected an OpenCV FileStorage file (YAML or "
                                                "XML, e.g. written by cv2.FileStorage)")

    def node(self, name: str) -> Any:
        """The top-level node ``name`` (an empty node when missing)."""
        try:
            return self.fs.getNode(name)
        except Exception:  # noqa: BLE001 - cv2.error: the document is not a map of nodes
            raise InputError(self.path, "file", "expected a map of named nodes (an OpenCV "
                                                "FileStorage file)") from None

    def has(self, name: str) -> bool:
        return not self.node(name).empty()

    def matrix(self, name: str, what: str) -> F64:
        node = self.node(name)
        if node.empty():
            raise InputError(self.path, name, f"missing; expected {what}")
        value = None
        if node.isSeq():
            value = _reals(node)
        elif node.isReal() or node.isInt():
            value = np.array([[node.real()]])
        elif node.isMap():
            value = self._opencv_matrix(name, node)
        if value is None:
            raise InputError(self.path, name, f"expected {what} (an OpenCV matrix), got a "
                                              "node that is not a matrix")
        value = np.asarray(value, dtype=float)
        if not np.all(np.isfinite(value)):
            raise InputError(self.path, name, f"expected {what} with finite entries")
        return value

    def _opencv_matrix(self, name: str, node: Any) -> F64 | None:
        """An ``!!opencv-matrix`` map (rows, cols, dt, data) read node by node: OpenCV's own
        ``FileNode.mat()`` aborts the process on some malformed maps (rows: 1e300)."""
        rows, cols, data = node.getNode("rows"), node.getNode("cols"), node.getNode("data")
        if not (rows.isInt() and cols.isInt() and data.isSeq()):
            return None
        r, c = int(rows.real()), int(cols.real())
        if not (1 <= r <= MAX_MATRIX_SIDE and 1 <= c <= MAX_MATRIX_SIDE):
            raise InputError(self.path, name, f"expected rows and cols in 1..{MAX_MATRIX_SIDE}"
                                              f", got {r}x{c}")
        values = _reals(data)
        if values is None or values.size != r * c:
            got = "a nested sequence" if values is None else f"{values.size} values"
            raise InputError(self.path, name, f"expected {r}x{c} = {r * c} data values, got "
                                              f"{got}")
        return values.reshape(r, c)

    def close(self) -> None:
        self.fs.release()


def _reals(node: Any) -> F64 | None:
    """A FileStorage sequence of numbers as a 1-D array, or None when an item is not a
    number."""
    if node.size() > MAX_MATRIX_SIDE ** 2:
        return None
    items = [node.at(k) for k in range(node.size())]
    if not all(i.isReal() or i.isInt() for i in items):
        return None
    return np.array([i.real() for i in items], float)


def _shape(src: _Storage, name: str, m: F64, shape: tuple[int, int], what: str) -> F64:
    if m.shape != shape and not (m.ndim == 1 and shape[1] == 1 and m.shape == (shape[0],)):
        got = "x".join(str(s) for s in m.shape) if m.ndim == 2 else f"{m.size} values"
        raise InputError(src.path, name, f"expected {what}, got {got}")
    return m.reshape(shape)


def _camera_matrix(src: _Storage, names: Sequence[str]) -> F64:
    name = next((n for n in names if src.has(n)), names[0])
    what = "a 3x3 camera matrix [[fx, s, cx], [0, fy, cy], [0, 0, 1]]"
    K = _shape(src, name, src.matrix(name, what), (3, 3), "a 3x3 camera matrix")
    if not (K[0, 0] > 0 and K[1, 1] > 0 and np.allclose(K[2], [0, 0, 1]) and abs(K[1, 0]) < 1e-9):
        raise InputError(src.path, name, f"expected {what} with fx, fy > 0, got "
                                         f"{np.round(K, 6).tolist()}")
    lo, hi = FOCAL_RANGE
    if not (lo <= K[0, 0] <= hi and lo <= K[1, 1] <= hi):
        raise InputError(src.path, name, f"expected focal lengths fx, fy in [{lo:g}, {hi:g}] "
                                         f"px, got {K[0, 0]:g}, {K[1, 1]:g}")
    return K


def _distortion(src: _Storage, name: str) -> F64:
    if not src.has(name):
        raise InputError(src.path, name, "missing; expected distortion coefficients "
                                         "(k1 k2 p1 p2 [k3 ...]), zeros if none")
    D = src.matrix(name, "distortion coefficients").reshape(-1)
    if D.size not in DISTORTION_SIZES:
        raise InputError(src.path, name, "expected 4, 5, 8, 12 or 14 distortion coefficients, "
                                         f"got {D.size}")
    if np.abs(D).max(initial=0.0) > MAX_DISTORTION:
        raise InputError(src.path, name, f"expected distortion coefficients within "
                                         f"±{MAX_DISTORTION:g}, got {np.abs(D).max():g}")
    return D if D.size else np.zeros(5)


def _rotation(src: _Storage, name: str) -> F64:
    R = _shape(src, name, src.matrix(name, "a 3x3 rotation matrix"), (3, 3),
               "a 3x3 rotation matrix")
    err = float(np.abs(R @ R.T - np.eye(3)).max())
    det = float(np.linalg.det(R))
    if err > 1e-4 or det < 0:
        raise InputError(src.path, name, "expected an orthonormal rotation (R Rᵀ = I, det R = "
                                         f"+1), got max |R Rᵀ − I| = {err:.3g}, det = {det:.3g}")
    return R


def _translation(src: _Storage, name: str) -> F64:
    T = _shape(src, name, src.matrix(name, "a 3x1 translation [m]"), (3, 1),
               "a 3x1 translation [m]").reshape(3)
    lo, hi = BASELINE_RANGE
    if not np.all(np.abs(T) <= hi):
        raise InputError(src.path, name, f"expected a 3x1 translation [m] of at most {hi:g} m "
                                         f"(the baseline), got {np.abs(T).max():g}")
    baseline = float(np.linalg.norm(T))
    if baseline < lo:
        raise InputError(src.path, name, f"expected a 3x1 translation [m] (the baseline) of at "
                                         f"least {lo:g} m, got {baseline:g}")
    return T


def _pose(src: _Storage, name: str) -> F64:
    T = _shape(src, name, src.matrix(name, "a 4x4 rigid pose"), (4, 4), "a 4x4 rigid pose")
    R = T[:3, :3]
    if (not np.allclose(T[3], [0, 0, 0, 1]) or np.abs(R @ R.T - np.eye(3)).max() > 1e-4
            or np.linalg.det(R) < 0):
        raise InputError(src.path, name, "expected a 4x4 rigid pose [[R, t], [0, 0, 0, 1]] "
                                         "with an orthonormal R")
    return T


def _depth_range(src: _Storage, name: str = "depth_range") -> tuple[float, float] | None:
    if not src.has(name):
        return None
    v = src.matrix(name, "[near, far] depths [m]").reshape(-1)
    if not (v.size == 2 and np.isfinite(v[0]) and 0 < v[0] < v[1]):  # far may be .inf
        raise InputError(src.path, name, f"expected [near, far] depths [m] with 0 < near < far, "
                                         f"got {np.round(v, 6).tolist()}")
    return float(v[0]), float(v[1])


def _image_size(src: _Storage, given: tuple[int, int] | None) -> tuple[int, int]:
    if src.has("image_width") or src.has("image_height"):
        size = []
        for name in ("image_width", "image_height"):
            v = src.matrix(name, f"the {name[6:]} [px]").reshape(-1)
            if v.size != 1:
                raise InputError(src.path, name, f"expected one number [px], got {v.size} "
                                                 "values")
            _check_side(src, name, v[0])
            size.append(v[0])
        return int(size[0]), int(size[1])
    elif src.has("image_size"):
        v = src.matrix("image_size", "the image size [width, height] [px]").reshape(-1)
        if v.size != 2:
            raise InputError(src.path, "image_size", f"expected [width, height], got {v.size} "
                                                     "values")
        for side in v:
            _check_side(src, "image_size", side)
        return int(v[0]), int(v[1])
    elif given is not None:
        return given
    raise InputError(src.path, "image_width", "missing; expected image_width and "
                                              "image_height [px] (or give the images)")


def _check_side(src: _Storage, name: str, side: float) -> None:
    if not (float(side).is_integer() and 0 < side <= MAX_IMAGE_SIDE):
        raise InputError(src.path, name, f"expected a positive integer pixel size up to "
                                         f"{MAX_IMAGE_SIDE}, got {float(side):g}")


def _build(K1: F64, D1: F64, K2: F64, D2: F64, R: F64, T: F64, size: tuple[int, int],
           T_world_left: F64, depth_range: tuple[float, float] | None = None
           ) -> StereoCalibration:
    T_rl = np.eye(4)
    T_rl[:3, :3], T_rl[:3, 3] = R, T
    T_world_right = T_world_left @ np.linalg.inv(T_rl)
    w, h = size
    return StereoCalibration(CameraModel(K1, w, h, T_world_left, D1),
                             CameraModel(K2, w, h, T_world_right, D2), depth_range)


def read_stereo_calibration(path: str | Path, image_size: tuple[int, int] | None = None,
                            extrinsics: str | Path | None = None) -> StereoCalibration:
    """Read ``stereo.yml``, the ``intrinsics.yml`` + ``extrinsics.yml`` pair or a Middlebury
    ``calib.txt`` (:mod:`ega.calibration.middlebury`).

    ``path`` is a stereo.yml, an intrinsics.yml (the extrinsics file is ``extrinsics`` or
    ``extrinsics.yml`` in the same folder), a calib.txt or a folder holding one of them.
    ``image_size`` (width, height) [px] is used when the file has none.
    """
    from ega.calibration.middlebury import is_middlebury_calib, read_middlebury_calib

    path = Path(path)
    if path.is_dir():
        found = [path / n for n in ("stereo.yml", "calib.txt") if (path / n).is_file()]
        path = found[0] if found else path / "intrinsics.yml"
    if path.is_file() and is_middlebury_calib(path):
        return read_middlebury_calib(path)
    src = _Storage(path)
    try:
        if src.has("M1") and not src.has("K1"):
            ext_path = Path(extrinsics) if extrinsics is not None else path.with_name(
                "extrinsics" + path.suffix)
            ext = _Storage(ext_path)
            try:
                R, T = _rotation(ext, "R"), _translation(ext, "T")
            finally:
                ext.close()
            K1, K2 = _camera_matrix(src, ("M1",)), _camera_matrix(src, ("M2",))
            D1, D2 = _distortion(src, "D1"), _distortion(src, "D2")
            size = _image_size(src, image_size)
            T_wl = np.eye(4)
        else:
            K1, K2 = _camera_matrix(src, ("K1", "M1")), _camera_matrix(src, ("K2", "M2"))
            D1, D2 = _distortion(src, "D1"), _distortion(src, "D2")
            R, T = _rotation(src, "R"), _translation(src, "T")
            size = _image_size(src, image_size)
            T_wl = _pose(src, "T_world_left") if src.has("T_world_left") else np.eye(4)
        depth_range = _depth_range(src)
    finally:
        src.close()
    return _build(K1, D1, K2, D2, R, T, size, T_wl, depth_range)


def write_stereo_calibration(path: str | Path, calib: StereoCalibration,
                             world_frame: bool = False, rectification: bool = False) -> None:
    """Write ``stereo.yml``: image size, ``K1 D1 K2 D2 R T`` (T in metres), with
    ``rectification`` the rectification ``R1 R2 P1 P2 Q`` as ``cv2.stereoRectify`` gives it
    (zero disparity at infinity; identity rotations for an already rectified pair), with
    ``world_frame`` the left camera's pose ``T_world_left`` (4 × 4 [m], an ega extension),
    and ``depth_range`` when the calibration has one. ``ega scene render`` writes both."""
    import cv2

    left, right = calib.left, calib.right
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    try:
        fs.write("image_width", int(left.width))
        fs.write("image_height", int(left.height))
        nodes = [("K1", left.K), ("D1", left.distortion.reshape(1, -1)), ("K2", right.K),
                 ("D2", right.distortion.reshape(1, -1)), ("R", calib.R),
                 ("T", calib.T.reshape(3, 1))]
        if rectification:
            R1, R2, P1, P2, Q, _, _ = cv2.stereoRectify(
                left.K, left.distortion, right.K, right.distortion, (left.width, left.height),
                calib.R, calib.T.reshape(3, 1), alpha=0, flags=cv2.CALIB_ZERO_DISPARITY)
            nodes += [(name, np.asarray(m, dtype=np.float64)) for name, m in
                      (("R1", R1), ("R2", R2), ("P1", P1), ("P2", P2), ("Q", Q))]
        if world_frame:
            nodes.append(("T_world_left", left.T_world_camera))
        if calib.depth_range is not None:
            nodes.append(("depth_range", np.reshape(calib.depth_range, (1, 2))))
        for name, value in nodes:
            fs.write(name, np.asarray(value, dtype=np.float64))
    finally:
        fs.release()
