"""The vectorised contour relations equal the plain-loop reference."""

from __future__ import annotations

import pytest

from ega.geometry.contours import contour_relations
from ega.geometry.params import RelationParams
from ega.geometry.synthetic import random_boxes

from .reference import reference_similar_pairs


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_similar_pairs_equal_the_reference(seed):
    prims = random_boxes(6, primitives_per_edge=7, seed=seed)
    params = RelationParams()
    rel = contour_relations(prims, params)
    found = {tuple(p) for p in rel.similar_pairs.tolist()}
    assert found == reference_similar_pairs(prims, params)
    assert found  # the scene is not trivially empty
