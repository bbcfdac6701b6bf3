"""Execute one grasp in MuJoCo and sense its outcome from the hand (paper §5.2, DESIGN §7).

Sequence: (joint path to) the approach pose, T_tcp·translate(0, 0, −approach_distance), with
the hand preshaped → straight approach along Z_TCP (Cartesian, IK per waypoint) → close (open
for EGA 2) with the hand's constant force → lift → hold → carry to the drop zone → release →
home. A sensed collision stops the arm, backs off along −Z_TCP and goes home. Nothing physical
raises out of :meth:`GraspExecutor.execute`: no IK solution, a diverging simulation (the world
is put back to the state at the start of the attempt) or an object knocked away all end as an
:class:`~ega.execution.outcome.AttemptResult` with a reason.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ega.execution.ftmonitor import DEFAULT_THRESHOLDS, CollisionThresholds, FTMonitor
from ega.execution.known_grasps import rot_z
from ega.execution.motion import Diverged, MotionRunner, StepStats, get_state, set_state
from ega.execution.outcome import AttemptResult, GroundTruth, Outcome, sensed_after_close
from ega.execution.robot import SimRobot
from ega.execution.truth import TruthTracker
from ega.geometry.oppositions import OPEN
from ega.robot.carry import CarryScene, aimed_at, path_free, plan_carry, tilt_within
from ega.robot.collision import CollisionWorld
from ega.robot.planning import PlannerOptions
from ega.robot.trajectory import (
    MotionLimits,
    cartesian_path,
    path_self_collides,
    time_parameterise,
)


@dataclass(frozen=True)
class ExecutionConfig:
    """Tuning of an attempt.

    Attributes:
        motion: speed and acceleration limits of the arm.
        thresholds: F/T collision thresholds; None: the embodiment's
            (``SimulationInterface.ft_thresholds``), else :data:`DEFAULT_THRESHOLDS`.
        lift_height: how far the TCP rises after closing [m] (60 % or 40 % of it when the
            arm cannot rise that far in a straight line; all of it in joint space where only
            another configuration gets there, :meth:`GraspExecutor._bent_rise`).
        hold_time: how long the object is held still before the aperture is read again [s].
        settle_time: longest wait for the arm to stop after a motion [s].
        carry: carry the object to the drop zone and release it there.
        carry_rise: the carry goes up, across and down: the TCP crosses over at least this
            height above the drop pose [m], and, given the attempt's ``crossing`` height (what
            the capture saw), high enough that what hangs below the hand clears it. Where the
            arm cannot rise that far, the highest crossing it can follow is taken; a straight
            line where it cannot follow the three legs at all.
        back_off: distance backed off along −Z_TCP after a collision [m] (default: the
            embodiment's approach distance).
    """

    motion: MotionLimits = field(default_factory=MotionLimits)
    thresholds: CollisionThresholds | None = None
    lift_height: float = 0.10
    hold_time: float = 0.5
    settle_time: float = 0.3
    carry: bool = True
    carry_rise: float = 0.10
    back_off: float | None = None


def thresholds_for(robot: SimRobot, config: ExecutionConfig) -> CollisionThresholds:
    """The F/T thresholds an attempt uses: ``config``'s, else the embodiment's, else
    :data:`DEFAULT_THRESHOLDS` (calibrated on the reference arm)."""
    if config.thresholds is not None:
        return config.thresholds
    return robot.interface.ft_thresholds or DEFAULT_THRESHOLDS


CARRY_APERTURE_STEP = 0.005
"""The carry's planning world holds the hand at the sensed aperture rounded to this [m]."""
CARRY_PLANNER = PlannerOptions(timeout=2.0, resolution=0.002, simplify_time=0.3, waypoints=40)
"""RRT-Connect settings of a carry planned around the seen scene (checked every ~0.02 rad:
the held object passes its neighbours closer than an approach does)."""

CARRY_MAX_TILT = float(np.radians(20.0))
"""A planned carry keeps Z_TCP within this of its direction after the lift [rad]."""
CARRY_GOALS = 4
"""Goal configurations over the drop zone a planned carry tries."""
CARRY_GOAL_OFFSETS = tuple(np.array(o) for o in ((0.0, 0.0, 0.0), (0.0, 0.0, 0.05),
                                                  (0.05, 0.0, 0.0), (-0.05, 0.0, 0.0),
                                                  (0.0, 0.05, 0.0), (0.0, -0.05, 0.0)))
"""Offsets [m] from the drop pose a planned carry may end at (first that works)."""

CROSSING_STEP = 0.03
"""Step [m] between the crossing heights a carry tries, from the highest it reaches down."""


def crossing_stops(heights: NDArray[np.float64], most: int = 8) -> list[int]:
    """Waypoints of a rise to cross over from, highest first [indices into ``heights``, the
    TCP heights along the rise, m]: the top, then one every :data:`CROSSING_STEP` lower (at
    most ``most``; the start, not risen at all, last)."""
    stops = [len(heights) - 1]
    for i in range(len(heights) - 2, -1, -1):
        if heights[stops[-1]] - heights[i] >= CROSSING_STEP - 1e-9:
            stops.append(i)
    if stops[-1] != 0:
        stops.append(0)
    return stops[:most - 1] + [0] if len(stops) > most else stops


RISE_DRIFT = 0.03
"""Farthest the TCP may stray from the vertical [m] on a rise in joint space."""
RISE_TURNS = tuple(np.radians([0.0, 45.0, -45.0, 90.0, -90.0]))
"""Turns of the grasp's orientation about the vertical a carry's rise tries [rad]."""


def _yawed(T: NDArray[np.float64], angle: float) -> NDArray[np.float64]:
    """``T`` turned about the world's vertical through its origin by ``angle`` [rad]."""
    out = T.copy()
    out[:3, :3] = rot_z(angle) @ T[:3, :3]
    return out


def _posed(where: NDArray[np.float64], turned_as: NDArray[np.float64],
           height: float | None = None) -> NDArray[np.float64]:
    """The pose at ``where``'s position (at ``height`` [m] when given) with ``turned_as``'s
    orientation."""
    T = where.copy()
    T[:3, :3] = turned_as[:3, :3]
    if height is not None:
        T[2, 3] = height
    return T


def crossing_height(tcp: NDArray[np.float64], seen: NDArray[np.float64], support: float,
                    clearance: float = 0.03) -> float | None:
    """Lowest TCP height [m] at which an object grasped at ``tcp`` crosses over the scene.

    The object stood on the ``support`` (its top height [m]) below the grasp, so it hangs at
    most ``tcp``'s height above it below the TCP; its lowest point must pass ``clearance``
    [m] above the highest of the ``seen`` (N, 3) points (the 99.5th percentile, so a stray
    stereo point does not send the arm up). None without seen points."""
    pts = np.asarray(seen, float).reshape(-1, 3)
    z = pts[np.isfinite(pts[:, 2]), 2]
    if z.size == 0:
        return None
    hang = max(float(tcp[2, 3]) - float(support), 0.0)
    return float(np.percentile(z, 99.5)) + hang + clearance


class _Collision(Exception):
    pass


class _Abort(Exception):
    pass


class GraspExecutor:
    """Executes grasps of one robot in its world; see the module docstring."""

    def __init__(self, robot: SimRobot, config: ExecutionConfig | None = None) -> None:
        self.robot = robot
        config = config or ExecutionConfig()
        self.thresholds = thresholds_for(robot, config)
        self.config = dataclasses.replace(config, thresholds=self.thresholds)
        self.kin = robot.embodiment.kinematics
        self.monitor = FTMonitor(robot, self.thresholds)
        self.runner = MotionRunner(robot, self.monitor)
        self.speeds = np.asarray(robot.embodiment.joint_speeds, float)
        self._truth: TruthTracker | None = None
        self._sense = 1
        self._q_grasp = np.asarray(robot.embodiment.home, float)
        self._notes: list[str] = []
        self._held_centre: NDArray[np.float64] | None = None

    # --- public ----------------------------------------------------------------------------

    def execute(self, tcp: NDArray[np.float64], aperture: float, sense: int = 1,
                path: NDArray[np.float64] | None = None, crossing: float | None = None,
                carry: CarryScene | None = None) -> AttemptResult:
        """One attempt at grasp ``tcp`` (4×4 T_world_tcp [m]) with initial ``aperture`` [m];
        ``sense`` 1 closes, −1 (EGA 2) opens; ``path``: optional (K, n) joint path from the
        current configuration to the approach pose (a planner's), else a straight line in
        joint space; ``crossing``: lowest TCP height [m] at which the held object clears the
        seen scene on its way to the drop zone (:func:`crossing_height`), None: only
        ``carry_rise`` above the drop pose; ``carry``: the capture's planning world and the
        held object's outline: where the straight legs would take the object through the seen
        scene, the carry is planned around it (:mod:`ega.robot.carry`)."""
        w = self.robot.world
        state0 = get_state(w.model, w.data)
        truth = TruthTracker(self.robot)
        self._truth, self._sense = truth, int(sense)
        self._notes = []
        self._held_centre = None
        self.runner.sampler = truth.sample
        self.monitor.payload_mass, self.monitor.payload_com = 0.0, np.zeros(3)
        self.monitor.reset_filter()
        self.runner.rebase_warnings()
        res = AttemptResult(Outcome.ABORTED, GroundTruth())
        res.apertures["start"] = self.robot.aperture()
        try:
            self._attempt(np.asarray(tcp, float), float(aperture), int(sense), path, res, truth,
                          crossing, carry)
        except _Abort as exc:
            res.label, res.reason = Outcome.ABORTED, str(exc)
            self._safe_home(res, truth)
        except Diverged as exc:
            set_state(w.model, w.data, state0)
            self.runner.rebase_warnings()
            res.label = Outcome.ABORTED
            res.reason = f"simulation diverged in phase {res.phase!r} ({exc}); world reset"
            return res
        res.ground_truth = truth.result()
        return res

    # --- the sequence ----------------------------------------------------------------------

    def _attempt(self, tcp: NDArray, aperture: float, sense: int, path: NDArray | None,
                 res: AttemptResult, truth: TruthTracker, crossing: float | None,
                 scene: CarryScene | None) -> None:
        r, cfg, hand = self.robot, self.config, self.robot.interface.hand
        d_app = r.embodiment.capabilities.approach_distance
        approach = tcp @ _translate(0.0, 0.0, -d_app)
        res.phase = "plan"
        q_now = r.q
        joint_path = self._path_to(approach, q_now, path)
        straight = cartesian_path(self.kin, joint_path[-1], tcp, cfg.motion)
        if straight is None:
            raise _Abort("no IK solution along the straight approach")
        if path_self_collides(self.kin, joint_path) or path_self_collides(self.kin, straight):
            raise _Abort("the path to the grasp puts the robot in self-collision")
        r.command_hand(hand.preshape(aperture))
        closing = sense != OPEN
        limit = hand.closed_aperture if closing else hand.open_aperture
        try:
            self._move("to_approach", joint_path, res, monitor="free",
                       wait_hand=hand.close_time)
            res.apertures["preshape"] = r.aperture()
            self._move("approach", straight, res, monitor="free")
            res.phase = "close"
            r.command_hand(hand.close_ctrl if closing else hand.open_ctrl)
            self._record("close", self.runner.run(None, hand.close_time, hand_still=True), res)
            a = r.aperture()
            res.apertures["closed"] = a
            self._q_grasp = r.q.copy()
            truth.after_close()
            if not sensed_after_close(a, limit, hand.tolerance):
                res.label = Outcome.UNSUCCESSFUL
                res.reason = (f"aperture {a * 1e3:.1f} mm at the "
                              f"{'closed' if closing else 'open'} limit after "
                              f"{'closing' if closing else 'opening'}")
                self._release_and_home(res, truth, tcp_retreat=d_app)
                return
            truth.start_lift()
            lift = None
            for h in (cfg.lift_height, 0.6 * cfg.lift_height, 0.4 * cfg.lift_height):
                up = r.tcp_pose()
                up[2, 3] += h  # less when a joint limit is in the way
                lift = cartesian_path(self.kin, r.q, up, cfg.motion)
                if lift is not None:
                    break
            if lift is None:  # another configuration up there (an arm beside a torso)
                up = r.tcp_pose()
                up[2, 3] += cfg.lift_height
                lift = self._bent_rise(r.q, up)
            if lift is None:
                raise _Abort("no IK solution for the lift")
            self._move("lift", lift, res, monitor="lift")
            res.apertures["lifted"] = r.aperture()
            res.phase = "hold"
            stats = self.runner.run(None, cfg.hold_time, monitor="lift",
                                    sample_last=min(0.2, cfg.hold_time))
            self._record("hold", stats, res)
            if stats.collided:
                raise _Collision(stats)
            if abs(r.aperture() - res.apertures["lifted"]) > hand.tolerance:
                # the fingers are still moving (the object slipped out): wait for them
                wait = self.runner.run(None, hand.close_time, monitor="lift", hand_still=True)
                self._record("hold", wait, res)
                if wait.collided:
                    raise _Collision(wait)
            a = r.aperture()
            res.apertures["held"] = a
            truth.end_hold()
            if not sensed_after_close(a, limit, hand.tolerance):
                res.label = Outcome.UNSTABLE
                res.reason = (f"aperture {res.apertures['closed'] * 1e3:.1f} mm after "
                              f"{'closing' if closing else 'opening'}, {a * 1e3:.1f} mm "
                              "(at the limit) after lifting")
                self._release_and_home(res, truth, tcp_retreat=0.0)
                return
            self.monitor.estimate_payload(stats.samples)
            res.label = Outcome.SUCCESSFUL
            res.reason = (f"aperture {res.apertures['closed'] * 1e3:.1f} mm after "
                          f"{'closing' if closing else 'opening'}, {a * 1e3:.1f} mm after "
                          f"lifting; payload ≈ {self.monitor.payload_mass:.2f} kg")
            if cfg.carry:
                self.runner.payload = truth.carried_geoms()
                try:
                    self._carry(res, crossing, scene)
                finally:
                    self.runner.payload = None
            self._release_and_home(res, truth, tcp_retreat=0.0, released_key="released")
        except _Collision as exc:
            res.label = Outcome.COLLISION
            f, t = res.ft_residual_max.get(res.phase, (0.0, 0.0))
            lf, lt = exc.args[0].limits if exc.args else (self.thresholds.force,
                                                           self.thresholds.torque)
            res.reason = (f"F/T residual {f:.1f} N / {t:.2f} N·m, thresholds {lf:.1f} N / "
                          f"{lt:.2f} N·m, in phase {res.phase!r}; backed off and went home"
                          + "".join(f"; {n}" for n in self._notes))
            self._back_off(res, truth)

    def _carry(self, res: AttemptResult, crossing: float | None,
               scene: CarryScene | None) -> None:
        r = self.robot
        goal = r.interface.drop_tcp.copy()
        here = self.kin.fk(r.q)
        if r.embodiment.capabilities.symmetric and \
                float(here[:3, 0] @ goal[:3, 0]) < 0:  # X and −X are the same grasp
            goal[:3, :2] *= -1.0
        self._held_centre = scene.held_centre() if scene is not None else None
        rises = self._rises(r.q, here, goal, crossing)
        legs = self._over_the_top(r.q, goal, rises)
        planned = None
        if scene is not None:
            t0 = time.perf_counter()
            aperture = round(r.aperture() / CARRY_APERTURE_STEP) * CARRY_APERTURE_STEP
            world = scene.world(aperture, grasped_at=self._q_grasp, start=r.q)
            if legs is None or not path_free(world, legs[0]):
                # from the top of the highest straight rise: clear of what it stood among
                rise = max(rises, key=lambda p: float(self.kin.fk(p[-1])[2, 3]))
                top = scene.world(aperture, grasped_at=self._q_grasp, start=rise[-1])
                planned = self._planned_carry(top, rise[-1], goal) \
                    if path_free(top, rise) else None
                if planned is not None:
                    planned = np.vstack([rise, planned[1:]])
                    self._note(res, "carried along a path planned around the seen scene")
                else:
                    self._note(res, "no carry found clear of the seen scene")
            res.wall["carry_plan"] = time.perf_counter() - t0
        if planned is not None:
            self._move("carry", planned, res, monitor="held")
            return
        if legs is not None:
            self._move("carry", legs[0], res, monitor="held")
            try:
                self._move("lower", legs[1], res, monitor="held")
            except _Collision:  # it touched what already lies in the drop zone: put down
                r.command_arm(r.q)
                self._note(res, "set down on what already lies in the drop zone")
            return
        self._note(res, "carried in a straight line (no crossing over the top)")
        goal = self._drop_posed(goal, goal)
        path = cartesian_path(self.kin, r.q, goal, self.config.motion)
        if path is None:
            ik = self.kin.ik(goal, seed=r.q)
            if not ik.success:
                self._note(res, "no IK solution for the drop pose, released in place")
                return
            path = np.vstack([r.q, ik.q])
        self._move("carry", path, res, monitor="held")

    def _drop_posed(self, goal: NDArray[np.float64], turned_as: NDArray[np.float64],
                    height: float | None = None) -> NDArray[np.float64]:
        """:func:`_posed` for a pose over the drop zone, moved so that the held object's centre
        (from what the capture saw of it, :meth:`ega.robot.carry.CarryScene.held_centre`), not the
        TCP, lies over the drop point (:func:`ega.robot.carry.aimed_at`)."""
        return aimed_at(_posed(goal, turned_as, height), self._held_centre)

    def _note(self, res: AttemptResult, text: str) -> None:
        """Add ``text`` to the attempt's reason (kept after a collision: how it carried)."""
        self._notes.append(text)
        res.reason += ("; " if res.reason else "") + text

    def _rises(self, q: NDArray[np.float64], here: NDArray[np.float64],
               goal: NDArray[np.float64], crossing: float | None) -> list[NDArray[np.float64]]:
        """Joint waypoints of straight rises from ``q`` (TCP ``here``) towards the wanted
        crossing height (``carry_rise`` above the drop pose ``goal``, and ``crossing``), as far
        as the arm gets, with the grasp's orientation turned about the vertical by each of
        :data:`RISE_TURNS`, then the drop's, until one gets there."""
        wanted = max(float(here[2, 3]), float(goal[2, 3]) + self.config.carry_rise,
                     -np.inf if crossing is None else crossing)
        q0 = np.asarray(q, float)
        rises = []
        for turned in [*(_yawed(here, a) for a in RISE_TURNS), goal]:
            rising = cartesian_path(self.kin, q0, _posed(here, turned, wanted),
                                    self.config.motion, partial=True)
            assert rising is not None
            rises.append(rising)
            if self.kin.fk(rising[-1])[2, 3] >= wanted - 1e-3:
                break
        return rises

    def _over_the_top(self, q: NDArray[np.float64], goal: NDArray[np.float64],
                      rises: list[NDArray[np.float64]]
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
        """Joint waypoints up and across at the crossing height, then down to ``goal`` (the
        second array, a phase of its own: touching the heap in the drop zone there is setting
        down, not a collision); None if no crossing works.

        The hand rises along one of the ``rises`` (:meth:`_rises`; the held object hangs the
        same whichever way the hand turns about the vertical). From the highest it crosses
        over and lowers in straight lines, turning to the drop orientation or keeping its own
        (the drop zone does not care); or from
        :data:`CROSSING_STEP` lower, and so on. (Legs in joint space, :meth:`_bent_rise`, where
        a straight line cannot go, crossed higher but lost more held objects on the way:
        ARMAR-III, complex-1…5 seed 41, 20 rounds, 64 of 132 successful grasps reached the drop
        zone against 88 of 152.)"""
        if self.config.carry_rise <= 0:
            return None
        q0 = np.asarray(q, float)
        motion = self.config.motion
        tops = [np.array([self.kin.fk(qk)[2, 3] for qk in r]) for r in rises]
        for k in np.argsort([-t[-1] for t in tops], kind="stable"):
            rising, heights = rises[k], tops[k]
            for i in crossing_stops(heights):
                top = float(heights[i])
                for crossing_as in (goal, self.kin.fk(rising[i])):
                    over = self._drop_posed(goal, crossing_as, top)
                    across = cartesian_path(self.kin, rising[i], over, motion)
                    if across is None:
                        continue
                    lowered = self._drop_posed(goal, self.kin.fk(across[-1]))
                    down = cartesian_path(self.kin, across[-1], lowered, motion)
                    if down is not None:
                        return np.vstack([q0[None], rising[1:i + 1], across[1:]]), down
        return None

    def _planned_carry(self, world: CollisionWorld, q: NDArray[np.float64],
                       goal: NDArray[np.float64]) -> NDArray[np.float64] | None:
        """A joint path (RRT-Connect, :func:`ega.robot.carry.plan_carry`) from ``q`` to a pose over
        the drop zone, with robot and held object free of ``world`` and the hand kept upright;
        None: none within the time budget. The drop zone does not care how the object arrives:
        the goals are the drop pose and poses :data:`CARRY_GOAL_OFFSETS` from it, with the
        hand's orientation now or the drop's, turned about the vertical by one of
        :data:`RISE_TURNS` (at most :data:`CARRY_GOALS` of them, each free and upright)."""
        kin = world.kinematics
        here = kin.fk(q)
        upright = tilt_within(kin, here[:3, 2], CARRY_MAX_TILT)
        goals: list[NDArray[np.float64]] = []
        for turned_as in (here, goal):
            for angle in RISE_TURNS:
                for offset in CARRY_GOAL_OFFSETS:
                    T = self._drop_posed(goal, _yawed(turned_as, float(angle)))
                    T[:3, 3] += offset
                    ik = kin.ik(T, seed=q, max_attempts=1)
                    if ik.success and upright(ik.q) and not world.in_collision(ik.q):
                        goals.append(ik.q)
                        break  # one position per orientation
                if len(goals) >= CARRY_GOALS:
                    break
            if len(goals) >= CARRY_GOALS:
                break
        if not goals:
            return None
        return plan_carry(world, q, goals, max_tilt=CARRY_MAX_TILT, options=CARRY_PLANNER)

    def _bent_rise(self, q: NDArray[np.float64], target: NDArray[np.float64]
                   ) -> NDArray[np.float64] | None:
        """Joint waypoints from ``q`` up to an IK solution of ``target`` turned about the
        vertical (every 30°, the least turn first), for an arm that cannot rise in a straight
        line from its configuration but can get there in another one: accepted when, along the
        joint-space line, the TCP never goes down and strays at most :data:`RISE_DRIFT` from the
        vertical; None if no turn is accepted."""
        jump = 0.5 * self.config.motion.max_joint_jump
        for angle in sorted(np.radians(np.arange(-180.0, 180.0, 30.0)), key=abs):
            ik = self.kin.ik(_yawed(target, float(angle)), seed=q, max_attempts=3)
            if not ik.success:
                continue
            n = max(int(np.ceil(np.abs(ik.q - q).max() / jump)), 1)
            path = q + (ik.q - q) * np.linspace(0.0, 1.0, n + 1)[:, None]
            tcp = np.array([self.kin.fk(qk)[:3, 3] for qk in path])
            drift = float(np.linalg.norm(tcp[:, :2] - tcp[0, :2], axis=1).max())
            if np.all(np.diff(tcp[:, 2]) > -1e-3) and drift <= RISE_DRIFT:
                return path
        return None

    def _release_and_home(self, res: AttemptResult, truth: TruthTracker, tcp_retreat: float,
                          released_key: str | None = None) -> None:
        r, hand = self.robot, self.robot.interface.hand
        res.phase = "release"
        r.command_hand(hand.preshape(hand.closed_aperture) if self._sense == OPEN
                       else hand.open_ctrl)
        self._record("release", self.runner.run(None, hand.close_time, hand_still=True), res)
        if released_key:
            res.apertures[released_key] = r.aperture()
        if tcp_retreat > 0:
            self._retreat(tcp_retreat, res)
        self._home(res)
        truth.end()

    def _back_off(self, res: AttemptResult, truth: TruthTracker) -> None:
        r, hand = self.robot, self.robot.interface.hand
        r.command_arm(r.q)
        r.command_hand(hand.preshape(res.apertures.get("preshape", hand.open_aperture)))
        self._record("stop", self.runner.run(None, 0.2), res)
        dist = self.config.back_off
        self._retreat(r.embodiment.capabilities.approach_distance if dist is None else dist, res)
        self._home(res)
        truth.end()

    def _retreat(self, distance: float, res: AttemptResult) -> None:
        r = self.robot
        T = self.kin.fk(r.q) @ _translate(0.0, 0.0, -distance)
        back = cartesian_path(self.kin, r.q, T, self.config.motion)
        if back is not None:
            self._move("back_off", back, res, monitor=None)

    def _home(self, res: AttemptResult) -> None:
        r = self.robot
        self._move("home", np.vstack([r.q, r.embodiment.home]), res, monitor=None)

    def _safe_home(self, res: AttemptResult, truth: TruthTracker) -> None:
        """After an abort: let go of whatever the hand holds (if it closed), go home."""
        r, hand = self.robot, self.robot.interface.hand
        if "closed" in res.apertures:
            r.command_hand(hand.preshape(res.apertures.get("preshape", hand.open_aperture)))
            self._record("release", self.runner.run(None, hand.close_time, hand_still=True),
                         res)
        self._home(res)
        truth.end()

    # --- helpers ---------------------------------------------------------------------------

    def _path_to(self, approach: NDArray, q_now: NDArray, path: NDArray | None) -> NDArray:
        """Joint waypoints from ``q_now`` to a configuration at ``approach``: the given path
        (its last waypoint taken as the approach configuration when its TCP is there), else a
        straight line in joint space to the IK solution nearest ``q_now``."""
        if path is not None:
            P = np.atleast_2d(np.asarray(path, float))
            if np.abs(P[0] - q_now).max() > 1e-3:
                P = np.vstack([q_now, P])
            T = self.kin.fk(P[-1])
            c = (np.trace(T[:3, :3].T @ approach[:3, :3]) - 1.0) / 2.0
            if np.linalg.norm(T[:3, 3] - approach[:3, 3]) < 1e-3 and c > np.cos(0.01):
                return P
            seed = P[-1]
        else:
            P, seed = np.atleast_2d(q_now), q_now
        ik = self.kin.ik(approach, seed=seed)
        if not ik.success:
            raise _Abort(f"no IK solution for the approach pose "
                         f"(error {ik.position_error * 1e3:.1f} mm)")
        return np.vstack([P, ik.q])

    def _move(self, phase: str, waypoints: NDArray, res: AttemptResult, *,
              monitor: str | None, wait_hand: float = 0.0) -> StepStats:
        res.phase = phase
        timed = time_parameterise(waypoints, self.speeds, self.config.motion)
        settle = max(self.config.settle_time, wait_hand - timed.duration)
        stats = self.runner.run(timed, monitor=monitor, settle=settle,
                                until_still=wait_hand <= 0.0)
        self._record(phase, stats, res)
        if stats.collided:
            raise _Collision(stats)
        return stats

    def _record(self, phase: str, stats: StepStats, res: AttemptResult) -> None:
        res.timings[phase] = res.timings.get(phase, 0.0) + stats.sim_time
        res.wall[phase] = res.wall.get(phase, 0.0) + stats.wall_time
        res.speed_ratio = max(res.speed_ratio, stats.speed_ratio)
        if stats.residual_max != (0.0, 0.0):
            old = res.ft_residual_max.get(phase, (0.0, 0.0))
            res.ft_residual_max[phase] = (max(old[0], stats.residual_max[0]),
                                          max(old[1], stats.residual_max[1]))
        if self._truth is not None:
            self._truth.add(phase, stats)


def _translate(x: float, y: float, z: float) -> NDArray[np.float64]:
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T
