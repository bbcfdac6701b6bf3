"""Collision checking for the filters: the robot's collision geometry (Pinocchio + coal) against
the work surface and the *reconstructed* primitives, as the paper did.

The primitives become one coal OcTree of small cubes (not one object per cube), so a check
costs tens of microseconds however many primitives there are. The *tool* is every collision
geometry rigidly attached to the last arm joint (the hand, its fingers, a wrist sensor).
Robot/environment pairs that already touch at the reference configuration (a base standing on
the floor) are ignored, as an SRDF's "always in contact" pairs would be.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ega.kinematics import Kinematics


@dataclass(frozen=True)
class SurfaceBox:
    """A box of the known environment (floor slab, table top) in the world frame.

    Attributes:
        centre: (3,) [m].
        size: (3,) full edge lengths [m].
    """

    centre: tuple[float, float, float]
    size: tuple[float, float, float]


FLOOR = SurfaceBox((0.0, 0.0, -0.05), (6.0, 6.0, 0.1))
"""The floor as a 10 cm slab whose top is the plane z = 0."""


class CollisionWorld:
    """The robot of ``kinematics`` among surfaces and primitive cubes.

    Args:
        kinematics: the arm (its collision model includes the self-collision pairs).
        surfaces: known environment boxes in the world frame.
        points: (N, 3) reconstructed primitive positions [m] (world frame).
        cube: edge length of the primitive cubes (the OcTree resolution) [m].
        reference: configuration whose robot/environment contacts are ignored (home).
    """

    def __init__(self, kinematics: Kinematics, surfaces: Sequence[SurfaceBox] = (FLOOR,),
                 points: ArrayLike | None = None, cube: float = 0.01,
                 reference: ArrayLike | None = None) -> None:
        self.kinematics = kinematics
        model = kinematics.model
        geom = pin.GeometryModel(kinematics.collision_model)  # a copy: we add to it
        robot_ids = list(range(geom.ngeoms))
        base_inv = np.linalg.inv(kinematics.base_pose)  # the pin model lives in the base frame
        env_ids = []
        for k, box in enumerate(surfaces):
            T = np.eye(4)
            T[:3, 3] = box.centre
            M = pin.SE3(base_inv @ T)
            env_ids.append(geom.addGeometryObject(
                pin.GeometryObject(f"surface_{k}", 0, 0, M, coal.Box(*box.size))))
        pts = np.zeros((0, 3)) if points is None else np.asarray(points, float).reshape(-1, 3)
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        if len(pts):
            local = pts @ base_inv[:3, :3].T + base_inv[:3, 3]
            tree = coal.makeOctree(local, cube)
            env_ids.append(geom.addGeometryObject(
                pin.GeometryObject("primitives", 0, 0, pin.SE3.Identity(), tree)))
        last = model.njoints - 1
        self.tool_ids = [g for g in robot_ids if geom.geometryObjects[g].parentJoint == last]
        for r in robot_ids:
            for e in env_ids:
                geom.addCollisionPair(pin.CollisionPair(r, e))
        self.geometry = geom
        self.data = model.createData()
        self._all = pin.GeometryData(geom)
        q_ref = (0.5 * (kinematics.lower + kinematics.upper) if reference is None
                 else np.asarray(reference, float))
        self._ignore_touching(q_ref, env_ids, robot_ids)
        self._tool = pin.GeometryData(geom)
        tool = set(self.tool_ids)
        for k, pair in enumerate(geom.collisionPairs):
            active = self._all.activeCollisionPairs[k]
            involves_tool_and_env = (pair.first in tool and pair.second in env_ids) or (
                pair.second in tool and pair.first in env_ids)
            if not (active and involves_tool_and_env):
                self._tool.deactivateCollisionPair(k)

    def _ignore_touching(self, q: NDArray, env_ids: list[int], robot_ids: list[int]) -> None:
        pin.computeCollisions(self.kinematics.model, self.data, self.geometry, self._all, q,
                              False)
        for k, pair in enumerate(self.geometry.collisionPairs):
            env_pair = pair.first in env_ids or pair.second in env_ids
            if env_pair and self._all.collisionResults[k].isCollision():
                self._all.deactivateCollisionPair(k)

    def in_collision(self, q: ArrayLike) -> bool:
        """True when the robot at ``q`` hits itself, a surface or a primitive cube."""
        return bool(pin.computeCollisions(self.kinematics.model, self.data, self.geometry,
                                          self._all, np.asarray(q, float), True))

    def tool_in_collision(self, q: ArrayLike) -> bool:
        """True when the tool (hand) at ``q`` hits a surface or a primitive cube."""
        return bool(pin.computeCollisions(self.kinematics.model, self.data, self.geometry,
                                          self._tool, np.asarray(q, float), True))

