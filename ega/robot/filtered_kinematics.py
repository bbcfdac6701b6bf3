"""Kinematics whose self-collision check leaves out link pairs that touch by design.

The core (:class:`ega.robot.kinematics.Kinematics`) checks every two collision geometries on
non-adjacent joints. Mesh models often have pairs that touch in almost every configuration (a
UR5's forearm and wrist 2, a Panda's link 5 and link 7); an SRDF lists them as
``disable_collisions`` (:func:`srdf_disabled_pairs`), or :func:`touching_pairs` finds them.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from ega.io.xml_file import read_xml
from ega.robot.kinematics import Kinematics


class FilteredKinematics(Kinematics):
    """:class:`~ega.robot.kinematics.Kinematics` without the self-collision pairs between the
    links of ``disabled_pairs`` (link names, in either order); other arguments as the base."""

    def __init__(self, urdf_path: str | Path, *args: Any,
                 disabled_pairs: Iterable[Sequence[str]] = (), **kwargs: Any) -> None:
        super().__init__(urdf_path, *args, **kwargs)
        self.disabled_pairs = frozenset(frozenset(p) for p in disabled_pairs)

    @cached_property
    def collision_model(self) -> pin.GeometryModel:
        """The core's collision model minus the disabled link pairs."""
        geom = super().collision_model
        link = [self.model.frames[g.parentFrame].name for g in geom.geometryObjects]
        for pair in list(geom.collisionPairs):
            if frozenset((link[pair.first], link[pair.second])) in self.disabled_pairs:
                geom.removeCollisionPair(pair)
        return geom


def srdf_disabled_pairs(path: str | Path) -> list[tuple[str, str]]:
    """The ``disable_collisions`` link pairs of an SRDF file."""
    root = read_xml(path, "srdf")
    return [(e.get("link1", ""), e.get("link2", "")) for e in root.iter("disable_collisions")]


def touching_pairs(kin: Kinematics, rng: np.random.Generator, n: int = 100,
                   near: float = 0.03) -> list[tuple[str, str]]:
    """The link pairs that touch by design: in collision at the zero (or nearest in-limits)
    configuration, or nearer than ``near`` [m] in every one of ``n`` random configurations
    (MoveIt's "default" and "always" reasons, with a margin for simulators that collide
    meshes' convex hulls)."""
    geom = kin.collision_model
    data = pin.GeometryData(geom)
    link = [kin.model.frames[g.parentFrame].name for g in geom.geometryObjects]
    qs = [kin.clip(np.zeros(kin.nq)), *kin.random_configuration(rng, n)]
    dist = np.zeros((len(qs), len(geom.collisionPairs)))
    for i, q in enumerate(qs):
        pin.computeDistances(kin.model, kin.data, geom, data, q)
        dist[i] = [r.min_distance for r in data.distanceResults]
    out: list[tuple[str, str]] = []
    for k, pair in enumerate(geom.collisionPairs):
        if dist[0, k] <= 0.0 or np.all(dist[1:, k] < near):
            names = (link[pair.first], link[pair.second])
            if names not in out and names[::-1] not in out:
                out.append(names)
    return out
