"""The ``learned`` ranker (a plugin): ranks by the RBF network's estimated success, with
exploration so that a run keeps gathering informative attempts.

CLI value: ``learned:MODEL.npz`` with optional ``,epsilon=E`` (ε-greedy: with probability E a
grasp's score is replaced by a random one) and ``,ucb=B`` (adds B × novelty, the distance from
what the network was trained on, so unexplored kinds of grasps get tried).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ega.errors import EgaError
from ega.geometry.oppositions import Oppositions
from ega.learning.features import grasp_features
from ega.learning.rbf import RBFNetwork
from ega.plugins.hookspecs import hookimpl
from ega.plugins.registry import Registry
from ega.specs import RankerSpec, RankingContext


@dataclass(frozen=True, eq=False)
class LearnedRanker:
    """Scores = network output (+ exploration)."""

    network: RBFNetwork
    epsilon: float = 0.0
    ucb: float = 0.0
    name: str = "learned"

    def score(self, grasps: Oppositions, context: RankingContext) -> NDArray[np.float64]:
        """(N,) estimated success probability, with the configured exploration."""
        F = grasp_features(grasps, context.camera_position, context.optical_axis)
        scores = self.network.predict(F, grasps.ega)
        if self.ucb:
            scores = scores + self.ucb * self.network.novelty(F, grasps.ega)
        if self.epsilon:
            explore = context.rng.random(len(scores)) < self.epsilon
            scores = np.where(explore, context.rng.random(len(scores)), scores)
        return scores


def parse(argument: str | None) -> LearnedRanker:
    """Build the ranker from ``MODEL.npz[,epsilon=E][,ucb=B]``."""
    if not argument:
        raise EgaError("ranker 'learned' needs a model: --ranker learned:MODEL.npz")
    path, *options = argument.split(",")
    values = {"epsilon": 0.0, "ucb": 0.0}
    for option in options:
        key, _, value = option.partition("=")
        if key not in values:
            raise EgaError(f"ranker 'learned': unknown option {key!r}; valid: epsilon, ucb")
        try:
            values[key] = float(value)
        except ValueError:
            raise EgaError(f"ranker 'learned': {key} expects a number, got {value!r}") from None
    if not 0.0 <= values["epsilon"] <= 1.0 or values["ucb"] < 0:
        raise EgaError("ranker 'learned': epsilon must lie in [0, 1] and ucb be ≥ 0")
    return LearnedRanker(RBFNetwork.load(path), values["epsilon"], values["ucb"])


@hookimpl
def ega_register_rankers(register: Registry[RankerSpec]) -> None:
    """The learned ranker."""
    register.add(RankerSpec("learned", "RBF network trained by `ega learn` "
                                       "(learned:MODEL.npz[,epsilon=E][,ucb=B])", parse))
