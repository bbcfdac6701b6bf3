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
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ega.execution.ftmonitor import DEFAULT_THRESHOLDS, CollisionThresholds, FTMonitor
from ega.execution.motion import Diverged, MotionRunner, StepStats, get_state, set_state
from ega.execution.outcome import AttemptResult, GroundTruth, Outcome, sensed_after_close
from ega.execution.robot import SimRobot
from ega.execution.trajectory import (
    MotionLimits,
    cartesian_path,
    path_self_collides,
    time_parameterise,
)
from ega.execution.truth import TruthTracker
from ega.geometry.oppositions import OPEN


@dataclass(frozen=True)
class ExecutionConfig:
    """Tuning of an attempt.

    Attributes:
        motion: speed and acceleration limits of the arm.
        thresholds: F/T collision thresholds; None: the embodiment's
            (``SimulationInterface.ft_thresholds``), else :data:`DEFAULT_THRESHOLDS`.
        lift_height: how far the TCP rises after closing [m] (60 % or 40 % of it when the
            arm cannot rise that far in a straight line).
        hold_time: how long the object is held still before the aperture is read again [s].
        settle_time: longest wait for the arm to stop after a motion [s].
        carry: carry the object to the drop zone and release it there.
        carry_rise: the carry goes up, across and down: the TCP crosses over at this height
            above the drop pose [m], so what hangs below the hand (a pot held by its rim
            hangs 8 cm) clears the objects still on the table. A straight line is used where
            the arm cannot follow those three legs.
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

    # --- public ----------------------------------------------------------------------------

    def execute(self, tcp: NDArray[np.float64], aperture: float, sense: int = 1,
                path: NDArray[np.float64] | None = None) -> AttemptResult:
        """One attempt at grasp ``tcp`` (4×4 T_world_tcp [m]) with initial ``aperture`` [m];
        ``sense`` 1 closes, −1 (EGA 2) opens; ``path``: optional (K, n) joint path from the
        current configuration to the approach pose (a planner's), else a straight line in
        joint space."""
        w = self.robot.world
        state0 = get_state(w.model, w.data)
        truth = TruthTracker(self.robot)
        self._truth, self._sense = truth, int(sense)
        self.runner.sampler = truth.sample
        self.monitor.payload_mass, self.monitor.payload_com = 0.0, np.zeros(3)
        self.monitor.reset_filter()
        self.runner.rebase_warnings()
        res = AttemptResult(Outcome.ABORTED, GroundTruth())
        res.apertures["start"] = self.robot.aperture()
        try:
            self._attempt(np.asarray(tcp, float), float(aperture), int(sense), path, res, truth)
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
                 res: AttemptResult, truth: TruthTracker) -> None:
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
                    self._carry(res)
                finally:
                    self.runner.payload = None
            self._release_and_home(res, truth, tcp_retreat=0.0, released_key="released")
        except _Collision as exc:
            res.label = Outcome.COLLISION
            f, t = res.ft_residual_max.get(res.phase, (0.0, 0.0))
            lf, lt = exc.args[0].limits if exc.args else (self.thresholds.force,
                                                           self.thresholds.torque)
            res.reason = (f"F/T residual {f:.1f} N / {t:.2f} N·m, thresholds {lf:.1f} N / "
                          f"{lt:.2f} N·m, in phase {res.phase!r}; backed off and went home")
            self._back_off(res, truth)

    def _carry(self, res: AttemptResult) -> None:
        r = self.robot
        goal = r.interface.drop_tcp.copy()
        here = self.kin.fk(r.q)
        if r.embodiment.capabilities.symmetric and \
                float(here[:3, 0] @ goal[:3, 0]) < 0:  # X and −X are the same grasp
            goal[:3, :2] *= -1.0
        legs = self._over_the_top(r.q, here, goal)
        if legs is not None:
            self._move("carry", legs[0], res, monitor="held")
            try:
                self._move("lower", legs[1], res, monitor="held")
            except _Collision:  # it touched what already lies in the drop zone: put down
                r.command_arm(r.q)
                res.reason += ("; " if res.reason else "") + \
                    "set down on what already lies in the drop zone"
            return
        path = cartesian_path(self.kin, r.q, goal, self.config.motion)
        if path is None:
            ik = self.kin.ik(goal, seed=r.q)
            if not ik.success:
                res.reason += "; no IK solution for the drop pose, released in place"
                return
            path = np.vstack([r.q, ik.q])
        self._move("carry", path, res, monitor="held")

    def _over_the_top(self, q: NDArray[np.float64], here: NDArray[np.float64],
                      goal: NDArray[np.float64]
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
        """Joint waypoints up (keeping the orientation) and across at the crossing height
        (turning to the drop orientation), then down to ``goal`` (the second array, a phase of
        its own: touching the heap in the drop zone there is setting down, not a collision);
        None if a leg has no IK."""
        rise = self.config.carry_rise
        if rise <= 0:
            return None
        top = max(float(here[2, 3]), float(goal[2, 3]) + rise)
        up, over = here.copy(), goal.copy()
        up[2, 3] = over[2, 3] = top
        legs = [np.asarray(q, float)[None]]
        for target in (up, over, goal):
            leg = cartesian_path(self.kin, legs[-1][-1], target, self.config.motion)
            if leg is None:
                return None
            legs.append(leg if target is goal else leg[1:])
        return np.vstack(legs[:3]), legs[3]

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
