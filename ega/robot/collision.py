"""Collision checking for the filters: the robot's collision geometry (Pinocchio + coal) against
the work surfaces and the *seen* scene: the occupied voxels of an
:class:`~ega.robot.occupancy.OccupancyMap` (seen surfaces, the band hidden behind them, the
reconstructed edges), or, as the paper did, cubes at the reconstructed primitives alone.

The cells become one coal OcTree (not one object per cube), so a check costs tens of
microseconds however many cells there are. The *tool* is every collision geometry rigidly
attached to the last arm joint (the hand, its fingers, a wrist sensor). Cells the robot itself
occupies at the reference configuration (its own links seen by the camera) are removed, and
robot/environment pairs that still touch there (a base standing on the floor) are ignored, as an
SRDF's "always in contact" pairs would be. A tool check may exempt the cells around the grasp's
own contact edges (:meth:`CollisionWorld.tool_in_collision`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ega.robot.kinematics import Kinematics


@dataclass(frozen=True)
class SurfaceBox:
    """A box of the known environment (floor slab, table top) in the world frame.

    Attributes:
        centre: (3,) [m].
        size: (3,) full edge lengths [m].
    """

    centre: tuple[float, float, float]
    size: tuple[float, float, float]


def support_height(surfaces: Sequence[SurfaceBox], point: ArrayLike) -> float:
    """Top height [m] of the highest surface under ``point`` (3,) [m] whose top is not above it
    (what an object at ``point`` stands on); −inf when none is."""
    x, y, z = (float(v) for v in np.asarray(point, float)[:3])
    best = -np.inf
    for box in surfaces:
        (cx, cy, cz), (sx, sy, sz) = box.centre, box.size
        top = cz + sz / 2
        if abs(x - cx) <= sx / 2 and abs(y - cy) <= sy / 2 and top <= z + 1e-9:
            best = max(best, top)
    return best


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
        like: another world of the same cells (the hand at another opening): its octree is
            shared, and the cells it found on the robot are not looked for again.
        held: (K, 3) points in the TCP frame [m] whose convex hull hangs from the hand (an
            object it carries): part of the robot for :meth:`in_collision` (against surfaces
            and cells, not against the arm).
    """

    def __init__(self, kinematics: Kinematics, surfaces: Sequence[SurfaceBox] = (FLOOR,),
                 points: ArrayLike | None = None, cube: float = 0.01,
                 reference: ArrayLike | None = None, *, like: CollisionWorld | None = None,
                 held: ArrayLike | None = None) -> None:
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
        self._base_inv = base_inv
        self.cube = float(cube)
        q_ref = (0.5 * (kinematics.lower + kinematics.upper) if reference is None
                 else np.asarray(reference, float))
        self.data = model.createData()
        self.tree: coal.OcTree | None = None
        if like is not None:  # the same cells, already off the robot (another hand opening)
            local = like.kept_cells
        elif len(pts):
            local = pts @ base_inv[:3, :3].T + base_inv[:3, 3]
            local = local[~_on_robot(kinematics, geom, self.data, q_ref, local, cube,
                                     robot_ids)]
        else:
            local = pts
        self.kept_cells: NDArray[np.float64] = local
        """(M, 3) the cells in the octree, in the robot's base frame [m]."""
        if like is not None and like.tree is not None:
            self.tree = like.tree
        elif len(local):
            self.tree = coal.makeOctree(local, cube)
        if self.tree is not None:
            self._tree_id = geom.addGeometryObject(
                pin.GeometryObject("seen", 0, 0, pin.SE3.Identity(), self.tree))
            env_ids.append(self._tree_id)
        last = model.njoints - 1
        self.tool_ids = [g for g in robot_ids if geom.geometryObjects[g].parentJoint == last]
        if held is not None:
            robot_ids = robot_ids + [geom.addGeometryObject(_hanging(kinematics, held))]
        for r in robot_ids:
            for e in env_ids:
                geom.addCollisionPair(pin.CollisionPair(r, e))
        self.geometry = geom
        self._env_ids = env_ids
        self._all = pin.GeometryData(geom)
        self._ignore_touching(q_ref, environment=True)
        self._tool = pin.GeometryData(geom)
        pin.updateGeometryPlacements(model, self.data, geom, self._tool, q_ref)  # the surfaces
        self._tcp_in_joint_inv = _tcp_in_last_joint(kinematics).inverse()
        tool = set(self.tool_ids)
        for k, pair in enumerate(geom.collisionPairs):
            active = self._all.activeCollisionPairs[k]
            involves_tool_and_env = (pair.first in tool and pair.second in env_ids) or (
                pair.second in tool and pair.first in env_ids)
            # the tool against the seen cells is checked by _tool_hits_cells (exemptions)
            seen = self.tree is not None and self._tree_id in (pair.first, pair.second)
            if not (active and involves_tool_and_env) or seen:
                self._tool.deactivateCollisionPair(k)
        self._tool_vs_cells = [] if self.tree is None else sorted(
            (p.first if p.second == self._tree_id else p.second)
            for k, p in enumerate(geom.collisionPairs)
            if self._all.activeCollisionPairs[k] and self._tree_id in (p.first, p.second)
            and (p.first in tool or p.second in tool))

    def _ignore_touching(self, q: ArrayLike, environment: bool) -> None:
        """Deactivate the pairs touching at ``q``: robot/environment pairs (``environment``),
        else the robot's own."""
        pin.computeCollisions(self.kinematics.model, self.data, self.geometry, self._all,
                              np.asarray(q, float), False)
        env = set(self._env_ids)
        for k, pair in enumerate(self.geometry.collisionPairs):
            env_pair = pair.first in env or pair.second in env
            if env_pair == environment and self._all.collisionResults[k].isCollision():
                self._all.deactivateCollisionPair(k)

    def ignore_self_contacts(self, q: ArrayLike) -> None:
        """Ignore from now on the robot's own pairs (arm links, held object) that touch at
        ``q``."""
        self._ignore_touching(q, environment=False)

    def in_collision(self, q: ArrayLike) -> bool:
        """True when the robot at ``q`` hits itself, a surface or a primitive cube."""
        return bool(pin.computeCollisions(self.kinematics.model, self.data, self.geometry,
                                          self._all, np.asarray(q, float), True))

    def tool_in_collision(self, q: ArrayLike, exempt: ArrayLike | None = None,
                          exempt_radius: float = 0.0, sweep: float = 0.0) -> bool:
        """True when the tool (hand) at ``q`` hits a surface or a seen cell (as
        :meth:`tool_in_collision_at` at the TCP pose of ``q``)."""
        return self.tool_in_collision_at(self.kinematics.fk(np.asarray(q, float)), exempt,
                                         exempt_radius, sweep)

    def tool_in_collision_at(self, tcp: ArrayLike, exempt: ArrayLike | None = None,
                             exempt_radius: float = 0.0, sweep: float = 0.0) -> bool:
        """True when the tool (hand) with its TCP at ``tcp`` hits a surface or a seen cell.
        The tool is rigid on the last joint, so its pose is the TCP's: no IK is needed.

        Args:
            tcp: (4, 4) T_world_tcp [m].
            exempt: (M, 3) world points (the grasp's own contact edges); cells within
                ``exempt_radius`` [m] of one of them do not count.
            sweep: also check the tool moved back along its Z_TCP by up to this [m] (the
                straight approach), every two cells.
        """
        tcp_base = self._base_inv @ np.asarray(tcp, float)
        joint = pin.SE3(tcp_base[:3, :3], tcp_base[:3, 3]) * self._tcp_in_joint_inv
        objects = self.geometry.geometryObjects
        for g in self.tool_ids:
            self._tool.oMg[g] = joint * objects[g].placement
        if pin.computeCollisions(self.geometry, self._tool, True):
            return True
        if not self._tool_vs_cells:
            return False
        return self._tool_hits_cells(tcp_base, exempt, exempt_radius, sweep)

    def _tool_hits_cells(self, tcp_base: NDArray, exempt: ArrayLike | None,
                         exempt_radius: float, sweep: float) -> bool:
        """The tool (placed in ``self._tool``) against the octree, with contacts, so exempt
        cells can be told apart; ``tcp_base`` the TCP pose in the base frame."""
        geom = self.geometry
        back = tcp_base[:3, 2]
        ex = None
        if exempt is not None and len(np.asarray(exempt)):
            e = np.asarray(exempt, float).reshape(-1, 3)
            ex = e @ self._base_inv[:3, :3].T + self._base_inv[:3, 3]
        reach = exempt_radius + self.cube * (0.5 * np.sqrt(3.0) + 0.5)
        steps = [0.0] if sweep <= 0 else np.linspace(
            0.0, sweep, max(2, int(np.ceil(sweep / (2 * self.cube))) + 1))
        request = coal.CollisionRequest()
        request.enable_contact = ex is not None
        request.num_max_contacts = 256 if ex is not None else 1
        result = coal.CollisionResult()
        identity = coal.Transform3s()
        tools = [(self._tool.oMg[g], geom.geometryObjects[g].geometry)
                 for g in self._tool_vs_cells]
        for s in steps:  # the grasp pose first (where most hits are), then back along Z_TCP
            for placement, shape in tools:
                tf = coal.Transform3s(placement.rotation, placement.translation - s * back)
                result.clear()
                if not coal.collide(shape, tf, self.tree, identity, request, result):
                    continue
                if ex is None or result.numContacts() >= request.num_max_contacts:
                    return True
                pos = np.array([result.getContact(i).pos for i in range(result.numContacts())])
                d2 = ((pos[:, None, :] - ex[None, :, :]) ** 2).sum(axis=2).min(axis=1)
                if np.any(d2 > reach * reach):
                    return True
        return False


