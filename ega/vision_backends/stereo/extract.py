"""Sparse multi-modal 2D primitives on edges (notes §4, §5).

Orientation and sides (one convention for the whole backend): the tangent θ ∈ [0, π) gives the
image direction d = (cos θ, sin θ) in (u, v), v down, so d always points down the image (or
right, for θ = 0). The *left* side of d on screen is n_left = (sin θ, −cos θ) — for θ = 0
(d to the right) that is up. ``color_left`` is sampled on +n_left, ``color_right`` on −n_left,
and the phase is measured along n_left: ω = +π/2 means dark → bright along n_left, i.e. the left
side is the brighter one. Flipping d (θ + π) negates ω and swaps the sides.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from ega.vision_backends.stereo.idim import IntrinsicDim, sample
from ega.vision_backends.stereo.monogenic import Monogenic
from ega.vision_backends.stereo.params import ExtractParams

F64 = NDArray[np.float64]
_UNIT_LEVELS = np.arange(256, dtype=np.float32) / 255.0
"""The uint8 levels scaled to [0, 1] in float32 (a table: cv2.LUT is faster than dividing)."""


@dataclass(frozen=True, eq=False)
class Primitives2D:
    """N sparse 2D primitives of one image.

    Attributes:
        uv: (N, 2) sub-pixel position (u, v) [px].
        theta: (N,) tangent orientation θ ∈ [0, π) [rad] (see the module docstring).
        phase: (N,) local phase ω ∈ (−π, π] relative to n_left [rad].
        amplitude: (N,) monogenic amplitude A (luminance units).
        idim: (N, 3) barycentric iD confidences (c0, c1, c2).
        color_left, color_middle, color_right: (N, 3) mean RGB in [0, 1].
        color_confidence: (N, 3) confidences of the left, middle and right colours in [0, 1].
        confidence: (N,) c_i1D · min(1, A / A_ref).
    """

    uv: F64
    theta: F64
    phase: F64
    amplitude: F64
    idim: F64
    color_left: F64
    color_middle: F64
    color_right: F64
    color_confidence: F64
    confidence: F64

    def __len__(self) -> int:
        return len(self.uv)

    @property
    def tangent(self) -> F64:
        """(N, 2) unit image direction d = (cos θ, sin θ)."""
        return np.column_stack([np.cos(self.theta), np.sin(self.theta)])

    @property
    def left_normal(self) -> F64:
        """(N, 2) unit n_left = (sin θ, −cos θ), the side of ``color_left``."""
        return np.column_stack([np.sin(self.theta), -np.cos(self.theta)])


def winner_take_all(uv: NDArray[np.int64], score: NDArray, radius: float,
                    shape: tuple[int, int]) -> NDArray[np.int64]:
    """Indices of the greedily accepted points, best ``score`` first, no two closer than
    ``radius`` [px] (a Poisson-disc selection on distinct integer pixels ``uv`` (N, 2) of an
    image of ``shape``).

    The sequential greedy choice, computed in rounds (Blelloch et al. 2012): every open point
    that outranks all its open neighbours is accepted and its neighbours are suppressed, until
    no point is open; this accepts exactly the points the one-by-one greedy pass would.
    """
    n = len(uv)
    order = np.argsort(-np.asarray(score), kind="stable")
    r = int(np.ceil(radius))
    width = shape[1] + 2 * r
    flat = (uv[order, 1] + r) * width + (uv[order, 0] + r)
    grid = np.full((shape[0] + 2 * r) * width, -1, dtype=np.int64)  # rank of the point there
    grid[flat] = np.arange(n)
    if not np.array_equal(grid[flat], np.arange(n)):
        raise ValueError("winner_take_all: the pixels must be distinct")
    # every pair of points closer than radius, as (better rank, worse rank)
    better, worse = [np.zeros(0, np.int64)], [np.zeros(0, np.int64)]
    for dv in range(r + 1):
        for du in range(-r, r + 1):
            if (dv == 0 and du <= 0) or du * du + dv * dv >= radius * radius:
                continue
            other = grid[flat + dv * width + du]
            mine = np.flatnonzero(other >= 0)
            other = other[mine]
            better.append(np.minimum(mine, other))
            worse.append(np.maximum(mine, other))
    win, lose = np.concatenate(better), np.concatenate(worse)
    state = np.zeros(n, dtype=np.int8)  # by rank: 0 open, 1 accepted, 2 suppressed
    while True:
        outranked = np.zeros(n, dtype=bool)
        outranked[lose[(state[win] == 0) & (state[lose] == 0)]] = True
        new = (state == 0) & ~outranked
        if not new.any():
            break
        state[new] = 1
        state[lose[new[win] & (state[lose] == 0)]] = 2
    return order[state == 1]


def _colours(rgb: NDArray[np.float32], uv: F64, tangent: F64, normal: F64,
             offsets_n: NDArray, offsets_t: NDArray) -> tuple[F64, F64]:
    """Mean colour (N, 3) and confidence (N,) over the grid uv + n·k + t·j."""
    k = offsets_n[:, None, None]
    j = offsets_t[None, :, None]
    u = uv[:, 0] + normal[:, 0] * k + tangent[:, 0] * j
    v = uv[:, 1] + normal[:, 1] * k + tangent[:, 1] * j
    count = offsets_n.size * offsets_t.size
    # (count, N, 3): the statistics reduce over the outer axis, which numpy does fast
    samples = sample(rgb, u, v).reshape(count, len(uv), 3).astype(np.float64)
    mean = samples.mean(axis=0)
    variance = samples.var(axis=0).mean(axis=1)
    confidence = np.clip(1.0 - variance / (1.0 / 12.0), 0.0, 1.0)  # 1/12: variance of U(0, 1)
    return mean, confidence


def extract_primitives(rgb: NDArray, mono: Monogenic, idim: IntrinsicDim,
                       params: ExtractParams | None = None) -> Primitives2D:
    """The sparse 2D primitives of an RGB uint8 image (H, W, 3) with its filter responses."""
    p = params or ExtractParams()
    h, w = idim.candidates.shape
    mask = idim.candidates.copy()
    b = int(p.border)
    mask[:b, :], mask[h - b:, :], mask[:, :b], mask[:, w - b:] = False, False, False, False
    vs, us = np.divmod(np.flatnonzero(mask), w)  # np.nonzero's order, faster
    pix = np.column_stack([us, vs]).astype(np.int64)
    score = idim.c1[vs, us] * mono.amplitude[vs, us]
    keep = winner_take_all(pix, score, p.wta_radius_factor * p.spacing, (h, w))
    pix = pix[keep]
    # Sub-pixel position: parabola through A at −1, 0, +1 px along the smoothed normal.
    t_re, t_im = idim.tensor_real, idim.tensor_imag
    th_n = 0.5 * np.arctan2(t_im[pix[:, 1], pix[:, 0]], t_re[pix[:, 1], pix[:, 0]])  # np.angle
    n = np.column_stack([np.cos(th_n), np.sin(th_n)])
    base = pix.astype(np.float64)
    a_m = sample(mono.amplitude, base[:, 0] - n[:, 0], base[:, 1] - n[:, 1]).astype(np.float64)
    a_0 = mono.amplitude[pix[:, 1], pix[:, 0]].astype(np.float64)
    a_p = sample(mono.amplitude, base[:, 0] + n[:, 0], base[:, 1] + n[:, 1]).astype(np.float64)
    curvature = a_m - 2.0 * a_0 + a_p
    delta = np.where(curvature < 0, 0.5 * (a_m - a_p) / np.where(curvature < 0, curvature, -1.0),
                     0.0)
    delta = np.clip(delta, -p.max_subpixel_shift, p.max_subpixel_shift)
    uv = base + delta[:, None] * n
    # Orientation from the windowed tensor, phase and amplitude at the sub-pixel point.
    s_re = sample(t_re, uv[:, 0], uv[:, 1]).astype(np.float64)
    s_im = sample(t_im, uv[:, 0], uv[:, 1]).astype(np.float64)
    theta = np.mod(0.5 * np.arctan2(s_im, s_re) + 0.5 * np.pi, np.pi)
    theta[theta >= np.pi] = 0.0
    tangent = np.column_stack([np.cos(theta), np.sin(theta)])
    left = np.column_stack([np.sin(theta), -np.cos(theta)])
    even = sample(mono.even, uv[:, 0], uv[:, 1]).astype(np.float64)
    h1 = sample(mono.h1, uv[:, 0], uv[:, 1]).astype(np.float64)
    h2 = sample(mono.h2, uv[:, 0], uv[:, 1]).astype(np.float64)
    phase = np.arctan2(h1 * left[:, 0] + h2 * left[:, 1], even)
    amplitude = np.sqrt(even ** 2 + h1 ** 2 + h2 ** 2)
    c = np.column_stack([sample(x, uv[:, 0], uv[:, 1]) for x in (idim.c0, idim.c1, idim.c2)])
    confidence = c[:, 1] * np.minimum(1.0, amplitude / idim.reference)
    # Colours: left, middle and right areas of the patch.
    img = np.asarray(rgb)
    img = np.repeat(img[..., None], 3, axis=2) if img.ndim == 2 else img[..., :3]
    rgbf: NDArray[np.float32] = (
        np.asarray(cv2.LUT(np.ascontiguousarray(img), _UNIT_LEVELS), dtype=np.float32)
        if img.dtype == np.uint8 else np.ascontiguousarray(img, dtype=np.float32) / 255.0)
    outer = p.color_outer if p.color_outer is not None else 0.5 * p.spacing + 1.0
    side = np.linspace(p.color_inner, outer, p.color_samples)
    along = np.linspace(-0.5 * p.spacing, 0.5 * p.spacing, p.color_samples)
    mid = np.linspace(-p.middle_halfwidth, p.middle_halfwidth, p.color_samples)
    c_l, q_l = _colours(rgbf, uv, tangent, left, side, along)
    c_r, q_r = _colours(rgbf, uv, tangent, left, -side, along)
    c_m, q_m = _colours(rgbf, uv, tangent, left, mid, along)
    return Primitives2D(uv, theta, phase, amplitude, c.astype(np.float64), c_l, c_m, c_r,
                        np.column_stack([q_l, q_m, q_r]), confidence.astype(np.float64))
