"""Do the grasp hypotheses from two primitive sets of one scene agree?

The measure: rank each set's hypotheses (EGA 1–4 of :func:`ega.geometry.hypotheses.generate`) with
the default ``verticality`` ranker and take the top ``k``; a hypothesis *has a match* in the other
set when some hypothesis there (any rank) has the same EGA type, its TCP within
``position_tol`` [m] and its TCP rotation within ``angle_tol`` [rad] — the geodesic angle of
R_aᵀ R_b, minimised over the parallel gripper's symmetry (a half turn about Z_TCP swaps the
fingers). Reported both ways: the fraction of the top-k of A matched in B and of the top-k of B
matched in A.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ega.geometry.oppositions import Oppositions
from ega.primitives import PrimitiveSet
from ega.specs import Capture

POSITION_TOL = 0.015
"""TCP position tolerance [m]."""
ANGLE_TOL = math.radians(15.0)
"""TCP rotation tolerance [rad]."""
TOP_K = 20
"""Hypotheses compared from each side."""

_HALF_TURN_Z = np.diag([-1.0, -1.0, 1.0])


def ranked_hypotheses(prims: PrimitiveSet, ega_params: Any = None) -> Oppositions:
    """All hypotheses of ``prims`` (EGA parameters ``ega_params``, default the defaults),
    best first by the ``verticality`` ranker."""
    from ega.geometry.hypotheses import generate
    from ega.grasping.rankers import VerticalityRanker, rank
    from ega.specs import RankingContext

    grasps = generate(prims, ega_params=ega_params).oppositions
    scores = VerticalityRanker().score(grasps, RankingContext(prims.camera_position))
    return grasps.take(rank(scores))


def rotation_angles(Ra: NDArray, Rb: NDArray) -> NDArray[np.float64]:
    """(A, B) geodesic angles between rotations Ra (A, 3, 3) and Rb (B, 3, 3) [rad], the
    smaller of Rb and Rb · Rz(π)."""
    rel = np.einsum("aji,bjk->abik", Ra, Rb)  # Raᵀ Rb
    tr = np.trace(rel, axis1=2, axis2=3)
    tr_flip = np.trace(rel @ _HALF_TURN_Z, axis1=2, axis2=3)
    cos = np.clip((np.maximum(tr, tr_flip) - 1.0) / 2.0, -1.0, 1.0)
    return np.arccos(cos)


def has_match(a: Oppositions, b: Oppositions, position_tol: float = POSITION_TOL,
              angle_tol: float = ANGLE_TOL) -> NDArray[np.bool_]:
    """(len(a),) whether each hypothesis of ``a`` has a match in ``b`` (see the module)."""
    if len(a) == 0 or len(b) == 0:
        return np.zeros(len(a), dtype=bool)
    same_type = a.ega[:, None] == b.ega[None, :]
    close = np.linalg.norm(a.position[:, None, :] - b.position[None, :, :], axis=2) \
        <= position_tol
    out = np.zeros(len(a), dtype=bool)
    cand = same_type & close
    rows = np.flatnonzero(cand.any(axis=1))
    for i in rows:  # ≤ k rows; only their close candidates get the rotation test
        js = np.flatnonzero(cand[i])
        ang = rotation_angles(a.tcp[i:i + 1, :3, :3], b.tcp[js, :3, :3])[0]
        out[i] = bool(np.any(ang <= angle_tol))
    return out


@dataclass(frozen=True)
class Agreement:
    """Agreement of the hypotheses of two primitive sets A and B of one scene.

    Attributes:
        a_in_b: fraction of A's top-k with a match among all of B's (NaN when A has none).
        b_in_a: fraction of B's top-k with a match among all of A's.
        count_a, count_b: hypotheses of A and B (all ranks).
        k: top-k size.
    """

    a_in_b: float
    b_in_a: float
    count_a: int
    count_b: int
    k: int

    @property
    def symmetric(self) -> float:
        """The mean of both directions (NaN if either is)."""
        return 0.5 * (self.a_in_b + self.b_in_a)


def agreement(a: Oppositions, b: Oppositions, k: int = TOP_K,
              position_tol: float = POSITION_TOL, angle_tol: float = ANGLE_TOL) -> Agreement:
    """:class:`Agreement` of ranked hypotheses ``a`` and ``b`` (best first)."""
    top_a, top_b = a.take(np.arange(min(k, len(a)))), b.take(np.arange(min(k, len(b))))
    ab = has_match(top_a, b, position_tol, angle_tol)
    ba = has_match(top_b, a, position_tol, angle_tol)
    return Agreement(float(ab.mean()) if len(ab) else math.nan,
                     float(ba.mean()) if len(ba) else math.nan, len(a), len(b), k)


def stereo_visible(prims: PrimitiveSet, capture: Capture,
                   min_epipolar_angle: float = math.radians(12.0), min_length: int = 3
                   ) -> PrimitiveSet:
    """The part of ``prims`` that edge stereo can reconstruct at all: primitives whose left-image
    tangent is at least ``min_epipolar_angle`` [rad] from the image rows (the epipolar lines of
    a rectified horizontal rig; the stereo backend's ``match.min_epipolar_angle``). Contours are
    cut where primitives are dropped; pieces shorter than ``min_length`` are dropped."""
    from ega.viz.images import image_orientation

    assert prims.pixel is not None  # PrimitiveSet.__post_init__ fills it
    theta = image_orientation(prims, capture)
    keep = np.abs(np.sin(theta)) >= math.sin(min_epipolar_angle)
    new_index = np.cumsum(keep) - 1
    contours = []
    for c in prims.contours:
        ok = keep[c]
        cuts = np.flatnonzero(np.diff(ok.astype(np.int8)) != 0) + 1
        for piece, flag in zip(np.split(c, cuts), np.split(ok, cuts), strict=True):
            if flag[0] and len(piece) >= min_length:
                contours.append(new_index[piece])
    return PrimitiveSet(position=prims.position[keep], direction=prims.direction[keep],
                        phase=prims.phase[keep], color_left=prims.color_left[keep],
                        color_middle=prims.color_middle[keep],
                        color_right=prims.color_right[keep], contours=tuple(contours),
                        camera_position=prims.camera_position, pixel=prims.pixel[keep])


def primitive_agreement(a: PrimitiveSet, b: PrimitiveSet, k: int = TOP_K,
                        ega_params: Any = None) -> Agreement:
    """:func:`agreement` of the ranked hypotheses of two primitive sets."""
    return agreement(ranked_hypotheses(a, ega_params), ranked_hypotheses(b, ega_params), k)
