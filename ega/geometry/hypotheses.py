"""Primitives → similar contour pairs → parent primitives → oppositions (EGA 1–4).

The core's own grasp hypotheses for two ideal virtual fingers; an embodiment then realises them
(:meth:`ega.specs.Embodiment.realise`) and a ranker orders them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ega.geometry.contours import (
    ContourRelations,
    contour_relations,
    facing_parents,
    parent_primitives,
)
from ega.geometry.oppositions import Oppositions, elementary_grasps
from ega.geometry.params import EgaParams, RelationParams
from ega.geometry.plane import CommonPlanes, common_planes
from ega.primitives import PrimitiveSet
from ega.surfaces import SeenSurface
from ega.timing import StageTimer


@dataclass(frozen=True, eq=False)
class Hypotheses:
    """Everything the hypothesis stage found, with the counts of the paper's Table 2."""

    primitives: PrimitiveSet
    relations: ContourRelations
    planes: CommonPlanes
    oppositions: Oppositions
    timer: StageTimer = field(default_factory=StageTimer)

    @property
    def counts(self) -> dict[str, int]:
        """primitives, contours, contour_pairs, similar_pairs, hypotheses."""
        return {
            "primitives": len(self.primitives),
            "contours": self.primitives.contour_count,
            "contour_pairs": self.relations.contour_pairs,
            "similar_pairs": int(self.relations.similar.sum()),
            "hypotheses": len(self.oppositions),
        }


def on_round_body(planes: CommonPlanes, surface: SeenSurface, bulge: float
                  ) -> NDArray[np.bool_]:
    """(K,) the seen surface at each pair's middle P_p stands in front of the pair's plane,
    towards the camera, by at least ``bulge`` × d_p/2 (see
    :attr:`ega.geometry.params.EgaParams.round_bulge`); False where nothing was measured there."""
    own, seen = surface.depth_at(planes.point)
    with np.errstate(invalid="ignore"):
        return np.asarray((own - seen) >= bulge * 0.5 * planes.distance, dtype=bool)


def generate(
    prims: PrimitiveSet,
    relation_params: RelationParams | None = None,
    ega_params: EgaParams | None = None,
    timer: StageTimer | None = None,
) -> Hypotheses:
    """Run the hypothesis stage on a primitive set (times each step in ``timer``)."""
    relation_params = relation_params or RelationParams()
    ega_params = ega_params or EgaParams()
    timer = timer or StageTimer()
    with timer.stage("relations"):
        relations = contour_relations(prims, relation_params)
    with timer.stage("egas"):
        if ega_params.parents == "middle":
            similar = relations.similar_pairs
            parents = parent_primitives(prims)
            pi, pj = parents[similar[:, 0]], parents[similar[:, 1]]
        else:
            rows, pi, pj = facing_parents(relations, prims, ega_params.parents_per_pair,
                                          ega_params.parent_spacing)
            similar = relations.pairs[rows].reshape(-1, 2)
        planes = common_planes(prims, pi, pj)
        pair_contours = similar[planes.pair_index]  # degenerate pairs were dropped
        round_pairs = (on_round_body(planes, prims.surface, ega_params.round_bulge)
                       if ega_params.roll_round and prims.surface is not None else None)
        oppositions = elementary_grasps(planes, prims.position, pair_contours, ega_params,
                                        round_pairs)
    return Hypotheses(prims, relations, planes, oppositions, timer)
