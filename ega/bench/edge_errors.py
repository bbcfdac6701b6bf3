"""Accuracy of 3D primitives against the simulator's true edges, by distance band.

Ground truth is the ``oracle`` backend on the same capture with noise off and a dense sampling
(``spacing`` 1 mm by default): its primitives lie on the visible sharp edges and silhouettes of
the scene's geometry as the left camera sees them (docs/oracle.md). For each primitive under
test the nearest true edge is the nearest oracle contour segment (the polyline through
consecutive samples of one contour; isolated samples count as points); the position error is
the 3D distance to it [m], the orientation error the axial angle between the primitive's
direction and that segment's [rad], and the range the distance of the nearest true point from
the left camera centre [m] (used for the distance bands, so that an outlier is binned where
the true edge is).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from ega.errors import EgaError
from ega.primitives import PrimitiveSet
from ega.specs import Capture, ConfigurableBackend

F64 = NDArray[np.float64]

GROUND_TRUTH_SPACING = 0.001
"""Sample spacing of the ground-truth edges [m]."""
DEFAULT_BANDS = (0.9, 1.1)
"""Band limits of the distance from the left camera [m]: < 0.9, 0.9–1.1, ≥ 1.1."""
WITHIN = 0.005
"""The position tolerance of :attr:`BandStats.within` [m]."""


def ground_truth_edges(capture: Capture, spacing: float = GROUND_TRUTH_SPACING) -> PrimitiveSet:
    """The oracle's exact (noise off) primitives of a simulator capture, sampled every
    ``spacing`` [m] along the true visible edges."""
    from ega.plugins.manager import get_plugin_manager

    oracle = get_plugin_manager().vision_backends.get("oracle").factory()
    if not isinstance(oracle, ConfigurableBackend):
        raise EgaError("the registered 'oracle' backend takes no options; the edge errors "
                       "need its exact edges (spacing, noise off)")
    return oracle.with_options({"spacing": repr(float(spacing)), "noise": "off"}
                               ).perceive(capture)


@dataclass(frozen=True, eq=False)
class EdgeErrors:
    """Per-primitive errors against the true edges (N = primitives under test).

    Attributes:
        distance: (N,) distance to the nearest true edge [m].
        angle: (N,) axial angle to that edge's direction ∈ [0, π/2] [rad].
        range: (N,) distance of the nearest true point from the left camera centre [m].
        nearest: (N, 3) the nearest true point [m].
    """

    distance: F64
    angle: F64
    range: F64
    nearest: F64

    def __len__(self) -> int:
        return len(self.distance)

    @staticmethod
    def concatenate(parts: Sequence[EdgeErrors]) -> EdgeErrors:
        """The errors of several scenes as one."""
        if not parts:
            return EdgeErrors(np.zeros(0), np.zeros(0), np.zeros(0), np.zeros((0, 3)))
        return EdgeErrors(*(np.concatenate([getattr(p, k) for p in parts])
                            for k in ("distance", "angle", "range", "nearest")))


def _segments(truth: PrimitiveSet) -> tuple[F64, F64]:
    """Start and end points (S, 3) of the ground truth's polylines; a sample outside every
    contour (or a one-sample contour) is a zero-length segment."""
    starts, ends = [], []
    in_contour = np.zeros(len(truth), dtype=bool)
    for c in truth.contours:
        c = np.asarray(c, dtype=np.int64)
        in_contour[c] = True
        if len(c) == 1:
            starts.append(truth.position[c])
            ends.append(truth.position[c])
        else:
            starts.append(truth.position[c[:-1]])
            ends.append(truth.position[c[1:]])
    lone = truth.position[~in_contour]
    starts.append(lone)
    ends.append(lone)
    return np.concatenate(starts), np.concatenate(ends)


def edge_errors(prims: PrimitiveSet, truth: PrimitiveSet, camera_position: NDArray,
                candidates: int = 8) -> EdgeErrors:
    """Errors of ``prims`` against the true edges ``truth`` (both world frame).

    The nearest segment is searched among the ``candidates`` segments whose midpoints are
    nearest (exact when segments are short against the distances, as with 1 mm samples).
    ``camera_position`` (3,) is the left camera centre [m].
    """
    n = len(prims)
    if n == 0 or len(truth) == 0:
        nan = np.full(n, np.nan)
        return EdgeErrors(nan, nan.copy(), nan.copy(), np.full((n, 3), np.nan))
    a, b = _segments(truth)
    k = min(candidates, len(a))
    _, idx = cKDTree(0.5 * (a + b)).query(prims.position, k=k)
    idx = np.asarray(idx).reshape(n, k)
    A, B = a[idx], b[idx]  # (N, k, 3)
    ab = B - A
    length2 = np.einsum("nkj,nkj->nk", ab, ab)
    X = prims.position[:, None, :]
    t = np.einsum("nkj,nkj->nk", X - A, ab) / np.where(length2 > 0, length2, 1.0)
    t = np.clip(np.where(length2 > 0, t, 0.0), 0.0, 1.0)
    foot = A + t[..., None] * ab
    dist = np.linalg.norm(X - foot, axis=2)
    best = np.argmin(dist, axis=1)
    rows = np.arange(n)
    nearest = foot[rows, best]
    seg = idx[rows, best]
    # Direction of the true edge at the foot: the segment's own, or, for a zero-length one, the
    # oracle direction of the sample it was built from.
    seg_dir = b[seg] - a[seg]
    norm = np.linalg.norm(seg_dir, axis=1)
    if np.any(norm == 0):
        sample_of = cKDTree(truth.position).query(a[seg[norm == 0]])[1]
        seg_dir[norm == 0] = truth.direction[sample_of]
        norm[norm == 0] = np.linalg.norm(seg_dir[norm == 0], axis=1)
    seg_dir /= np.maximum(norm, 1e-15)[:, None]
    d = prims.direction / np.maximum(np.linalg.norm(prims.direction, axis=1), 1e-15)[:, None]
    angle = np.arccos(np.clip(np.abs(np.einsum("ij,ij->i", d, seg_dir)), 0.0, 1.0))
    rng = np.linalg.norm(nearest - np.asarray(camera_position, float), axis=1)
    return EdgeErrors(dist[rows, best], angle, rng, nearest)


@dataclass(frozen=True)
class BandStats:
    """Summary of the errors in one distance band.

    Attributes:
        label: e.g. ``"< 0.9 m"``.
        low, high: band limits of the range [m] (−inf / inf open).
        count: primitives in the band.
        median_position: median distance to the true edge [m] (NaN when empty).
        p90_position: its 90th percentile [m].
        median_angle: median orientation error [rad].
        within: fraction of the band's primitives within :data:`WITHIN` of a true edge.
    """

    label: str
    low: float
    high: float
    count: int
    median_position: float
    p90_position: float
    median_angle: float
    within: float

    def as_dict(self) -> dict[str, float | int | str]:
        """JSON-friendly, lengths in mm and angles in degrees."""
        return {"band": self.label, "count": self.count,
                "median_position_mm": self.median_position * 1e3,
                "p90_position_mm": self.p90_position * 1e3,
                "median_angle_deg": float(np.degrees(self.median_angle)),
                "within_5mm": self.within}


def _label(low: float, high: float) -> str:
    if np.isinf(low):
        return f"< {high:g} m"
    if np.isinf(high):
        return f"≥ {low:g} m"
    return f"{low:g}–{high:g} m"


def summarise(errors: EdgeErrors, low: float = -np.inf, high: float = np.inf,
              within: float = WITHIN) -> BandStats:
    """:class:`BandStats` of the primitives whose range lies in [low, high) [m]."""
    m = (errors.range >= low) & (errors.range < high)
    n = int(m.sum())
    if n == 0:
        return BandStats(_label(low, high), low, high, 0, np.nan, np.nan, np.nan, np.nan)
    d = errors.distance[m]
    return BandStats(_label(low, high), low, high, n, float(np.median(d)),
                     float(np.percentile(d, 90)), float(np.median(errors.angle[m])),
                     float(np.mean(d <= within)))


@dataclass(frozen=True)
class BandTable:
    """Errors by distance band, plus the whole set."""

    bands: tuple[BandStats, ...]
    total: BandStats


def by_band(errors: EdgeErrors, limits: Sequence[float] = DEFAULT_BANDS,
            within: float = WITHIN) -> BandTable:
    """:class:`BandStats` per band between consecutive ``limits`` [m] and for all."""
    edges = [-np.inf, *sorted(limits), np.inf]
    bands = tuple(summarise(errors, lo, hi, within) for lo, hi in zip(edges[:-1], edges[1:],
                                                                       strict=True))
    return BandTable(bands, replace(summarise(errors, within=within), label="all"))


def with_rig_distance(scene: Any, factor: float) -> Any:
    """``scene`` (an :class:`ega.sim.Scene`) with its rig moved along the line to its
    ``look_at`` point, ``factor`` times as far (> 1: farther; the same view direction, so the
    objects appear smaller and their distances to the camera scale by about ``factor``)."""
    rig = scene.rig
    target = np.asarray(rig.look_at, float)
    position = target + factor * (np.asarray(rig.position, float) - target)
    return replace(scene, rig=replace(rig, position=tuple(float(x) for x in position)),
                   name=f"{scene.name} (rig x{factor:g})")


def capture_errors(capture: Capture, prims: PrimitiveSet,
                   spacing: float = GROUND_TRUTH_SPACING) -> EdgeErrors:
    """:func:`edge_errors` of ``prims`` against the true edges of a simulator ``capture``."""
    truth = ground_truth_edges(capture, spacing)
    return edge_errors(prims, truth, capture.calibration.left.position)
