"""Contour assembly: visible runs, linking by good continuation, splitting by turn."""

from __future__ import annotations

import numpy as np

from ega.vision_backends.oracle.chains import Chain, link_chains, split_by_turn, visible_runs


def test_runs_break_where_visibility_breaks_and_wrap_on_closed_curves():
    curve = np.array([0] * 6 + [1] * 6)
    closed = np.array([False, True])
    keep = np.array([1, 1, 0, 1, 1, 1] + [1, 1, 0, 0, 1, 1], dtype=bool)
    runs = visible_runs(curve, closed, keep)
    assert [r.index.tolist() for r in runs] == [[0, 1], [3, 4, 5], [10, 11, 6, 7]]
    full = visible_runs(np.zeros(4, int), np.array([True]), np.ones(4, bool))
    assert len(full) == 1 and full[0].closed


def _line(start, direction, n, spacing=0.005):
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    return np.asarray(start, float) + spacing * np.arange(n)[:, None] * d, np.tile(d, (n, 1))


def test_linking_joins_continuations_not_corners_or_gaps_in_one_curve():
    a, ta = _line([0, 0, 0], [1, 0, 0], 5)                        # 0..0.02 along x
    b, tb = _line([0.04, 0, 0], [-1, 0.2, 0], 4)                  # continues a, walked backwards
    c, tc = _line([0.02, 0.004, 0], [0, 1, 0], 4)                 # a corner at a's end: 90°
    d, td = _line([-0.005, 0, 0], [1, 0, 0], 1)                   # same curve as a, just behind
    pos, tan = np.vstack([a, b, c, d]), np.vstack([ta, tb, tc, td])
    curve = np.repeat([0, 1, 2, 0], [5, 4, 4, 1])
    body = np.zeros(len(pos), int)
    idx = np.split(np.arange(len(pos)), [5, 9, 13])
    chains = [Chain(i, np.ones(len(i))) for i in idx]
    out = link_chains(chains, pos, tan, body, curve, 0.0075, np.radians(30), 0.005)
    merged = [c for c in out if len(c) == 9]
    assert len(merged) == 1
    m = merged[0]
    assert m.index[:5].tolist() == [0, 1, 2, 3, 4] and m.index[5:].tolist() == [8, 7, 6, 5]
    assert np.all(m.sign[5:] == -1)  # b reversed: directions follow the contour
    d_seq = tan[m.index] * m.sign[:, None]
    assert np.all(d_seq @ [1, 0, 0] > 0.9)
    assert sorted(len(c) for c in out) == [1, 4, 9]  # the corner and the same-curve piece stay


def test_split_by_turn_cuts_a_circle_into_quarters():
    n = 40
    t = 2 * np.pi * np.arange(n) / n
    tangent = np.column_stack([-np.sin(t), np.cos(t), np.zeros(n)])
    pieces = split_by_turn(Chain(np.arange(n), np.ones(n), closed=True), tangent, np.pi / 2)
    assert [len(p) for p in pieces] == [10, 10, 10, 10]
    assert np.concatenate([p.index for p in pieces]).tolist() == list(range(n))
    straight = split_by_turn(Chain(np.arange(5), np.ones(5)), np.tile([1.0, 0, 0], (5, 1)), 0.1)
    assert len(straight) == 1