def _tcp_in_last_joint(kinematics: Kinematics) -> pin.SE3:
    """The TCP frame in the frame of the arm's last joint (fixed: the same at every q)."""
    model = kinematics.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    return data.oMi[model.njoints - 1].inverse() * data.oMf[model.getFrameId(kinematics.tcp_frame)]


def _hanging(kinematics: Kinematics, held: ArrayLike) -> pin.GeometryObject:
    """The convex hull of ``held`` (K, 3) TCP-frame points [m], fixed to the last joint."""
    pts = np.asarray(held, float).reshape(-1, 3)
    hull = coal.Convex.convexHull([np.asarray(p) for p in pts], False, "")
    return pin.GeometryObject("held", kinematics.model.njoints - 1, 0,
                              _tcp_in_last_joint(kinematics), hull)


def off_robot(kinematics: Kinematics, cells: ArrayLike, q: ArrayLike, cube: float,
              margin: float = 0.01) -> NDArray[np.float64]:
    """``cells`` (N, 3) world [m] less those within ``margin`` [m] of the robot's collision
    geometry at ``q`` [rad] (what it touches there)."""
    c = np.asarray(cells, float).reshape(-1, 3)
    if not len(c):
        return c
    geom = kinematics.collision_model
    base_inv = np.linalg.inv(kinematics.base_pose)
    local = c @ base_inv[:3, :3].T + base_inv[:3, 3]
    near = _on_robot(kinematics, geom, kinematics.model.createData(), np.asarray(q, float),
                     local, cube, range(geom.ngeoms), margin)
    return c[~near]


