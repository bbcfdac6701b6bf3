"""Mapping the core's oppositions onto common hands (helpers for embodiments' ``realise``)."""

from __future__ import annotations

import numpy as np

from ega.geometry.oppositions import Oppositions
from ega.specs import GraspCapabilities


def parallel_gripper_grasps(oppositions: Oppositions,
                            capabilities: GraspCapabilities) -> Oppositions:
    """One grasp per opposition a two-jaw parallel gripper can do, with the TCP pose unchanged.

    VF1/VF2 are the jaws. Keeps the EGA types in ``capabilities.ega_types``; drops encompassing
    (EGA 1) and inside-out (EGA 2) oppositions whose parents lie farther apart than
    ``max_aperture``; clips apertures to [0, max_aperture] [m]. ``source`` is kept.
    """
    keep = np.isin(oppositions.ega, sorted(capabilities.ega_types))
    around = np.isin(oppositions.ega, (1, 2))
    keep &= ~around | (oppositions.parent_distance <= capabilities.max_aperture)
    out = oppositions.take(np.flatnonzero(keep))
    return Oppositions(**{**out.__dict__,
                          "aperture": np.clip(out.aperture, 0.0, capabilities.max_aperture)})
