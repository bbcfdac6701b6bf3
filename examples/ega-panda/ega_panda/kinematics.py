"""Pinocchio kinematics of the Panda: :class:`ega.robot.kinematics.Kinematics` on the derived URDF,
with the SRDF's ``disable_collisions`` pairs left out of the self-collision check.

The core registers every pair of collision geometries on non-adjacent joints. On the Panda some
of those pairs touch in almost every configuration (``panda_link5``/``panda_link7``, the hand
and ``panda_link5``: the SRDF says "Default"), so without the SRDF every configuration would be
in self-collision.
"""

from __future__ import annotations

from functools import cached_property

import pinocchio as pin
from ega.api import Kinematics

from ega_panda.model import disabled_collision_pairs


class PandaKinematics(Kinematics):
    """:class:`~ega.robot.kinematics.Kinematics` whose self-collision pairs follow the SRDF."""

    @cached_property
    def collision_model(self) -> pin.GeometryModel:
        """The core's collision model minus the pairs whose links the SRDF disables."""
        geom = super().collision_model
        frames = self.model.frames
        link_of = [frames[g.parentFrame].name for g in geom.geometryObjects]
        disabled = {frozenset(p) for p in disabled_collision_pairs()}
        for pair in list(geom.collisionPairs):
            links = frozenset((link_of[pair.first], link_of[pair.second]))
            if len(links) == 1 or links in disabled:
                geom.removeCollisionPair(pair)
        return geom
