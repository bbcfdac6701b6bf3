"""The ``stereo`` backend: rectify → filter → iD → 2D primitives → match → 3D → contours.

Each stage is timed (``ega.timing.StageTimer``); :meth:`StereoBackend.run` returns every
intermediate result, :meth:`StereoBackend.perceive` only the :class:`~ega.primitives.PrimitiveSet`
(world frame, colour sides as defined in ``ega.primitives``, ``pixel`` = left-image source).
Beside the edges, the stage ``dense`` matches the rectified pair densely (SGBM,
:mod:`~ega.vision_backends.stereo.dense`) and attaches the depth as the set's ``surface``
(``source="disparity"``, the rectified left camera; ``dense.enabled=false`` skips it). Left
primitives the edge matcher leaves unmatched take the dense depth where it is unambiguous and,
at a depth jump, a match of their near side (:mod:`~ega.vision_backends.stereo.occluding`).
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ega.api import Capture, EgaError, InputError, PrimitiveSet, StageTimer, StereoCalibration
from ega.vision_backends.stereo.contours import link_contours
from ega.vision_backends.stereo.dense import (
    DenseDepth,
    dense_depth,
    disparity_window,
    full_depth_range,
    rectified_left_camera,
)
from ega.vision_backends.stereo.extract import Primitives2D, extract_primitives
from ega.vision_backends.stereo.idim import intrinsic_dimensionality, nearest_pixel
from ega.vision_backends.stereo.match import Matches, match
from ega.vision_backends.stereo.monogenic import monogenic
from ega.vision_backends.stereo.occluding import near_side_disparity
from ega.vision_backends.stereo.params import StereoParams, parse_options
from ega.vision_backends.stereo.reconstruct import (
    Primitives3D,
    at_disparities,
    concatenate,
    from_dense,
    reconstruct,
    refine_directions,
    subset,
    yield_to_dense,
)
from ega.vision_backends.stereo.rectify import Rectification, make_rectification


@dataclass(frozen=True, eq=False)
class StereoResult:
    """Everything one run produced.

    Attributes:
        primitives: the output set (world frame).
        left, right: the 2D primitives of the rectified images.
        matches: the accepted correspondences.
        reconstructed: the 3D primitives in the rectified left frame (index k ↔ primitive k),
            with the plane-intersection Θ (before the refinement along contours).
        position_cov: (M, 3, 3) covariance of each output position, world frame [m²].
        links: (L, 2) accepted 2D links between output primitives.
        rectification: how the pair was rectified.
        seconds: time per stage [s].
        dense: the dense match behind ``primitives.surface`` (None when ``dense.enabled`` is
            off).
    """

    primitives: PrimitiveSet
    left: Primitives2D
    right: Primitives2D
    matches: Matches
    reconstructed: Primitives3D
    position_cov: NDArray[np.float64]
    links: NDArray[np.int64]
    rectification: Rectification
    seconds: dict[str, float]
    dense: DenseDepth | None = None


def _dense_window(pl: Primitives2D, left: NDArray[np.int64], prior: tuple[NDArray, NDArray],
                  spread: float) -> tuple[NDArray[np.bool_], NDArray, NDArray]:
    """Whether each left primitive ``left`` sits at a depth jump (the dense disparities within
    the prior's radius span more than ``spread`` [px]), and that window's (low, high) [px]."""
    u, v = nearest_pixel(pl.uv[left], prior[0].shape)
    low, high = prior[0][v, u].astype(np.float64), prior[1][v, u].astype(np.float64)
    with np.errstate(invalid="ignore"):
        at_jump = np.isfinite(low) & np.isfinite(high) & (high - low > spread)
    return at_jump, low, high


@dataclass(frozen=True, eq=False)
class NearSide:
    """The near-side window's match (:mod:`~ega.vision_backends.stereo.occluding`) of the left
    primitives ``ids`` (sorted) that sit at a depth jump, computed once for both of its uses:
    checking the edge matches there and matching those without one."""

    ids: NDArray[np.int64]
    high: NDArray[np.float64]
    disparity: NDArray[np.float64]
    score: NDArray[np.float64]
    normal: NDArray[np.float64]

    def confident(self, min_score: float) -> NDArray[np.bool_]:
        """(len(ids),) a disparity found with a ZNCC of at least ``min_score``."""
        return np.isfinite(self.disparity) & (self.score >= min_score)


def near_side_at_jumps(pl: Primitives2D, left: NDArray[np.uint8], right: NDArray[np.uint8],
                       rec: Primitives3D, full: NDArray, prior: tuple[NDArray, NDArray],
                       p: StereoParams) -> NearSide:
    """The near side of every left primitive at a depth jump (the dense disparities within the
    prior's radius span more than ``recon.dense_spread``) that has no edge match in ``rec``,
    and, when ``recon.near_side_agreement`` checks them, of those that have one."""
    r = p.recon
    u, v = nearest_pixel(pl.uv, prior[0].shape)
    low, high = prior[0][v, u].astype(np.float64), prior[1][v, u].astype(np.float64)
    with np.errstate(invalid="ignore"):
        wanted = np.isfinite(low) & np.isfinite(high) & (high - low > r.dense_spread)
    if r.near_side_agreement < 0:
        wanted[rec.source[:, 0]] = False
    ids = np.flatnonzero(wanted)
    d, score, normal = near_side_disparity(left, right, pl.uv[ids], pl.theta[ids], full,
                                           low[ids], high[ids], r)
    return NearSide(ids, high[ids], d, score, normal)


def _near_side(rect: Rectification, pl: Primitives2D, rec: Primitives3D, full: NDArray,
               near: NearSide, p: StereoParams) -> Primitives3D:
    """The left primitives still without a depth that sit at a depth jump, matched on their
    near side; with ``near_side_agreement``, only those that agree with the dense window's
    nearest disparity."""
    r = p.recon
    rest = ~np.isin(near.ids, rec.source[:, 0])
    good = rest & near.confident(r.near_side_min_score)
    if r.near_side_agreement >= 0:
        with np.errstate(invalid="ignore"):
            good &= np.abs(near.disparity - near.high) <= r.near_side_agreement
    assert p.match.z_range is not None  # resolved by with_search_depths
    return at_disparities(rect.P1, pl, near.ids[good], near.disparity[good], full,
                          r.near_side_offset * near.normal[good], rect.focal, rect.baseline,
                          p.match.z_range, r)


def near_side_disagrees(pl: Primitives2D, rec: Primitives3D, matches: Matches, near: NearSide,
                        p: StereoParams) -> NDArray[np.bool_]:
    """(M,) the edge matches of ``rec`` at a depth jump whose near-side window finds a
    confident disparity more than ``recon.near_side_agreement`` [px] from the edge match's:
    two independent measurements that disagree (all False when the check is off)."""
    r = p.recon
    out = np.zeros(len(rec), bool)
    if r.near_side_agreement < 0 or len(rec) == 0:
        return out
    edge = rec.source[:, 1] >= 0
    pos = np.searchsorted(near.ids, rec.source[:, 0])
    at_jump = edge & (pos < len(near.ids))
    at_jump[at_jump] = near.ids[pos[at_jump]] == rec.source[at_jump, 0]
    by_left = np.full(len(pl), np.nan)
    by_left[matches.left] = matches.disparity
    k = pos[at_jump]
    with np.errstate(invalid="ignore"):
        out[at_jump] = near.confident(r.near_side_min_score)[k] & (
            np.abs(near.disparity[k] - by_left[rec.source[at_jump, 0]]) > r.near_side_agreement)
    return out


def search_depths(rect: Rectification, workspace: NDArray | None, width: int,
                  margin: float = 0.05) -> tuple[float, float]:
    """Depths [m] (near, far) to search in the rectified left camera: those of the part of
    ``workspace`` ((2, 3) box [m], world frame) that the left image sees (the box sampled on an
    11 × 11 × 11 grid), ± ``margin`` [m]; or, without a workspace (or none of it in view), the
    full range (:func:`~ega.vision_backends.stereo.dense.full_depth_range`)."""
    full = full_depth_range(rect.focal, rect.baseline, width)
    if workspace is None:
        return full
    box = np.asarray(workspace, float).reshape(2, 3)
    axes = [np.linspace(box[0, i], box[1, i], 11) for i in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    camera = rectified_left_camera(rect)
    uv = camera.project(grid)  # NaN behind the camera
    w, h = rect.size
    with np.errstate(invalid="ignore"):
        seen = (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < h)
    if not seen.any():
        return full
    T = np.linalg.inv(camera.T_world_camera)
    z = grid[seen] @ T[2, :3] + T[2, 3]
    return max(float(z.min()) - margin, full[0]), float(z.max()) + margin


def with_search_depths(p: StereoParams, rect: Rectification, workspace: NDArray | None,
                       width: int, rig_depths: tuple[float, float] | None = None
                       ) -> StereoParams:
    """``p`` with the depth ranges it leaves open (None) resolved. The edge matcher's: the
    workspace's depths (:func:`search_depths`) within those the rig is set up to see
    (``rig_depths``, the calibration's ``depth_range``), either alone where only one is known,
    else the full range. The dense matcher's: the rig's, else the full range (not the
    workspace's: what lies behind it must be matched too)."""
    full = full_depth_range(rect.focal, rect.baseline, width)
    z_match = p.match.z_range
    if z_match is None:
        z_match = search_depths(rect, workspace, width, p.match.workspace_margin)
        if rig_depths is not None:
            both = (max(z_match[0], rig_depths[0]), min(z_match[1], rig_depths[1]))
            z_match = both if both[0] < both[1] else z_match
    z_dense = p.dense.z_range or rig_depths or full
    return replace(p, match=replace(p.match, z_range=z_match),
                   dense=replace(p.dense, z_range=z_dense))


def largest_sigma(cov: NDArray[np.float64]) -> NDArray[np.float64]:
    """(M,) √ of the largest eigenvalue of each (3, 3) covariance: the 1-σ along its worst
    axis ([rad] for a unit direction's Σ_Θ, [m] for Σ_X)."""
    if len(cov) == 0:
        return np.zeros(0)
    return np.sqrt(np.maximum(np.linalg.eigvalsh(cov)[:, -1], 0.0))


def _workers() -> int:
    """Threads for the independent jobs of :meth:`StereoBackend.run`: 3, or 1 when the process
    may run on one CPU only, where threads just take turns (and their switching cost 20–25 ms
    of the 640 × 480 default pipeline's ~240 ms CPU time)."""
    affinity = getattr(os, "sched_getaffinity", None)
    return 1 if affinity is not None and len(affinity(0)) == 1 else 3


def _as_rgb(image: NDArray | None, name: str) -> NDArray[np.uint8]:
    if image is None:
        raise EgaError(f"the stereo backend needs both images; the capture has no {name} image")
    img = np.asarray(image)
    if img.ndim == 2:
        img = np.repeat(img[:, :, None], 3, axis=2)
    if img.ndim != 3 or img.shape[2] not in (3, 4):
        raise InputError("capture", name, f"expected an (H, W, 3) RGB image, got {img.shape}")
    if img.dtype != np.uint8:
        raise InputError("capture", name, f"expected uint8 pixels, got {img.dtype}")
    return np.ascontiguousarray(img[:, :, :3])


def check_pair(left: NDArray, right: NDArray, calib: StereoCalibration,
               sources: tuple[str, str] = ("left", "right")) -> None:
    """One-line :class:`InputError` when the images differ in size or from the calibration."""
    (hl, wl), (hr, wr) = left.shape[:2], right.shape[:2]
    if (hl, wl) != (hr, wr):
        raise InputError(sources[1], "image size", f"expected {wl}x{hl} like the left image, "
                                                   f"got {wr}x{hr}")
    if (calib.left.width, calib.left.height) != (wl, hl):
        raise InputError(sources[0], "image size", f"expected {calib.left.width}x"
                         f"{calib.left.height} as in the calibration, got {wl}x{hl}")


@dataclass
class StereoBackend:
    """The early-cognitive-vision front end (DESIGN §9, notes/vision-frontend.md)."""

    params: StereoParams = field(default_factory=StereoParams)
    name: str = "stereo"

    def perceive(self, capture: Capture, timer: StageTimer | None = None) -> PrimitiveSet:
        """3D primitives and contours of ``capture`` (world frame); stage times go to
        ``timer`` when given."""
        return self.run(capture, timer).primitives

    def with_options(self, options: Mapping[str, str]) -> StereoBackend:
        """The same backend with parameters overridden from strings, as the CLI gives them:
        ``SECTION.FIELD=VALUE`` (``filter.wavelength=10``, ``match.z_range=0.3,2``,
        ``match.min_epipolar_angle=10deg``). Bad keys or values raise :class:`InputError`."""
        return StereoBackend(parse_options(self.params, options))

    def run(self, capture: Capture, timer: StageTimer | None = None) -> StereoResult:
        """The full pipeline with its intermediate results and stage times."""
        timer = timer or StageTimer()
        p = self.params
        left, right = _as_rgb(capture.left, "left"), _as_rgb(capture.right, "right")
        check_pair(left, right, capture.calibration)
        with timer.stage("rectify"):
            rect = make_rectification(capture.calibration)
            left, right = rect.apply(left, right)
        p = with_search_depths(p, rect, capture.workspace, left.shape[1],
                               capture.calibration.depth_range)
        assert p.match.z_range is not None  # with_search_depths resolves it
        # the dense matcher and the two images' filter → idim → primitives chains are
        # independent: run them side by side (OpenCV and numpy's large array operations
        # release the GIL), or one after the other where the process has a single CPU. Each
        # stage reports the longer of its two images' times (side by side) or their sum.
        def timed_dense() -> tuple[Any, float]:
            t0 = time.perf_counter()
            return dense_depth(left, right, rect, p.dense), time.perf_counter() - t0

        def chain(img: NDArray[np.uint8]) -> tuple[Any, StageTimer]:
            t = StageTimer()
            with t.stage("filter"):
                m = monogenic(img, p.filter)
            with t.stage("idim"):
                d = intrinsic_dimensionality(m, p.filter.wavelength, p.idim)
            with t.stage("primitives2d"):
                prims2d = extract_primitives(img, m, d, p.extract)
            return prims2d, t

        workers = _workers()
        with ThreadPoolExecutor(max_workers=workers) as pool:
            dense_job = pool.submit(timed_dense) if p.dense.enabled else None
            jobs = [pool.submit(chain, img) for img in (left, right)]
            (pl, tl), (pr, tr) = (j.result() for j in jobs)
            dense, dense_seconds = dense_job.result() if dense_job is not None else (None, 0.0)
        if dense_job is not None:
            timer.seconds["dense"] = timer.seconds.get("dense", 0.0) + dense_seconds
        both = sum if workers == 1 else max  # one after the other, or side by side
        for name in ("filter", "idim", "primitives2d"):
            timer.seconds[name] = timer.seconds.get(name, 0.0) + both((tl.seconds[name],
                                                                       tr.seconds[name]))
        with timer.stage("match"):
            prior = (disparity_window(dense, left.shape[:2], p.match.prior_radius)
                     if dense is not None and p.match.prior_radius > 0 else None)
            matches = match(pl, pr, rect.focal, rect.baseline, p.match, prior)
        with timer.stage("reconstruct"):
            rec = reconstruct(rect.P1, rect.P2, pl, pr, matches, p.match.z_range, p.recon)
            if prior is not None and dense is not None and p.recon.from_dense:
                full = dense.full_disparity(left.shape[:2])
                with np.errstate(invalid="ignore", over="ignore"):  # ±inf where SGBM found none
                    spread = prior[1] - prior[0]
                drop = yield_to_dense(rec, pl, full, spread, p.recon)
                near = near_side_at_jumps(pl, left, right, rec, full, prior, p) \
                    if p.recon.near_side else None
                if near is not None:
                    drop |= near_side_disagrees(pl, rec, matches, near, p)
                rec = subset(rec, ~drop)
                rest = np.setdiff1d(np.arange(len(pl)), rec.source[:, 0])
                extra = from_dense(rect.P1, pl, rest, full, spread, rect.focal,
                                   rect.baseline, p.match.z_range, p.recon)
                rec = concatenate([rec, extra])
                if near is not None:
                    rec = concatenate([rec, _near_side(rect, pl, rec, full, near, p)])
        with timer.stage("contours"):
            il = rec.source[:, 0]
            contours, links = link_contours(
                pl.uv[il], pl.theta[il], pl.phase[il], pl.color_left[il], pl.color_right[il],
                rec.position, rec.direction, rect.focal, p.extract.spacing, p.group,
                rec.direction_cov)
        with timer.stage("refine"):
            direction = refine_directions(rect.P1, rec.position, rec.direction, pl.uv[il],
                                          pl.theta[il], contours, p.group.refine_window)
        with timer.stage("output"):
            X, D = rect.to_world(rec.position, direction)
            assert D is not None  # directions given, directions returned
            R = rect.T_world_rect[:3, :3]
            cov = R @ rec.position_cov @ R.T
            pixel = pl.uv[il] if rect.is_identity else rect.left_pixels(X)
            prims = PrimitiveSet(
                position=X, direction=D, phase=rec.phase, color_left=rec.color_left,
                color_middle=rec.color_middle, color_right=rec.color_right,
                contours=tuple(contours), camera_position=rect.T_world_left[:3, 3].copy(),
                pixel=pixel, direction_sigma=largest_sigma(rec.direction_cov),
                position_sigma=largest_sigma(cov),
                surface=None if dense is None else dense.surface())
        return StereoResult(prims, pl, pr, matches, rec, cov, links, rect, dict(timer.seconds),
                            dense)

    def perceive_debug(self, capture: Capture, timer: StageTimer | None = None
                       ) -> tuple[PrimitiveSet, dict[str, NDArray[np.uint8]]]:
        """:meth:`perceive` plus its debug images (``primitives``, ``contours``, ``matches``;
        BGR uint8, see :mod:`~ega.vision_backends.stereo.debug`); the drawing is timed as the
        stage ``debug``."""
        from ega.vision_backends.stereo.debug import stereo_views

        timer = timer or StageTimer()
        result = self.run(capture, timer)
        with timer.stage("debug"):
            views = stereo_views(result, capture)
        return result.primitives, views

    def perceive_images(self, left: NDArray, right: NDArray,
                        calibration: StereoCalibration) -> PrimitiveSet:
        """3D primitives of an RGB uint8 pair with its calibration."""
        return self.perceive(Capture(left=left, right=right, calibration=calibration))
