"""The carry's planning world: the seen scene without the object in the hand, with that object
hanging from the hand, and a joint-space path through it that keeps the hand's tilt.

What the hand holds is not known beyond what the capture saw: the grasp was made from two
contours of it, and those outline its top. The held object is modelled as that outline,
grown by :data:`HELD_MARGIN`, extruded down to what the object stood on
(:func:`held_outline`), and it moves with the hand as it was at the grasp. The seen cells
inside it are the object itself and leave the world (:func:`without_held`). The path
(:func:`plan_carry`) is RRT-Connect (:func:`ega.robot.planning.plan_path`) over configurations where
neither robot nor held object touches the world and the hand's Z_TCP stays within
``max_tilt`` of its direction at the start (a tilted hand lets a pinched object slip).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ega.robot.collision import CollisionWorld, SurfaceBox, off_robot
from ega.robot.kinematics import Kinematics
from ega.robot.planning import PlannerOptions, plan_path, straight_line_free

HELD_MARGIN = 0.015
"""The held object's outline grows by this in x and y beyond its contours [m]."""
HELD_LIFT = 0.01
"""The held object's bottom is taken this far above its support [m] (its cells on the support
are the support's)."""
DROP_AIM_MAX = 0.08
"""The most a drop pose moves so that the held object, not the TCP, lies over the drop point
[m] (:func:`aimed_at`)."""


def held_outline(contour_points: ArrayLike, support: float, margin: float = HELD_MARGIN
                 ) -> NDArray[np.float64]:
    """(K, 3) world points whose convex hull is the held object [m]: the ``contour_points``
    (M, 3) of the grasp's own contours grown by ``margin`` in x and y, and the same points
    dropped to ``support`` + :data:`HELD_LIFT` (the top height [m] of what it stood on).
    Empty when there are no contour points or no support below them."""
    pts = np.asarray(contour_points, float).reshape(-1, 3)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    bottom = float(support) + HELD_LIFT
    if not len(pts) or not np.isfinite(bottom):
        return np.zeros((0, 3))
    top = max(float(pts[:, 2].max()), bottom + HELD_LIFT)
    ring = np.array([[margin, 0], [-margin, 0], [0, margin], [0, -margin]])
    xy = (pts[:, None, :2] + ring[None]).reshape(-1, 2)
    return np.vstack([np.column_stack([xy, np.full(len(xy), top)]),
                      np.column_stack([xy, np.full(len(xy), bottom)])])


def without_held(cells: ArrayLike, outline: ArrayLike, margin: float = 0.01
                 ) -> NDArray[np.float64]:
    """``cells`` (N, 3) [m] less those inside ``outline``'s convex hull grown by ``margin``
    [m] (the held object's own cells)."""
    from scipy.spatial import Delaunay, QhullError

    c = np.asarray(cells, float).reshape(-1, 3)
    hull = np.asarray(outline, float).reshape(-1, 3)
    if not len(c) or len(hull) < 4:
        return c
    centre = hull.mean(axis=0)
    grown = hull + margin * _unit(hull - centre)
    try:
        inside = Delaunay(grown).find_simplex(c) >= 0
    except QhullError:  # a flat outline: nothing to take out
        return c
    return c[~inside]


def aimed_at(pose: ArrayLike, centre: ArrayLike | None, max_shift: float = DROP_AIM_MAX
             ) -> NDArray[np.float64]:
    """The TCP pose (4, 4) ``pose`` moved horizontally so that a held object whose centre lies
    at ``centre`` (3,) in the TCP frame [m] hangs over the pose's point, by at most
    ``max_shift`` [m]; ``pose`` itself when ``centre`` is None. A pot held by its rim hangs
    10–13 cm beside the hand: released with the TCP over the drop point, it landed on the
    drop zone's edge or beyond."""
    T = np.array(pose, dtype=float)
    if centre is None:
        return T
    shift = -(T[:3, :3] @ np.asarray(centre, float))[:2]
    n = float(np.linalg.norm(shift))
    if n > max_shift:
        shift *= max_shift / n
    T[:2, 3] += shift
    return T


