"""Edge curves sampled at a fixed spacing, each sample with its tangent and adjacent faces.

A *curve* is one edge (a box edge, a cylinder rim, a chain of mesh edges, a silhouette line) as
an ordered run of samples, open or closed. For sharp edges every sample also carries the normals
of the two faces that meet there and, per face, a unit *probe* direction lying in that face,
perpendicular to the edge and pointing into the face (used to test whether the face is covered
by another piece of the same body). Silhouettes have NaN faces.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

SHARP, SILHOUETTE = 0, 1
"""Kinds of curves."""


@dataclass(frozen=True, eq=False)
class EdgeSamples:
    """N samples of K curves; the samples of curve k are contiguous and in order.

    Attributes:
        position: (N, 3) world positions [m].
        tangent: (N, 3) unit tangents along the curve order.
        normal_a, normal_b: (N, 3) unit normals of the two faces meeting at the edge (NaN for
            silhouettes).
        probe_a, probe_b: (N, 3) unit in-face directions away from the edge (NaN likewise).
        geom: (N,) MuJoCo geom id of each sample.
        curve: (N,) curve index of each sample.
        closed: (K,) True for closed curves (the last sample continues to the first).
        kind: (K,) SHARP or SILHOUETTE.
    """

    position: FloatArray
    tangent: FloatArray
    normal_a: FloatArray
    normal_b: FloatArray
    probe_a: FloatArray
    probe_b: FloatArray
    geom: NDArray[np.int64]
    curve: NDArray[np.int64]
    closed: NDArray[np.bool_]
    kind: NDArray[np.int64]

    def __len__(self) -> int:
        return len(self.position)


@dataclass
class CurveCollector:
    """Accumulates curves geom by geom, then concatenates them into :class:`EdgeSamples`."""

    _parts: list[tuple[FloatArray, ...]] = field(default_factory=list)
    _counts: list[NDArray[np.int64]] = field(default_factory=list)
    _geoms: list[int] = field(default_factory=list)
    _closed: list[bool] = field(default_factory=list)
    _kind: list[int] = field(default_factory=list)

    def add(self, geom: int, position: FloatArray, tangent: FloatArray, closed: bool,
            normals: tuple[FloatArray, FloatArray] | None = None,
            probes: tuple[FloatArray, FloatArray] | None = None) -> None:
        """Add one curve of M samples: position (M, 3), tangent (M, 3) or (3,); normals and
        probes (M, 3) or (3,) each; no faces → a silhouette."""
        position = np.asarray(position, dtype=float).reshape(-1, 3)
        if len(position):
            self.add_batch(geom, position[None], np.broadcast_to(tangent, position.shape)[None],
                           closed, _lift(normals, position.shape), _lift(probes, position.shape))

    def add_batch(self, geom: int, position: FloatArray, tangent: FloatArray, closed: bool,
                  normals: tuple[FloatArray, FloatArray] | None = None,
                  probes: tuple[FloatArray, FloatArray] | None = None) -> None:
        """Add E curves of M samples each: position and tangent (E, M, 3); normals and probes
        (E, M, 3) or (E, 1, 3)."""
        e, m = position.shape[:2]
        if e * m == 0:
            return
        shape = (e, m, 3)
        nan = np.full(shape, np.nan)
        na, nb = normals if normals is not None else (nan, nan)
        pa, pb = probes if probes is not None else (nan, nan)
        arrays = (position.reshape(-1, 3), _unit(np.broadcast_to(tangent, shape)),
                  *(np.broadcast_to(a, shape).reshape(-1, 3) for a in (na, nb, pa, pb)))
        self._parts.append(arrays)
        self._counts.append(np.full(e, m, dtype=np.int64))
        self._geoms += [geom] * e
        self._closed += [closed] * e
        self._kind += [SILHOUETTE if normals is None else SHARP] * e

    def build(self) -> EdgeSamples:
        """All curves added so far."""
        if not self._parts:
            empty3 = np.zeros((0, 3))
            none = np.zeros(0, dtype=np.int64)
            return EdgeSamples(empty3, empty3, empty3, empty3, empty3, empty3, none, none,
                               np.zeros(0, dtype=bool), none)
        pos, tan, na, nb, pa, pb = (np.concatenate([p[i] for p in self._parts])
                                    for i in range(6))
        counts = np.concatenate(self._counts)
        return EdgeSamples(
            position=pos, tangent=tan, normal_a=na, normal_b=nb, probe_a=pa, probe_b=pb,
            geom=np.repeat(np.asarray(self._geoms, dtype=np.int64), counts),
            curve=np.repeat(np.arange(len(counts), dtype=np.int64), counts),
            closed=np.asarray(self._closed, dtype=bool),
            kind=np.asarray(self._kind, dtype=np.int64),
        )


def _lift(pair: tuple[FloatArray, FloatArray] | None, shape: tuple[int, ...]
          ) -> tuple[FloatArray, FloatArray] | None:
    if pair is None:
        return None
    return (np.broadcast_to(pair[0], shape)[None], np.broadcast_to(pair[1], shape)[None])


def _unit(v: NDArray) -> FloatArray:
    v = np.asarray(v, dtype=np.float64).reshape(-1, 3)
    n = np.linalg.norm(v, axis=1, keepdims=True)
    out: FloatArray = np.divide(v, n, out=np.zeros_like(v), where=n > 0)
    return out


def segment_parameters(length: float, spacing: float) -> FloatArray:
    """Arc lengths of samples on an open edge of ``length`` [m]: n = round(length / spacing)
    cells (at least 1), one sample at the middle of each, so none sits on a corner."""
    n = max(1, int(round(length / spacing)))
    return (np.arange(n, dtype=np.float64) + 0.5) * (length / n)


def sample_segments(a: FloatArray, b: FloatArray, spacing: float
                    ) -> list[tuple[FloatArray, FloatArray, FloatArray]]:
    """Sample straight edges a[k]→b[k] (E, 3): per edge (points (M, 3), tangent (3,), s (M,))."""
    out = []
    for p, q in zip(np.asarray(a, float), np.asarray(b, float), strict=True):
        d = q - p
        length = float(np.linalg.norm(d))
        if length <= 1e-9:
            continue
        s = segment_parameters(length, spacing)
        t = d / length
        out.append((p + s[:, None] * t, t, s / length))
    return out


def sample_polyline(vertices: FloatArray, closed: bool, spacing: float
                    ) -> tuple[FloatArray, FloatArray, NDArray[np.int64]]:
    """Sample a polyline (V, 3) every ``spacing`` [m] of arc length.

    Returns points (M, 3), unit tangents (M, 3) (of the segment each sample lies on) and the
    segment index of each sample. Open polylines get samples at the cell middles (as
    :func:`segment_parameters`); closed ones start at vertex 0.
    """
    v = np.asarray(vertices, dtype=float)
    if closed:
        v = np.vstack([v, v[:1]])
    seg = np.diff(v, axis=0)
    lengths = np.linalg.norm(seg, axis=1)
    total = float(lengths.sum())
    if total <= 1e-9:
        return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0, dtype=np.int64)
    if closed:
        n = max(3, int(round(total / spacing)))
        s = np.arange(n) * (total / n)
    else:
        s = segment_parameters(total, spacing)
    cum = np.concatenate([[0.0], np.cumsum(lengths)])
    idx = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(seg) - 1)
    # skip zero-length segments (searchsorted already lands past them)
    frac = np.divide(s - cum[idx], lengths[idx], out=np.zeros_like(s), where=lengths[idx] > 0)
    points = v[idx] + frac[:, None] * seg[idx]
    return points, _unit(seg[idx]), idx


def sample_parametric(
    f: Callable[[FloatArray], FloatArray],
    df: Callable[[FloatArray], FloatArray],
    t0: float,
    t1: float,
    closed: bool,
    spacing: float,
    dense: int = 512,
) -> tuple[FloatArray, FloatArray]:
    """Sample a smooth curve f(t), t ∈ [t0, t1], at (nearly) uniform arc length ``spacing`` [m].

    ``f`` and ``df`` map (M,) parameters to (M, 3) points and derivatives. The arc length is
    measured on ``dense`` points and inverted by interpolation; points and tangents are then
    evaluated exactly. Returns points (M, 3) and unit tangents (M, 3).
    """
    t = np.linspace(t0, t1, dense + 1)
    pts = f(t)
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    total = float(cum[-1])
    if total <= 1e-9:
        return np.zeros((0, 3)), np.zeros((0, 3))
    if closed:
        n = max(3, int(round(total / spacing)))
        s = np.arange(n) * (total / n)
    else:
        s = segment_parameters(total, spacing)
    ts = np.interp(s, cum, t)
    return f(ts), _unit(df(ts))
