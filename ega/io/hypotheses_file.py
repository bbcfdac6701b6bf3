"""The hypotheses output ``ega.hypotheses/1`` (``ega hypotheses --json``)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ega.geometry.oppositions import SENSE_NAMES, Oppositions

FORMAT = "ega.hypotheses/1"


def hypotheses_to_dict(
    counts: dict[str, int],
    grasps: Oppositions,
    scores: NDArray[np.float64],
    extra: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The JSON object; ``grasps`` and ``scores`` already sorted best first.

    ``tcp`` is row-major T_world_tcp; ``parents`` index the input's primitives (for EGA 3 and 4
    the first is the one the grasp is centred on).
    """
    rows = [
        {
            "ega": int(grasps.ega[k]),
            "tcp": np.round(grasps.tcp[k], 12).tolist(),
            "aperture": float(grasps.aperture[k]),
            "sense": SENSE_NAMES[int(grasps.sense[k])],
            "parents": grasps.parents[k].tolist(),
            "contours": grasps.contours[k].tolist(),
            "score": float(scores[k]),
        }
        for k in range(len(grasps))
    ]
    return {"format": FORMAT, "counts": dict(counts), **(extra or {}), "hypotheses": rows}
