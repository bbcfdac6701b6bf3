"""From visible edge samples to contours: visible runs, linking by good continuation, splitting
of strongly curved contours.

A :class:`Chain` is an ordered list of sample indices with a sign per sample: the primitive's
direction is ``sign · tangent``, so that directions follow the contour order (and ``color_left``
stays on one side along a contour).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Chain:
    """Sample indices (K,) in contour order, their signs (K,) ±1, and whether it is a loop."""

    index: NDArray[np.int64]
    sign: NDArray[np.float64]
    closed: bool = False

    def __len__(self) -> int:
        return len(self.index)

    def reversed(self) -> Chain:
        """The same chain walked the other way (signs flipped)."""
        return Chain(self.index[::-1].copy(), -self.sign[::-1], self.closed)


def visible_runs(curve: NDArray[np.int64], closed: NDArray[np.bool_], keep: NDArray[np.bool_]
                 ) -> list[Chain]:
    """One chain per continuous run of kept samples of each curve (samples of a curve are
    contiguous and ordered); on a closed curve a run may wrap around its first sample."""
    chains: list[Chain] = []
    if len(curve) == 0:
        return chains
    starts = np.flatnonzero(np.r_[True, curve[1:] != curve[:-1]])
    ends = np.r_[starts[1:], len(curve)]
    for s, e in zip(starts.tolist(), ends.tolist(), strict=True):
        k = keep[s:e]
        if not k.any():
            continue
        idx = np.arange(s, e)
        if k.all():
            chains.append(Chain(idx, np.ones(len(idx)), bool(closed[curve[s]])))
            continue
        edges = np.diff(np.r_[0, k.astype(np.int8), 0])
        run_starts, run_ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
        runs = [idx[a:b] for a, b in zip(run_starts, run_ends, strict=True)]
        if closed[curve[s]] and k[0] and k[-1] and len(runs) > 1:
            runs = [np.concatenate([runs[-1], runs[0]]), *runs[1:-1]]
        chains.extend(Chain(r, np.ones(len(r))) for r in runs)
    return chains


def link_chains(chains: list[Chain], position: FloatArray, tangent: FloatArray,
                body: NDArray[np.int64], curve: NDArray[np.int64], max_gap: float,
                max_angle: float, spacing: float) -> list[Chain]:
    """Join open chains of the same body whose ends are within ``max_gap`` [m] and whose
    directions there differ by at most ``max_angle`` [rad], closest pairs first. Two ends on
    the same curve never join (that would bridge a gap in the curve's visibility).

    End 2c is the start of chain c, end 2c + 1 its finish; each end links at most once.
    """
    open_ids = [c for c, ch in enumerate(chains) if not ch.closed and len(ch) > 0]
    if len(open_ids) < 2:
        return chains
    end_sample, end_out, end_id = [], [], []
    for c in open_ids:
        ch = chains[c]
        end_sample += [ch.index[0], ch.index[-1]]
        end_out += [-ch.sign[0] * tangent[ch.index[0]], ch.sign[-1] * tangent[ch.index[-1]]]
        end_id += [2 * c, 2 * c + 1]
    pts = position[end_sample]
    out = np.asarray(end_out)
    pairs = cKDTree(pts).query_pairs(max_gap, output_type="ndarray")
    cos_max = math.cos(max_angle)
    candidates = []
    for a, b in pairs.tolist():
        ca, cb = end_id[a] // 2, end_id[b] // 2
        sa, sb = end_sample[a], end_sample[b]
        if ca == cb or body[sa] != body[sb] or curve[sa] == curve[sb]:
            continue
        if float(out[a] @ -out[b]) < cos_max:
            continue
        gap_vec = pts[b] - pts[a]
        gap = float(np.linalg.norm(gap_vec))
        if gap > 0.5 * spacing and (gap_vec @ out[a] <= 0 or gap_vec @ out[b] >= 0):
            continue
        candidates.append((gap, end_id[a], end_id[b]))
    candidates.sort()
    parent = list(range(len(chains)))

    def root(c: int) -> int:
        while parent[c] != c:
            parent[c] = parent[parent[c]]
            c = parent[c]
        return c

    partner: dict[int, int] = {}
    loops: set[int] = set()
    for _, ea, eb in candidates:
        if ea in partner or eb in partner:
            continue
        ra, rb = root(ea // 2), root(eb // 2)
        partner[ea], partner[eb] = eb, ea
        if ra == rb:
            loops.add(ra)
        else:
            parent[ra] = rb
    if not partner:
        return chains
    groups: dict[int, list[int]] = {}
    for c in range(len(chains)):
        groups.setdefault(root(c), []).append(c)
    result = []
    for r, members in groups.items():
        if len(members) == 1:
            result.append(chains[members[0]])
            continue
        free = [e for c in members for e in (2 * c, 2 * c + 1) if e not in partner]
        entry: int | None = free[0] if free else 2 * members[0]
        parts, visited = [], set()
        while entry is not None and entry // 2 not in visited:
            c = entry // 2
            visited.add(c)
            forward = entry % 2 == 0
            parts.append(chains[c] if forward else chains[c].reversed())
            exit_end = 2 * c + 1 if forward else 2 * c
            entry = partner.get(exit_end)
        result.append(Chain(np.concatenate([p.index for p in parts]),
                            np.concatenate([p.sign for p in parts]), closed=r in loops))
    return result


def split_by_turn(chain: Chain, tangent: FloatArray, max_turn: float) -> list[Chain]:
    """Cut a chain whose direction turns by more than ``max_turn`` [rad] in total into
    ceil(turn / max_turn) pieces of equal turn."""
    d = tangent[chain.index] * chain.sign[:, None]
    if len(d) < 2:
        return [chain]
    steps = np.arccos(np.clip(np.einsum("ij,ij->i", d[:-1], d[1:]), -1.0, 1.0))
    cum = np.r_[0.0, np.cumsum(steps)]
    total = cum[-1]
    if chain.closed:
        total += float(np.arccos(np.clip(d[-1] @ d[0], -1.0, 1.0)))
    n = int(math.ceil(total / max_turn - 1e-6))
    if n <= 1:
        return [chain]
    label = np.minimum((cum / (total / n) + 1e-9).astype(np.int64), n - 1)
    return [Chain(chain.index[label == k], chain.sign[label == k]) for k in range(n)
            if np.any(label == k)]
