"""The stereo backend's debug views (``ega perceive --debug-dir``): ``primitives``,
``contours`` and ``matches`` of a :class:`~ega.vision_backends.stereo.pipeline.StereoResult`,
drawn on the rectified images with all 2D primitives (the drawing helpers are the core's,
:mod:`ega.viz.images`, through :mod:`ega.api`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ega.api import Capture, draw_contours, draw_matches, draw_primitives

if TYPE_CHECKING:
    from ega.vision_backends.stereo.pipeline import StereoResult


def stereo_views(result: StereoResult, capture: Capture) -> dict[str, NDArray[np.uint8]]:
    """``primitives``, ``contours`` and ``matches`` images of a stereo run (rectified views;
    the contours use the output primitives' left-image sources)."""
    left, right = result.rectification.apply(np.asarray(capture.left), np.asarray(capture.right))
    m = result.matches
    source = result.reconstructed.source[:, 0]
    return {
        "primitives": draw_primitives(left, result.left.uv, result.left.theta),
        "contours": draw_contours(left, result.left.uv[source], result.primitives.contours),
        "matches": draw_matches(left, right, result.left.uv[m.left], result.right.uv[m.right]),
    }
