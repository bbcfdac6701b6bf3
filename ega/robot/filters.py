"""The filters of the paper's Table 1: region of interest → tool collision-free at both poses →
reachable (IK at the grasp and the approach pose, and along the straight approach between
them) → a collision-free path from the current configuration. The paper checks *reachable*
before the tool; the tool is rigid on the last joint, so its pose is the TCP's and needs no IK,
and checked first it spares the IK of every grasp whose hand would hit the scene (the same
grasps pass; a grasp that fails both is counted as a tool collision, not as unreachable).
Hypotheses are taken best first until ``max_accepted`` pass.

With an :class:`~ega.robot.occupancy.OccupancyMap` (the default planning world,
docs/planning-world.md)
two things are added to the paper's method: a *room* filter after the region of interest (the
virtual fingers' paths must be free, :mod:`ega.robot.clearance`), and the tool is checked against
the seen surfaces along the whole straight approach, the cells at its own contact edges exempt.
Without one, the planning world is the paper's: cubes at the reconstructed primitives.

Embodiment-agnostic: the arm comes as a :class:`~ega.robot.kinematics.Kinematics` per hand opening
(``kinematics_at(aperture)``, so the tool is checked opened as it will be), the region of interest
as a box.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ega.geometry.oppositions import Oppositions
from ega.primitives import PrimitiveSet
from ega.robot.clearance import has_room, own_contour_points
from ega.robot.collision import FLOOR, CollisionWorld, SurfaceBox
from ega.robot.kinematics import Kinematics
from ega.robot.occupancy import OccupancyMap
from ega.robot.planning import PlannerOptions, plan_path
from ega.timing import StageTimer

ACCEPTED, OUTSIDE_ROI, NO_ROOM, UNREACHABLE, TOOL_COLLISION, NO_PATH, NOT_EVALUATED = (
    "accepted", "outside_roi", "no_room", "unreachable", "tool_collision", "no_path",
    "not_evaluated")
ROOM_BATCH = 64
"""The room check runs on this many grasps (inside the region, in rank order) at a time, only
as far as the filters get: grasps after the accepted ones stay ``not evaluated``."""
VERDICTS = (ACCEPTED, OUTSIDE_ROI, NO_ROOM, TOOL_COLLISION, UNREACHABLE, NO_PATH, NOT_EVALUATED)
"""Every verdict, in the order the filters run."""


@dataclass(frozen=True)
class FilterParams:
    """Settings of the filter stage."""

    max_accepted: int = 5
    """Stop when this many hypotheses passed every filter."""
    approach_distance: float = 0.10
    """How far back along Z_TCP the approach pose lies [m] (the embodiment's value)."""
    cube: float = 0.01
    """Edge of the cubes standing for the reconstructed primitives [m]."""
    aperture_step: float = 0.005
    """Hand openings are rounded to this for the collision models (one model per step) [m]."""
    ik_attempts: int = 4
    """IK starts per pose at most: the seed, then restarts (``ik_restarts``); the filter only
    needs to know whether a pose is reachable, and an unreachable one costs every attempt."""
    ik_restarts: str = "sampled"
    """``"sampled"``: restart from the sampled configurations whose TCP is near the pose
    (:mod:`ega.robot.reach`), none when no sample is near: most unreachable poses cost one descent;
    ``"random"``: uniform random restarts."""
    planner: PlannerOptions = field(default_factory=PlannerOptions)
    straight_approach: bool = True
    """Reachable also means the straight approach (approach pose → grasp pose along Z_TCP)
    has an IK solution at every waypoint, as the executor moves it, and none of them is in
    self-collision; a hand whose wrist allows only a narrow window of orientations often
    reaches both poses but not the line between, and an arm beside a torso (ARMAR-III) can end
    it with the upper arm against the torso."""


@dataclass(frozen=True, eq=False)
class FilterResult:
    """The verdict on every hypothesis (input order) and what the accepted ones need.

    Attributes:
        verdict: (N,) one of :data:`VERDICTS`.
        q_approach, q_grasp: (N, n) IK solutions [rad], NaN where not computed.
        paths: accepted index → (K, n) joint path from the current to the approach configuration.
        accepted: indices of the accepted hypotheses, best first.
        timer: seconds per filter.
        occupancy: the planning world's occupancy map, when there was one (for the viewer).
    """

    verdict: NDArray[np.str_]
    q_approach: NDArray[np.float64]
    q_grasp: NDArray[np.float64]
    paths: dict[int, NDArray[np.float64]]
    accepted: list[int]
    timer: StageTimer
    occupancy: OccupancyMap | None = None

    @property
    def counts(self) -> dict[str, int]:
        """Table 1: how many hypotheses reached each filter and how many each rejected."""
        v = self.verdict
        counted = {name: int(np.sum(v == name)) for name in VERDICTS}
        return {"hypotheses": len(v), **counted}

    def funnel(self) -> str:
        """One line: how many hypotheses each filter rejected, in filter order."""
        c = self.counts
        parts = [f"{c['hypotheses']} hypotheses"] + [
            f"{c[name]} {name.replace('_', ' ')}" for name in VERDICTS
            if name != ACCEPTED and c[name]] + [f"{c[ACCEPTED]} accepted"]
        return ", ".join(parts)


def approach_pose(tcp: NDArray, distance: float) -> NDArray[np.float64]:
    """The pose ``distance`` back along Z_TCP from ``tcp`` (4×4) [m]."""
    back = np.eye(4)
    back[2, 3] = -distance
    return np.asarray(tcp, float) @ back


def in_box(points: NDArray, box: NDArray) -> NDArray[np.bool_]:
    """(N,) points inside the axis-aligned box [[min], [max]] [m]."""
    box = np.asarray(box, float)
    return np.all((points >= box[0]) & (points <= box[1]), axis=1)


class GraspFilter:
    """Runs the four filters for one capture (the collision worlds hold its primitives).

    Args:
        kinematics_at: the arm with its hand opened to a given aperture [m].
        workspace: region of interest [[x_min, y_min, z_min], [x_max, y_max, z_max]] [m].
        points: (N, 3) reconstructed primitive positions [m].
        surfaces: known surfaces (floor, table).
        params: filter settings.
    """

    def __init__(self, kinematics_at: Callable[[float], Kinematics], workspace: ArrayLike,
                 points: ArrayLike, surfaces: Sequence[SurfaceBox] = (FLOOR,),
                 params: FilterParams | None = None, reference: ArrayLike | None = None,
                 occupancy: OccupancyMap | None = None, primitives: PrimitiveSet | None = None,
                 grasp_depth: float = 0.0, contact_radius: float = 0.01) -> None:
        self.kinematics_at = kinematics_at
        self.workspace = np.asarray(workspace, float)
        self.points = np.asarray(points, float).reshape(-1, 3)
        self.surfaces = tuple(surfaces)
        self.params = params or FilterParams()
        self.reference = reference
        self.occupancy = occupancy
        self.primitives = primitives
        self.grasp_depth = float(grasp_depth)
        self.contact_radius = float(contact_radius)
        if occupancy is not None:
            self._cells, self._cube = occupancy.occupied_centres(), occupancy.resolution
        else:
            self._cells, self._cube = self.points, self.params.cube
        self._worlds: dict[float, CollisionWorld] = {}

    @property
    def cells(self) -> NDArray[np.float64]:
        """(N, 3) the occupied cell centres (or primitive positions) of the planning world [m]."""
        return self._cells

    @property
    def cube(self) -> float:
        """Edge of the planning world's cells [m]."""
        return self._cube

    def world(self, aperture: float) -> CollisionWorld:
        """The collision world with the hand opened to ``aperture`` (rounded, cached)."""
        step = self.params.aperture_step
        key = round(round(aperture / step) * step, 6)
        if key not in self._worlds:
            like = next(iter(self._worlds.values()), None)
            self._worlds[key] = CollisionWorld(self.kinematics_at(key), self.surfaces,
                                               self._cells, self._cube, self.reference,
                                               like=like)
        return self._worlds[key]

    def run(self, grasps: Oppositions, order: ArrayLike, q_current: ArrayLike) -> FilterResult:
        """Filter ``grasps`` in ``order`` (best first) from configuration ``q_current``."""
        timer = StageTimer()
        n = len(grasps)
        q_current = np.asarray(q_current, float)
        dof = len(q_current)
        verdict = np.full(n, NOT_EVALUATED, dtype=object)
        q_app = np.full((n, dof), np.nan)
        q_grasp = np.full((n, dof), np.nan)
        paths: dict[int, NDArray] = {}
        accepted: list[int] = []
        with timer.stage("roi"):
            inside = in_box(grasps.position, self.workspace)
        room = np.ones(n, dtype=bool)
        seen = self.occupancy is not None and self.primitives is not None
        order = np.asarray(order, dtype=np.int64)
        queue = order[inside[order]]  # the room check, in order, a batch at a time
        checked = 0
        for k in order:
            if len(accepted) >= self.params.max_accepted:
                break
            if not inside[k]:
                verdict[k] = OUTSIDE_ROI
                continue
            if seen and checked < len(queue) and k == queue[checked]:
                if checked % ROOM_BATCH == 0:
                    assert self.occupancy is not None and self.primitives is not None  # seen
                    with timer.stage("room"):
                        batch = queue[checked:checked + ROOM_BATCH]
                        room[batch] = has_room(grasps.take(batch), self.occupancy,
                                               self.primitives, self.grasp_depth,
                                               self.contact_radius)
                checked += 1
            if not room[k]:
                verdict[k] = NO_ROOM
                continue
            world = self.world(float(grasps.aperture[k]))
            kin = world.kinematics
            T = grasps.tcp[k]
            A = approach_pose(T, self.params.approach_distance)
            with timer.stage("tool_collision"):  # the tool's pose is the TCP's: no IK needed
                if seen:
                    assert self.primitives is not None
                    own = own_contour_points(grasps, int(k), self.primitives)
                    hit = world.tool_in_collision_at(T, own, self.contact_radius,
                                                     sweep=self.params.approach_distance)
                else:
                    hit = world.tool_in_collision_at(A) or world.tool_in_collision_at(T)
            if hit:
                verdict[k] = TOOL_COLLISION
                continue
            with timer.stage("reachable"):
                tries, how = self.params.ik_attempts, self.params.ik_restarts
                first = kin.ik(A, seed=q_current, max_attempts=tries, restarts=how)
                second = (kin.ik(T, seed=first.q, max_attempts=tries, restarts=how)
                          if first.success else first)
                q_end = second.q if second.success else None
                if q_end is not None and self.params.straight_approach:
                    q_end = _straight_end(kin, first.q, T)
            if q_end is None:
                verdict[k] = UNREACHABLE
                continue
            q_app[k], q_grasp[k] = first.q, q_end
            with timer.stage("path"):
                plan = plan_path(_collision_free(world), q_current, first.q,
                                 kin.lower, kin.upper, self.params.planner)
            if not plan.success:
                verdict[k] = NO_PATH
                continue
            verdict[k] = ACCEPTED
            paths[int(k)] = plan.path  # type: ignore[assignment]
            accepted.append(int(k))
        return FilterResult(verdict.astype(str), q_app, q_grasp, paths, accepted, timer,
                            self.occupancy)


def _collision_free(world: CollisionWorld) -> Callable[[NDArray], bool]:
    """The validity test of a path in ``world``: True where the robot hits nothing."""
    return lambda q: not world.in_collision(q)


def _straight_end(kin: Kinematics, q_approach: NDArray, T: NDArray) -> NDArray | None:
    """The grasp configuration at the end of the straight approach from ``q_approach`` to the
    TCP pose ``T`` (IK per waypoint, as executed), or None when a waypoint has none or the
    approach puts the robot in self-collision (the executor refuses such a path)."""
    from ega.robot.trajectory import cartesian_path, path_self_collides

    path = cartesian_path(kin, q_approach, T)
    if path is None or path_self_collides(kin, path):
        return None
    return path[-1]
