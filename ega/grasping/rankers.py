"""Built-in rankers (a plugin like any other): ``verticality`` (the paper's R_S) and ``random``."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ega.geometry.oppositions import Oppositions
from ega.plugins.hookspecs import hookimpl
from ega.plugins.registry import Registry
from ega.specs import Ranker, RankerSpec, RankingContext

WORLD_DOWN = np.array([0.0, 0.0, -1.0])


@dataclass(frozen=True)
class VerticalityRanker:
    """R_S = Z_TCP · (−Z_W) ∈ [−1, 1] (paper §5.2): vertical top-down grasps first."""

    name: str = "verticality"

    def score(self, grasps: Oppositions, context: RankingContext) -> NDArray[np.float64]:
        """(N,) R_S of each grasp."""
        return grasps.approach @ WORLD_DOWN


@dataclass(frozen=True)
class RandomRanker:
    """Uniform random scores in [0, 1) from the context's generator (a baseline)."""

    name: str = "random"

    def score(self, grasps: Oppositions, context: RankingContext) -> NDArray[np.float64]:
        """(N,) random scores."""
        return context.rng.random(len(grasps))


SCORE_RESOLUTION = 1e-6
"""Scores that round to the same multiple of this are ties for :func:`rank`.

Float noise must not order grasps: every top-down grasp scores R_S = 1 − O(1e-15), the
residue of object tilts of ~1e-7 rad left by settling, and those residues differ from one
physics build to the next (MuJoCo 4.0.1 and 4.1.0 settle the same scene to poses 0.4 µm
apart). Ranked on the raw values, which of the dozens of top-down grasps comes first was
decided by that noise. 1e-6 of the score is far below anything a ranker means (for R_S a tilt
of 0.08° from vertical) and well above the solver noise (~1e-7)."""


def checked_scores(ranker: str, raw: object, n: int) -> NDArray[np.float64]:
    """The (n,) float scores a ranker returned for n grasps, or a one-line error naming it
    (a ranker is a plugin: its contract is checked where it is called)."""
    from ega.errors import EgaError

    try:
        scores = np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        raise EgaError(f"ranker {ranker!r} returned scores that are not numbers "
                       f"({type(raw).__name__})") from None
    if scores.shape != (n,) or not np.all(np.isfinite(scores)):
        raise EgaError(f"ranker {ranker!r} returned {scores.shape} scores for {n} grasps, or "
                       "non-finite ones; expected one finite number per grasp")
    return scores


def rank(scores: NDArray) -> NDArray[np.int64]:
    """Indices that sort ``scores`` best first; ties (scores equal at the resolution
    :data:`SCORE_RESOLUTION`) keep their input order; NaN scores come last."""
    s = np.asarray(scores, dtype=float)
    with np.errstate(invalid="ignore", over="ignore"):
        q = np.round(s / SCORE_RESOLUTION)
    q = np.where(np.isfinite(s), q, s)  # ±inf stay ±inf
    return np.argsort(-q, kind="stable")


def _no_argument(cls: Callable[[], Ranker]) -> Callable[[str | None], Ranker]:
    def factory(argument: str | None) -> Ranker:
        if argument:
            from ega.errors import EgaError

            raise EgaError(f"ranker {cls().name!r} takes no argument, got {argument!r}")
        return cls()

    return factory


@hookimpl
def ega_register_rankers(register: Registry[RankerSpec]) -> None:
    """The built-in rankers."""
    register.add(RankerSpec("verticality", "R_S = Z_TCP·(−Z_W): top-down grasps first (paper "
                                           "§5.2)", _no_argument(VerticalityRanker)))
    register.add(RankerSpec("random", "uniform random order (baseline)",
                            _no_argument(RandomRanker)))