def _unit(v: NDArray[np.float64]) -> NDArray[np.float64]:
    n = np.linalg.norm(v, axis=1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


@dataclass(frozen=True, eq=False)
class CarryScene:
    """What an attempt's carry plans in: the capture's occupied cells and the known surfaces,
    and the held object's outline at the grasp.

    Attributes:
        kinematics_at: the arm with its hand opened to a given aperture [m].
        surfaces: known surfaces (floor, table).
        cells: (N, 3) occupied cell centres of the capture's map [m] (world).
        cube: their edge [m].
        outline: (K, 3) the held object (:func:`held_outline`) at the grasp [m] (world).
        grasp: (4, 4) T_world_tcp of the grasp [m].
    """

    kinematics_at: Callable[[float], Kinematics]
    surfaces: Sequence[SurfaceBox]
    cells: NDArray[np.float64]
    cube: float
    outline: NDArray[np.float64]
    grasp: NDArray[np.float64]

    def held_centre(self) -> NDArray[np.float64] | None:
        """(3,) the held object's centre in the TCP frame [m]: the middle of its outline's
        bounding box; None without an outline."""
        if not len(self.outline):
            return None
        T_inv = np.linalg.inv(self.grasp)
        local = self.outline @ T_inv[:3, :3].T + T_inv[:3, 3]
        return np.asarray(0.5 * (local.min(axis=0) + local.max(axis=0)), float)

    def world(self, aperture: float, grasped_at: ArrayLike, start: ArrayLike
              ) -> CollisionWorld:
        """The collision world with the hand at ``aperture`` [m] holding the object, for a
        carry from configuration ``start`` of an object grasped at configuration
        ``grasped_at`` [rad]. Taken out of it: the cells inside the held object at the grasp,
        and those the robot touches at the grasp and at ``start`` (it holds them, pushed them
        aside, or already stands there); robot pairs already touching at ``start`` are ignored
        (the arm is there already; until its model 0.1.1, ARMAR-III's upper arm and forearm
        overlapped at a strongly bent elbow). What the
        held object touches at ``start`` stays: a carry that would start inside a neighbour
        has no plan (taking those cells out too, the plans of ARMAR-III's seed-47 complex
        rounds dragged the object sideways through them: 15 of 64 collided)."""
        kin = self.kinematics_at(aperture)
        q0 = np.asarray(start, float)
        T_inv = np.linalg.inv(self.grasp)
        held = self.outline @ T_inv[:3, :3].T + T_inv[:3, 3] if len(self.outline) else None
        cells = off_robot(kin, without_held(self.cells, self.outline), q0, self.cube)
        world = CollisionWorld(kin, self.surfaces, cells, self.cube,
                               np.asarray(grasped_at, float), held=held)
        world.ignore_self_contacts(q0)
        return world


def tilt_within(kin: Kinematics, z_start: NDArray[np.float64], max_tilt: float
                ) -> Callable[[NDArray[np.float64]], bool]:
    """``q -> bool``: Z_TCP at q within ``max_tilt`` [rad] of ``z_start`` (3,)."""
    cos_max = float(np.cos(max_tilt))
    return lambda q: float(kin.fk(q)[:3, 2] @ z_start) >= cos_max


def path_free(world: CollisionWorld, path: NDArray[np.float64], step: float = 0.02) -> bool:
    """True when every configuration along the (K, n) joint path, every ``step`` [rad], is
    free in ``world`` (robot and held object)."""
    ok = lambda q: not world.in_collision(q)  # noqa: E731
    return all(straight_line_free(ok, a, b, step) for a, b in zip(path[:-1], path[1:],
                                                                   strict=True))


def plan_carry(world: CollisionWorld, start: ArrayLike, goals: Sequence[ArrayLike],
               max_tilt: float = np.radians(20.0), options: PlannerOptions | None = None
               ) -> NDArray[np.float64] | None:
    """(K, n) joint path from ``start`` to the first of ``goals`` it reaches, through free
    configurations whose hand tilts at most ``max_tilt`` [rad] from its tilt at ``start``;
    the time budget (``options.timeout``) is shared by the goals. None: no path."""
    kin = world.kinematics
    q0 = np.asarray(start, float)
    upright = tilt_within(kin, kin.fk(q0)[:3, 2], max_tilt)
    if world.in_collision(q0):
        return None
    ok = lambda q: upright(q) and not world.in_collision(q)  # noqa: E731
    options = options or PlannerOptions(timeout=1.0)
    free_goals = [np.asarray(g, float) for g in goals if ok(np.asarray(g, float))]
    for g in free_goals:
        share = dataclasses.replace(options, timeout=options.timeout / len(free_goals))
        plan = plan_path(ok, q0, g, kin.lower, kin.upper, share)
        if plan.success:
            return plan.path
    return None
