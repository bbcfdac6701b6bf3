"""Contours: linking primitives by good continuation in the left image, checked in 3D (notes §9).

For primitives i, j at distance d with unit chord e (i → j) and tangents aligned so that
t_i · t_j ≥ 0 (switching j when needed: ω_j → −ω_j and its sides swapped), let a_i, a_j be the
signed angles from t_i, t_j to e, folded to (−π/2, π/2]. Then

- proximity g_p = exp(−(d / (1.5 s))²), d ≤ 2.5 s;
- collinearity g_col = exp(−((|a_i| + |a_j|)/σ_α)²);
- co-circularity g_cc = exp(−((a_i + a_j)/σ_α)²) (a circle through both points tangent to both
  has a_j = −a_i); both angles are first shrunk towards 0 by atan(tol/d) for position noise;
- geometry G = g_p · max(g_col, g_cc); modalities M = (s_ω + s_c)/2;
- affinity A = G·M, linked when A ≥ τ_g and the link is the best of both primitives on the
  side (along ±t) where it lies, and the 3D positions and orientations agree (the angle limit
  widened to 3σ of the first-order orientation uncertainty where that is larger).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from ega.vision_backends.stereo.match import colour_distance, wrap
from ega.vision_backends.stereo.params import GroupParams

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]


def _fold(angle: F64) -> F64:
    """Axial angles folded to (−π/2, π/2]."""
    return np.pi / 2 - np.mod(np.pi / 2 - angle, np.pi)


def link_affinity(uv: F64, theta: F64, phase: F64, c_left: F64, c_right: F64, pairs: I64,
                  spacing: float, params: GroupParams) -> F64:
    """(P,) affinities A = G·M of the index pairs (P, 2) of 2D primitives."""
    i, j = pairs[:, 0], pairs[:, 1]
    chord = uv[j] - uv[i]
    dist = np.linalg.norm(chord, axis=1)
    e_ang = np.arctan2(chord[:, 1], chord[:, 0])
    flip = np.cos(theta[i] - theta[j]) < 0
    th_j = np.where(flip, theta[j] + np.pi, theta[j])
    slack = np.arctan2(params.position_tolerance, dist)
    a_i = _fold(e_ang - theta[i])
    a_j = _fold(e_ang - th_j)
    a_i = np.sign(a_i) * np.maximum(np.abs(a_i) - slack, 0.0)
    a_j = np.sign(a_j) * np.maximum(np.abs(a_j) - slack, 0.0)
    sigma = params.sigma_alpha
    g_col = np.exp(-((np.abs(a_i) + np.abs(a_j)) / sigma) ** 2)
    g_cc = np.exp(-((a_i + a_j) / sigma) ** 2)
    g_p = np.exp(-(dist / (params.proximity_factor * spacing)) ** 2)
    ph_j = np.where(flip, -phase[j], phase[j])
    cl_j = np.where(flip[:, None], c_right[j], c_left[j])
    cr_j = np.where(flip[:, None], c_left[j], c_right[j])
    s_phase = 1.0 - np.abs(wrap(phase[i] - ph_j)) / np.pi
    s_colour = 1.0 - 0.5 * (colour_distance(c_left[i], cl_j) + colour_distance(c_right[i], cr_j))
    return g_p * np.maximum(g_col, g_cc) * 0.5 * (s_phase + s_colour)


def _mutual_best(pairs: I64, affinity: F64, side_i: NDArray, side_j: NDArray, n: int) -> I64:
    """Links that are the best of both ends on their respective sides."""
    node = np.concatenate([2 * pairs[:, 0] + side_i, 2 * pairs[:, 1] + side_j])
    link = np.concatenate([np.arange(len(pairs))] * 2)
    score = np.concatenate([affinity, affinity])
    best = np.full(2 * n, -1, dtype=np.int64)
    order = np.lexsort((-score, node))
    first = np.ones(len(order), dtype=bool)
    first[1:] = node[order][1:] != node[order][:-1]
    best[node[order][first]] = link[order][first]
    k = np.arange(len(pairs))
    ok = (best[2 * pairs[:, 0] + side_i] == k) & (best[2 * pairs[:, 1] + side_j] == k)
    return pairs[ok]


def _chains(links: I64, n: int) -> list[list[int]]:
    """Walk the graph of degree ≤ 2 into ordered chains (open chains first, then cycles)."""
    neighbours: list[list[int]] = [[] for _ in range(n)]
    for a, b in links.tolist():
        neighbours[a].append(b)
        neighbours[b].append(a)
    seen = np.zeros(n, dtype=bool)
    chains = []
    starts = [k for k in range(n) if len(neighbours[k]) == 1]
    starts += [k for k in range(n) if len(neighbours[k]) == 2]
    for s in starts:
        if seen[s]:
            continue
        chain, prev, cur = [s], -1, s
        seen[s] = True
        while True:
            nxt = [m for m in neighbours[cur] if m != prev and not seen[m]]
            if not nxt:
                break
            prev, cur = cur, nxt[0]
            seen[cur] = True
            chain.append(cur)
        chains.append(chain)
    return chains


def _split_turns(chain: list[int], theta: F64, max_turn: float) -> list[list[int]]:
    parts, current = [], [chain[0]]
    for a, b in zip(chain[:-1], chain[1:], strict=True):
        if abs(_fold(theta[b] - theta[a])) > max_turn:
            parts.append(current)
            current = []
        current.append(b)
    parts.append(current)
    return parts


def link_contours(uv: F64, theta: F64, phase: F64, c_left: F64, c_right: F64,
                  position: F64, direction: F64, focal: float, spacing: float,
                  params: GroupParams | None = None, direction_cov: F64 | None = None
                  ) -> tuple[list[I64], I64]:
    """Contours (ordered index arrays, ≥ ``min_length``) and the accepted links (L, 2).

    ``uv``, ``theta``, ``phase``, ``c_left``, ``c_right`` describe the left-image primitives of
    the N reconstructed primitives, ``position`` (N, 3) [m] and ``direction`` (N, 3) their 3D
    values in the camera frame (z = depth), ``focal`` [px] and ``spacing`` s [px];
    ``direction_cov`` (N, 3, 3), if given, widens the 3D angle check for uncertain primitives.
    """
    p = params or GroupParams()
    n = len(uv)
    if n < 2:
        return [], np.zeros((0, 2), dtype=np.int64)
    pairs = cKDTree(uv).query_pairs(p.max_distance_factor * spacing, output_type="ndarray")
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    affinity = link_affinity(uv, theta, phase, c_left, c_right, pairs, spacing, p)
    i, j = pairs[:, 0], pairs[:, 1]
    d2 = np.linalg.norm(uv[j] - uv[i], axis=1)
    depth = 0.5 * (position[i, 2] + position[j, 2])
    d3 = np.linalg.norm(position[j] - position[i], axis=1)
    angle3 = np.arccos(np.clip(np.abs(np.einsum("ij,ij->i", direction[i], direction[j])), 0, 1))
    max_angle = np.full(len(pairs), p.max_3d_angle)
    if direction_cov is not None:
        var = np.trace(direction_cov, axis1=1, axis2=2)
        max_angle = np.maximum(max_angle, p.angle_sigmas * np.sqrt(var[i] + var[j]))
    ok = ((affinity >= p.min_affinity) & (d3 <= p.max_3d_distance_factor * d2 * depth / focal)
          & (angle3 <= max_angle))
    pairs, affinity = pairs[ok], affinity[ok]
    chord = uv[pairs[:, 1]] - uv[pairs[:, 0]]
    t = np.column_stack([np.cos(theta), np.sin(theta)])
    side_i = (np.einsum("ij,ij->i", chord, t[pairs[:, 0]]) > 0).astype(np.int64)
    side_j = (np.einsum("ij,ij->i", -chord, t[pairs[:, 1]]) > 0).astype(np.int64)
    links = _mutual_best(pairs, affinity, side_i, side_j, n)
    contours = []
    for chain in _chains(links, n):
        for part in _split_turns(chain, theta, p.max_turn):
            if len(part) >= p.min_length:
                contours.append(np.asarray(part, dtype=np.int64))
    return contours, links
