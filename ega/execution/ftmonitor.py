"""Collision sensing from the wrist force/torque sensor (paper §5.1.1, Fig. 9).

The residual is the measured wrench minus what gravity alone predicts for the tool (and the
payload once it is lifted). Three models of the payload:

- ``free``: nothing held (moving to the grasp, approaching, backing off);
- ``lift``: something may hang in the hand but its mass is not known yet: a pull along gravity
  of up to ``max_payload`` kg is explained as payload, the rest is force residual; the torque
  of a payload of unknown centre of mass is not predicted, so only the force is checked;
- ``held``: the payload was estimated at the end of the hold (mass from the force along
  gravity, centre of mass from the torque) and is predicted like the tool.

Thresholds: :data:`DEFAULT_THRESHOLDS`, calibrated by ``benchmarks/bench_grasps.py
--calibrate`` (free motions and lifts with the executor's accelerations; see
``docs/execution.md`` for the numbers).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ega.execution.robot import SimRobot, cross


@dataclass(frozen=True)
class CollisionThresholds:
    """Residual above which a collision is sensed.

    With a payload (``lift`` and ``held``) the thresholds are ``payload_force`` and
    ``payload_torque`` (carrying moves faster and farther, and a held object may turn a little
    between the fingers), scaled by the carried mass, (m_tool + m_payload) / m_tool: inertial
    forces scale with it. While ``held``, the torque threshold also grows with the payload's
    own gravity torque about the sensor, ``lever_torque · m_payload · g · |c_payload|``
    (c the estimated centre of mass, perpendicular to gravity): a plate or a pot held by its rim
    swings and its torque error grows with its lever arm, not with its mass alone.

    Attributes:
        force: |F_measured − F_gravity| [N], tool only.
        torque: |τ_measured − τ_gravity| [N·m], tool only.
        payload_force: force threshold while something is held, before scaling [N].
        payload_torque: torque threshold while something is held, before scaling [N·m].
        max_payload: heaviest object the ``lift`` model explains [kg].
        lever_torque: fraction of the held payload's gravity torque added to the torque
            threshold (dimensionless).
        filter_time: time constant of the first-order low-pass on the wrench (a real F/T
            sensor's filter) [s].
    """

    force: float = 12.0
    torque: float = 0.75
    payload_force: float = 18.5
    payload_torque: float = 1.1
    max_payload: float = 6.0
    filter_time: float = 0.01
    lever_torque: float = 0.5


DEFAULT_THRESHOLDS = CollisionThresholds()


class FTMonitor:
    """Residual of the wrist wrench against gravity, with a payload model (module docstring)."""

    def __init__(self, robot: SimRobot, thresholds: CollisionThresholds = DEFAULT_THRESHOLDS
                 ) -> None:
        self.robot, self.thresholds = robot, thresholds
        self.payload_mass = 0.0
        self.payload_com: NDArray[np.float64] = np.zeros(3)
        self._filtered: NDArray[np.float64] | None = None
        self._pull = 0.0
        dt = robot.world.model.opt.timestep
        self._alpha = 1.0 if thresholds.filter_time <= 0 else \
            min(1.0, dt / (thresholds.filter_time + dt))

    def reset_filter(self) -> None:
        """Start filtering afresh (after a jump in the state)."""
        self._filtered = None

    def wrench(self) -> NDArray[np.float64]:
        """(6,) filtered measured wrench [N, N·m]; call once per physics step."""
        w = self.robot.wrench()
        if self._filtered is None:
            self._filtered = w
        else:
            self._filtered = self._filtered + self._alpha * (w - self._filtered)
        return self._filtered

    def residual(self, mode: str) -> tuple[float, float]:
        """(|force residual| [N], |torque residual| [N·m]) now, for payload model ``mode``
        (``free``, ``lift`` or ``held``); updates the filter."""
        w = self.wrench()
        r = self.robot
        if mode == "held":
            g = r.gravity_wrench(self.payload_mass, self.payload_com)
            return _norms(w - g)
        g = r.gravity_wrench()
        res = w - g
        if mode == "free":
            return _norms(res)
        up = self._up()
        along = float(res[:3] @ up)
        pull = float(np.clip(along, 0.0, self.thresholds.max_payload * r.gravity))
        self._pull = pull
        f_pay = pull * up
        res_f = res[:3] - f_pay
        res_t = res[3:] - cross(self._tcp_in_ft(), f_pay)
        return float(np.linalg.norm(res_f)), float(np.linalg.norm(res_t))

    def limits(self, mode: str) -> tuple[float, float]:
        """(force [N], torque [N·m]) thresholds for payload model ``mode`` now (``lift``:
        no torque check)."""
        th = self.thresholds
        if mode == "free":
            return th.force, th.torque
        m_tool = self.robot.interface.tool_mass
        mass = self.payload_mass if mode == "held" else self._pull / self.robot.gravity
        s = (m_tool + mass) / m_tool
        if mode != "held":
            return th.payload_force * s, np.inf
        return th.payload_force * s, th.payload_torque * s + th.lever_torque * \
            self.payload_lever_torque()

    def payload_lever_torque(self) -> float:
        """|m g × c| of the held payload about the sensor [N·m] (c its estimated centre of
        mass; 0 when nothing is held)."""
        if self.payload_mass <= 0:
            return 0.0
        up = self._up()
        c = self.payload_com - (self.payload_com @ up) * up
        return float(self.payload_mass * self.robot.gravity * np.linalg.norm(c))

    def exceeded(self, residual: tuple[float, float], mode: str = "free") -> bool:
        """True when either residual is above its threshold for ``mode``."""
        f, t = self.limits(mode)
        return residual[0] > f or residual[1] > t

    def estimate_payload(self, samples: list[NDArray[np.float64]]) -> None:
        """Set the payload from filtered wrenches taken at rest (the hold): mass from the force
        along gravity, centre of mass from the torque (its unobservable component along gravity
        taken from the TCP)."""
        w = np.mean(np.asarray(samples), axis=0)
        r = self.robot
        res = w - r.gravity_wrench()
        up = self._up()
        mass = max(0.0, float(res[:3] @ up) / r.gravity)
        self.payload_mass = mass
        if mass <= 1e-3:
            self.payload_com = np.zeros(3)
            return
        f = mass * r.gravity * up
        c_perp = cross(f, res[3:]) / float(f @ f)
        tcp = self._tcp_in_ft()
        self.payload_com = c_perp - (c_perp @ up) * up + (tcp @ up) * up

    def _up(self) -> NDArray[np.float64]:
        R = self.robot.world.data.site_xmat[self.robot.ft_site].reshape(3, 3)
        return R.T @ np.array([0.0, 0.0, 1.0])

    def _tcp_in_ft(self) -> NDArray[np.float64]:
        T_ft, T_tcp = self.robot.ft_pose(), self.robot.tcp_pose()
        return T_ft[:3, :3].T @ (T_tcp[:3, 3] - T_ft[:3, 3])


def _norms(res: NDArray[np.float64]) -> tuple[float, float]:
    return float(np.linalg.norm(res[:3])), float(np.linalg.norm(res[3:]))
