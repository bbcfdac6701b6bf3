"""Ranking: best first, ties in input order, and float noise is a tie (not an order)."""

from __future__ import annotations

import numpy as np

from ega.geometry.hypotheses import generate
from ega.geometry.synthetic import random_boxes
from ega.grasping.rankers import SCORE_RESOLUTION, VerticalityRanker, rank
from ega.primitives import PrimitiveSet
from ega.specs import RankingContext


def test_rank_sorts_best_first_and_keeps_ties_in_input_order():
    scores = np.array([0.2, 0.9, 0.5, 0.9, -1.0, 0.5])
    assert rank(scores).tolist() == [1, 3, 2, 5, 0, 4]
    assert rank(np.array([])).tolist() == []


def test_rank_treats_differences_below_the_resolution_as_ties():
    one = 1.0 - np.array([4e-15, 0.0, 9e-15, 0.1 * SCORE_RESOLUTION])
    assert rank(one).tolist() == [0, 1, 2, 3]
    assert rank(np.array([0.5, 0.5 + 10 * SCORE_RESOLUTION])).tolist() == [1, 0]


def test_rank_puts_nan_last_and_infinities_in_place():
    scores = np.array([np.nan, 0.3, -np.inf, np.inf, 0.7])
    assert rank(scores).tolist() == [3, 4, 1, 2, 0]


def _tilted(prims: PrimitiveSet, angle: float, seed: int) -> PrimitiveSet:
    """Every box top (4 contours) turned by its own ``angle`` [rad] about a random horizontal
    axis through its centre: the residual tilts that settling leaves, different per object."""
    rng = np.random.default_rng(seed)
    position, direction = prims.position.copy(), prims.direction.copy()
    for k in range(0, len(prims.contours), 4):
        idx = np.concatenate(prims.contours[k:k + 4])
        phi = rng.uniform(0, 2 * np.pi)
        axis = np.array([np.cos(phi), np.sin(phi), 0.0])
        K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        R = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
        centre = position[idx].mean(axis=0)
        position[idx] = (position[idx] - centre) @ R.T + centre
        direction[idx] = direction[idx] @ R.T
    return PrimitiveSet.from_arrays(position, direction, list(prims.contours),
                                    prims.camera_position, prims.color_left, prims.color_right)


def test_verticality_order_does_not_depend_on_settling_noise():
    """Box tops give dozens of top-down grasps with R_S = 1 up to rounding. Tilting each box by
    ~1e-7 rad (two physics builds settle the same scene that differently) must not reorder
    them: which top-down grasp is tried first is not decided by float noise."""
    prims = random_boxes(6, seed=3)
    orders = []
    for k, angle in enumerate((0.0, 1e-7, 3e-7)):
        grasps = generate(_tilted(prims, angle, seed=k)).oppositions
        scores = VerticalityRanker().score(grasps, RankingContext(prims.camera_position))
        order = rank(scores)
        top = np.flatnonzero(scores > 1.0 - SCORE_RESOLUTION)
        assert len(top) >= 10  # many top-down grasps that tie
        # the ties at the top (a score elsewhere that sits at half a resolution step from a
        # rounding boundary, as cos 40° does, may still move by one step)
        first = order[np.isin(order, top)]
        orders.append(list(zip(grasps.ega[first].tolist(),
                               map(tuple, grasps.contours[first].tolist()), strict=True)))
    assert orders[1] == orders[0] and orders[2] == orders[0]
