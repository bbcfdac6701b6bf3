"""Stereo correspondence of 2D primitives along rectified epipolar lines (notes §7).

In a rectified pair a 3D line's image direction has the same v component in both views (the
cameras share their y and z axes), so with θ ∈ [0, π) in both images the two primitives already
point the same way: no switching is needed and Δθ = θ_R − θ_L is compared without folding.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ega.vision_backends.stereo.extract import Primitives2D
from ega.vision_backends.stereo.idim import nearest_pixel
from ega.vision_backends.stereo.params import MatchParams

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]
SQRT3 = np.sqrt(3.0)


@dataclass(frozen=True, eq=False)
class Matches:
    """Accepted correspondences.

    Attributes:
        left, right: (M,) indices into the left and right primitives.
        similarity: (M,) multi-modal similarity S ∈ [0, 1].
        disparity: (M,) u_L − u_R at row v_L along the right primitive's line [px].
        candidates: number of putative pairs examined.
    """

    left: I64
    right: I64
    similarity: F64
    disparity: F64
    candidates: int

    def __len__(self) -> int:
        return len(self.left)


def wrap(angle: NDArray) -> NDArray:
    """Angles wrapped to (−π, π]."""
    return np.pi - np.mod(np.pi - np.asarray(angle), 2.0 * np.pi)


def colour_distance(a: NDArray, b: NDArray) -> NDArray:
    """d_c = ‖a − b‖ / √3 ∈ [0, 1] for RGB rows in [0, 1]."""
    return np.linalg.norm(np.asarray(a) - np.asarray(b), axis=-1) / SQRT3


def similarity(pl: Primitives2D, pr: Primitives2D, il: I64, ir: I64,
               params: MatchParams) -> F64:
    """S = w_θ s_θ + w_ω s_ω + w_c s_c of the pairs (il[k], ir[k]) (notes §7 step 4)."""
    w_t, w_p, w_c = params.weights
    d_theta = pr.theta[ir] - pl.theta[il]
    s_theta = np.exp(-d_theta ** 2 / (2.0 * params.sigma_theta ** 2))
    s_phase = 1.0 - np.abs(wrap(pl.phase[il] - pr.phase[ir])) / np.pi
    d_l = colour_distance(pl.color_left[il], pr.color_left[ir])
    d_r = colour_distance(pl.color_right[il], pr.color_right[ir])
    d_m = colour_distance(pl.color_middle[il], pr.color_middle[ir])
    line_like = ((np.abs(np.cos(pl.phase)) > np.sqrt(0.5))[il]
                 & (np.abs(np.cos(pr.phase)) > np.sqrt(0.5))[ir])
    s_colour = 1.0 - np.where(line_like, (d_l + d_r + d_m) / 3.0, 0.5 * (d_l + d_r))
    return (w_t * s_theta + w_p * s_phase + w_c * s_colour) / (w_t + w_p + w_c)


def _pairs_in_rows(v_left: F64, v_right: F64, window: float) -> tuple[I64, I64]:
    """All (left, right) index pairs with |v_R − v_L| ≤ window, vectorised via sorting."""
    order = np.argsort(v_right, kind="stable")
    vs = v_right[order]
    lo = np.searchsorted(vs, v_left - window, side="left")
    hi = np.searchsorted(vs, v_left + window, side="right")
    counts = hi - lo
    il = np.repeat(np.arange(len(v_left)), counts)
    offsets = np.cumsum(counts) - counts
    within = np.arange(counts.sum()) - np.repeat(offsets, counts)
    ir = order[np.repeat(lo, counts) + within]
    return il.astype(np.int64), ir.astype(np.int64)


def _best_per(group: I64, score: F64, n: int) -> I64:
    """For each group id in 0..n−1 the index of its highest score, −1 if it has none."""
    best = np.full(n, -1, dtype=np.int64)
    if len(group) == 0:
        return best
    order = np.lexsort((-score, group))
    g = group[order]
    first = np.ones(len(g), dtype=bool)
    first[1:] = g[1:] != g[:-1]
    best[g[first]] = order[first]
    return best


def match(pl: Primitives2D, pr: Primitives2D, focal: float, baseline: float,
          params: MatchParams | None = None,
          prior: tuple[NDArray, NDArray] | None = None) -> Matches:
    """Match left to right primitives: epipolar candidates, multi-modal similarity, winner-take-
    all with a uniqueness ratio, and a left–right consistency check.

    ``focal`` [px] and ``baseline`` [m] of the rectified pair set the disparity range from
    ``params.z_range``. ``prior``: (H, W) lowest and highest disparity a dense matcher found
    near each left pixel (:func:`~ega.vision_backends.stereo.dense.disparity_window`; ±inf
    where it found none); a candidate outside that range by more than
    ``params.prior_tolerance`` is dropped where there is one, so repeated texture along the
    row cannot win (the full range is searched elsewhere).
    """
    p = params or MatchParams()
    empty = Matches(*(np.zeros(0, np.int64),) * 2, np.zeros(0), np.zeros(0), 0)
    if len(pl) == 0 or len(pr) == 0:
        return empty
    il, ir = _pairs_in_rows(pl.uv[:, 1], pr.uv[:, 1], p.row_window)
    # per primitive, then per pair: far fewer primitives than pairs
    steep_l = np.abs(np.sin(pl.theta)) >= np.sin(p.min_epipolar_angle)
    sin_r_all = np.sin(pr.theta)
    ok = steep_l[il] & (np.abs(sin_r_all) > 1e-3)[ir]
    il, ir = il[ok], ir[ok]
    dv = pl.uv[il, 1] - pr.uv[ir, 1]
    du = dv * np.cos(pr.theta)[ir] / sin_r_all[ir]  # along the right line to row v_L
    disparity = pl.uv[il, 0] - (pr.uv[ir, 0] + du)
    z_near, z_far = p.z_range or (0.0, math.inf)  # None: any positive disparity
    with np.errstate(divide="ignore"):
        d_min, d_max = focal * baseline / z_far, focal * baseline / np.float64(z_near)
    ok = (disparity >= d_min) & (disparity <= d_max) & (np.hypot(du, dv) <= p.row_window)
    il, ir, disparity = il[ok], ir[ok], disparity[ok]
    if prior is not None and len(il):
        lo_map, hi_map = prior
        u, v = nearest_pixel(pl.uv[il], lo_map.shape)
        lo, hi = lo_map[v, u], hi_map[v, u]
        ok = ~np.isfinite(lo) | ((disparity >= lo - p.prior_tolerance)
                                 & (disparity <= hi + p.prior_tolerance))
        il, ir, disparity = il[ok], ir[ok], disparity[ok]
    n_candidates = len(il)
    s = similarity(pl, pr, il, ir, p)
    ok = s >= p.min_similarity
    il, ir, disparity, s = il[ok], ir[ok], disparity[ok], s[ok]
    if len(il) == 0:
        return Matches(*(np.zeros(0, np.int64),) * 2, np.zeros(0), np.zeros(0), n_candidates)
    best_l = _best_per(il, s, len(pl))
    # Uniqueness: the best rival at a clearly different disparity.
    d_best = np.where(best_l[il] >= 0, disparity[best_l[il]], np.nan)
    rival = np.abs(disparity - d_best) > p.uniqueness_gap
    second = np.zeros(len(pl))
    np.maximum.at(second, il[rival], s[rival])
    # Left–right consistency: the right primitive's own best left match agrees in disparity.
    best_r = _best_per(ir, s, len(pr))
    chosen = best_l[best_l >= 0]
    left_ids = il[chosen]
    unique = second[left_ids] <= p.uniqueness_ratio * s[chosen]
    lr = np.abs(disparity[best_r[ir[chosen]]] - disparity[chosen]) <= p.lr_tolerance
    keep = chosen[unique & lr]
    return Matches(il[keep], ir[keep], s[keep], disparity[keep], n_candidates)