def _on_robot(kinematics: Kinematics, geom: pin.GeometryModel, data: pin.Data, q: NDArray,
              cells: NDArray, cube: float, robot_ids: Sequence[int],
              margin: float = 0.01) -> NDArray[np.bool_]:
    """(N,) cells (base frame) within ``margin`` [m] of the robot's geoms ``robot_ids`` at
    ``q``: the camera saw the robot's own links there (not the surfaces, also in ``geom``)."""
    if not len(cells):
        return np.zeros(0, dtype=bool)
    from scipy.spatial import cKDTree

    tree = coal.makeOctree(cells, cube)
    gdata = pin.GeometryData(geom)
    pin.updateGeometryPlacements(kinematics.model, data, geom, gdata, q)
    request = coal.CollisionRequest()
    request.enable_contact = True
    request.num_max_contacts = 100000
    request.security_margin = margin
    result = coal.CollisionResult()
    hits: list[NDArray[np.float64]] = []
    for g in robot_ids:
        M = gdata.oMg[g]
        result.clear()
        if coal.collide(geom.geometryObjects[g].geometry,
                        coal.Transform3s(M.rotation, M.translation), tree,
                        coal.Transform3s(), request, result):
            hits.extend(result.getContact(i).pos for i in range(result.numContacts()))
    out = np.zeros(len(cells), dtype=bool)
    if hits:
        near = cKDTree(cells).query_ball_point(np.asarray(hits), r=cube + margin)
        for idx in near:
            out[idx] = True
    return out

