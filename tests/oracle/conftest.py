"""Fixtures of the oracle tests: small rendered worlds, built once."""

from __future__ import annotations

import numpy as np
import pytest

from ega.vision_backends.oracle import OracleParams, make_backend

from .worlds import build, capture

RED = (0.8, 0.1, 0.1)
BOX_CENTRE = np.array([0.0, 0.0, 0.03])
BOX_HALF = np.array([0.03, 0.045, 0.03])
BOX_XML = (f'<body pos="{BOX_CENTRE[0]} {BOX_CENTRE[1]} {BOX_CENTRE[2]}">'
           f'<geom name="box" type="box" size="{BOX_HALF[0]} {BOX_HALF[1]} {BOX_HALF[2]}" '
           f'rgba="{RED[0]} {RED[1]} {RED[2]} 1"/></body>')


@pytest.fixture(scope="session")
def box_world():
    """A red box on a grey floor seen from above and aside: (model, data, capture)."""
    model, data = build(BOX_XML)
    return model, data, capture(model, data)


@pytest.fixture(scope="session")
def box_prims(box_world):
    """The oracle's primitives of ``box_world`` with default parameters."""
    return make_backend(OracleParams()).perceive(box_world[2])
