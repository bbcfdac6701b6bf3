"""Streaming timed paths into the simulator, step by step, with monitoring and bookkeeping.

:class:`MotionRunner` is the executor's engine: it steps the world while commanding the arm,
watches the F/T residual (when asked), tracks ground-truth contacts, and detects divergence
(NaN state or a MuJoCo warning). Embodiment-agnostic.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import mujoco
import numpy as np
from numpy.typing import NDArray

from ega.execution.ftmonitor import FTMonitor
from ega.execution.robot import SimRobot
from ega.robot.trajectory import TimedPath

CONTACT_EVERY = 2
"""Ground-truth contact forces are read every this many physics steps."""


class Diverged(Exception):
    """The simulation produced NaN or raised a MuJoCo warning (internal to the executor)."""


@dataclass
class StepStats:
    """Bookkeeping of one phase.

    Attributes:
        sim_time: simulated time [s]. wall_time: wall-clock time [s].
        residual_max: largest (force [N], torque [N·m]) residual seen (monitored phases).
        collided: the residual exceeded a threshold (the motion stopped there).
        contact_force: largest sum of the robot's contact normal forces on surfaces, objects
            and itself [N].
        surface_contact: the robot touched a surface.
        self_contact: the robot touched itself.
        payload_contact_force: largest sum of the contact normal forces on the carried object
            (:attr:`MotionRunner.payload`) from anything but the robot: other objects and
            the surfaces [N].
        speed_ratio: largest |dq_i/dt| / (joint speed limit)_i of the arm seen.
        limits: the (force [N], torque [N·m]) thresholds that were exceeded.
    """

    sim_time: float = 0.0
    wall_time: float = 0.0
    residual_max: tuple[float, float] = (0.0, 0.0)
    collided: bool = False
    contact_force: float = 0.0
    surface_contact: bool = False
    self_contact: bool = False
    payload_contact_force: float = 0.0
    speed_ratio: float = 0.0
    limits: tuple[float, float] = (0.0, 0.0)
    samples: list[NDArray[np.float64]] = field(default_factory=list)


class MotionRunner:
    """Steps ``robot.world`` under arm and hand commands."""

    def __init__(self, robot: SimRobot, monitor: FTMonitor) -> None:
        self.robot, self.monitor = robot, monitor
        w = robot.world
        self.dt = float(w.model.opt.timestep)
        ng = w.model.ngeom
        self._surface, self._objects, self._robot = (np.zeros(ng, bool) for _ in range(3))
        self._surface[list(w.surface_geom_ids)] = True
        self._objects[list(w.object_geom_ids)] = True
        self._robot[list(robot.robot_geom_ids)] = True
        self._warn0 = self._warnings()
        self._f6 = np.zeros(6)
        self._inv_speed = 1.0 / np.asarray(robot.embodiment.joint_speeds, float)
        self.sampler: Callable[[], None] | None = None
        """Called every 50 steps (0.1 s; ground-truth tracking)."""
        self.payload: NDArray[np.bool_] | None = None
        """(ngeom,) the geoms of the object being carried, or None (ground truth only)."""

    def _warnings(self) -> NDArray[np.int64]:
        return np.array([w.number for w in self.robot.world.data.warning], dtype=np.int64)

    def rebase_warnings(self) -> None:
        """Count MuJoCo warnings from now on (after a reset)."""
        self._warn0 = self._warnings()

    def check(self) -> None:
        """Raise :class:`Diverged` on a NaN state or a new MuJoCo warning."""
        d = self.robot.world.data
        if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
            raise Diverged("NaN in the state")
        new = self._warnings() - self._warn0
        if np.any(new > 0):
            names = [mujoco.mjtWarning(i).name for i in np.flatnonzero(new)]
            raise Diverged("MuJoCo warning " + ", ".join(names))

    def _contacts(self, stats: StepStats) -> None:
        d = self.robot.world.data
        n = d.ncon
        if n == 0:
            return
        g1, g2 = d.contact.geom1[:n], d.contact.geom2[:n]
        first, second = self._robot[g1], self._robot[g2]
        mine = first | second
        if self.payload is not None:
            carried = self.payload[g1] ^ self.payload[g2]
            touching = carried & ~mine & (self._objects[g1] | self._surface[g1]) \
                & (self._objects[g2] | self._surface[g2])
            total = 0.0
            for i in np.flatnonzero(touching):
                mujoco.mj_contactForce(self.robot.world.model, d, int(i), self._f6)
                total += abs(float(self._f6[0]))
            stats.payload_contact_force = max(stats.payload_contact_force, total)
        if not mine.any():
            return
        other = np.where(first, g2, g1)
        surf = mine & self._surface[other]
        own = first & second
        stats.surface_contact |= bool(surf.any())
        stats.self_contact |= bool(own.any())
        total = 0.0
        for i in np.flatnonzero(mine & (surf | own | self._objects[other])):
            mujoco.mj_contactForce(self.robot.world.model, d, int(i), self._f6)
            total += abs(float(self._f6[0]))
        stats.contact_force = max(stats.contact_force, total)

    def run(self, path: TimedPath | None, duration: float | None = None, *,
            monitor: str | None = None, settle: float = 0.0, until_still: bool = False,
            hand_still: bool = False, sample_last: float = 0.0) -> StepStats:
        """Follow ``path`` (or hold the current targets for ``duration`` [s]).

        Args:
            path: timed arm path, or None to keep the current commands.
            duration: how long without a path [s] (with a path: its duration).
            monitor: payload model of the F/T check (``free``, ``lift``, ``held``) or None.
            settle: extra time after the path, holding its last target [s] (at most; ends
                early when the arm is still and ``until_still``).
            until_still: end the settle time once the arm has stopped.
            hand_still: end early once the aperture has stopped changing (≥ 0.15 s in).
            sample_last: keep filtered wrenches of the last this many seconds in
                ``stats.samples``.
        """
        stats = StepStats()
        t0 = time.perf_counter()
        r, w = self.robot, self.robot.world
        move = 0.0 if path is None else path.duration
        total = (duration or 0.0) if path is None else move + settle
        n = max(1, int(round(total / self.dt)))
        targets = (None if path is None
                   else path.sample(np.arange(1, n + 1, dtype=np.float64) * self.dt))
        keep = int(round(sample_last / self.dt))
        fmax = tmax = 0.0
        last_ap, still_for = r.aperture(), 0.0
        for k in range(n):
            if targets is not None:
                r.command_arm(targets[k])
            mujoco.mj_step(w.model, w.data)
            t = (k + 1) * self.dt
            if monitor is not None or keep:
                res = self.monitor.residual(monitor or "free")
                if keep and k >= n - keep:
                    assert self.monitor._filtered is not None  # residual() just filtered
                    stats.samples.append(self.monitor._filtered.copy())
                if monitor is not None:
                    fmax, tmax = max(fmax, res[0]), max(tmax, res[1])
                    if self.monitor.exceeded(res, monitor):
                        self._contacts(stats)
                        stats.collided = True
                        stats.limits = self.monitor.limits(monitor)
                        n = k + 1
                        break
            if k % CONTACT_EVERY == 0:
                self._contacts(stats)
                speed = float(np.max(np.abs(w.data.qvel[r.arm_dof]) * self._inv_speed))
                stats.speed_ratio = max(stats.speed_ratio, speed)
                if k % 50 == 0:
                    self.check()
                    if self.sampler is not None:
                        self.sampler()
            if until_still and t > move + 0.05 and np.abs(r.qd).max() < 0.01:
                n = k + 1
                break
            if hand_still and k % 10 == 0:
                ap = r.aperture()
                still_for = still_for + 10 * self.dt if abs(ap - last_ap) < 2e-5 else 0.0
                last_ap = ap
                if t >= 0.15 and still_for >= 0.1:
                    n = k + 1
                    break
        self.check()
        stats.sim_time = n * self.dt
        stats.wall_time = time.perf_counter() - t0
        stats.residual_max = (fmax, tmax)
        return stats


def get_state(model: mujoco.MjModel, data: mujoco.MjData) -> NDArray[np.float64]:
    """The full integration state (to put the world back after a divergence)."""
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    s = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, s, spec)
    return s


def set_state(model: mujoco.MjModel, data: mujoco.MjData, s: NDArray[np.float64]) -> None:
    """Restore a state from :func:`get_state` and recompute the derived quantities."""
    mujoco.mj_setState(model, data, s, mujoco.mjtState.mjSTATE_INTEGRATION)
    mujoco.mj_forward(model, data)
