"""Joint-space paths and their timing within the robot's joint speed limits.

MuJoCo does not enforce joint speeds: the executor streams position targets sampled from a
time-parameterised path. A path (K waypoints) is cut at sharp corners into pieces, each
followed from rest to rest. A piece is a monotone cubic (PCHIP: velocity-continuous, no
overshoot between waypoints) q(u) over the path parameter u, measured in "seconds at the
allowed speed" (|Δq_i| / v_i per segment), and u(t) follows a quintic ramp (zero speed and
acceleration at both ends) whose duration keeps every joint within v_i = ``speed_fraction``
× its limit and within the acceleration v_i / ``ramp_time`` (both checked on the curve's own
derivatives).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import PchipInterpolator

from ega.robot.kinematics import Kinematics

QUINTIC_PEAK_SPEED = 1.875
"""Peak of ds/dt for s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ over unit time."""
QUINTIC_PEAK_ACCEL = 5.7735
"""Peak of |d²s/dt²| for the quintic over unit time (10/√3)."""


@dataclass(frozen=True)
class MotionLimits:
    """How fast the executor moves the arm.

    Attributes:
        speed_fraction: fraction of the manufacturer's joint speeds used (≤ 1).
        ramp_time: time to reach full allowed speed at the peak acceleration [s].
        min_duration: shortest motion [s].
        cartesian_step: waypoint spacing of straight Cartesian motions [m].
        max_joint_jump: largest joint change between two Cartesian waypoints [rad] (more
            means the IK jumped to another branch: the motion is refused).
    """

    speed_fraction: float = 0.3
    ramp_time: float = 0.6
    min_duration: float = 0.1
    cartesian_step: float = 0.01
    max_joint_jump: float = 0.25


@dataclass(frozen=True, eq=False)
class _Piece:
    """One smooth stretch of a path, from rest to rest."""

    start: float
    duration: float
    length: float
    curve: PchipInterpolator | None
    q0: NDArray[np.float64]

    def at(self, t: NDArray[np.float64]) -> NDArray[np.float64]:
        if self.curve is None:
            return np.broadcast_to(self.q0, (len(t), len(self.q0))).copy()
        tau = np.clip((t - self.start) / max(self.duration, 1e-9), 0.0, 1.0)
        return self.curve(tau ** 3 * (10.0 - 15.0 * tau + 6.0 * tau ** 2) * self.length)


@dataclass(frozen=True, eq=False)
class TimedPath:
    """A joint path with its timing: smooth pieces (monotone cubic through the waypoints),
    each from rest to rest; the path stops at sharp corners.

    Attributes:
        waypoints: (K, n) joint positions [rad].
        duration: motion time [s].
    """

    waypoints: NDArray[np.float64]
    duration: float
    pieces: tuple[_Piece, ...]

    def sample(self, t: NDArray[np.float64]) -> NDArray[np.float64]:
        """(len(t), n) joint targets at times ``t`` [s] (clamped to [0, duration])."""
        t = np.clip(np.asarray(t, float), 0.0, self.duration)
        out = np.empty((len(t), self.waypoints.shape[1]))
        starts = np.array([p.start for p in self.pieces])
        which = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(self.pieces) - 1)
        for k, piece in enumerate(self.pieces):
            sel = which == k
            if sel.any():
                out[sel] = piece.at(t[sel])
        return out


CORNER_COS = 0.7
"""Consecutive segments (scaled by the joint speeds) turning more than acos(0.7) ≈ 45° make a
corner where the path stops."""


def _split(Q: NDArray[np.float64], v: NDArray[np.float64]) -> list[NDArray[np.float64]]:
    keep = np.concatenate([[True], np.abs(np.diff(Q, axis=0)).max(axis=1) > 1e-9])
    Q = Q[keep]
    if len(Q) < 3:
        return [Q]
    d = np.diff(Q, axis=0) / v
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    corners = np.flatnonzero(np.sum(d[:-1] * d[1:], axis=1) < CORNER_COS) + 1
    bounds = [0, *corners.tolist(), len(Q) - 1]
    return [Q[a:b + 1] for a, b in zip(bounds[:-1], bounds[1:], strict=True)]


def _piece(Q: NDArray[np.float64], v: NDArray[np.float64], start: float,
           limits: MotionLimits) -> _Piece:
    if len(Q) < 2:
        return _Piece(start, limits.min_duration, 0.0, None, Q[0])
    u = np.concatenate([[0.0], np.cumsum((np.abs(np.diff(Q, axis=0)) / v).max(axis=1))])
    U = float(u[-1])
    curve = PchipInterpolator(u, Q, axis=0)
    grid = np.linspace(0.0, U, max(200, 10 * len(Q)))
    a = v / limits.ramp_time
    speed = float((np.abs(curve(grid, 1)) / v).max())
    a1 = float((np.abs(curve(grid, 1)) / a).max())
    a2 = float((np.abs(curve(grid, 2)) / a).max())
    T = max(QUINTIC_PEAK_SPEED * U * speed,
            float(np.sqrt(a2 * (QUINTIC_PEAK_SPEED * U) ** 2 + a1 * QUINTIC_PEAK_ACCEL * U)),
            limits.min_duration)
    return _Piece(start, T, U, curve, Q[0])


def time_parameterise(waypoints: NDArray[np.float64], speeds: NDArray[np.float64],
                      limits: MotionLimits = MotionLimits()) -> TimedPath:
    """Time a (K, n) joint path within ``speeds`` [rad/s] × ``limits.speed_fraction`` and
    accelerations v_i / ``ramp_time`` (module docstring)."""
    Q = np.atleast_2d(np.asarray(waypoints, float))
    v = np.asarray(speeds, float) * limits.speed_fraction
    if np.any(v <= 0):
        raise ValueError("joint speeds must be positive")
    pieces, t = [], 0.0
    for part in _split(Q, v):
        piece = _piece(part, v, t, limits)
        pieces.append(piece)
        t += piece.duration
    return TimedPath(Q, t, tuple(pieces))


def peak_speeds(path: TimedPath, dt: float = 0.002) -> NDArray[np.float64]:
    """(n,) largest |dq/dt| of each joint along ``path`` [rad/s] (finite differences)."""
    t = np.arange(0.0, path.duration + dt, dt)
    Q = path.sample(t)
    return np.abs(np.diff(Q, axis=0)).max(axis=0) / dt if len(Q) > 1 else np.zeros(Q.shape[1])


def cartesian_path(kin: Kinematics, q0: NDArray[np.float64], T_goal: NDArray[np.float64],
                   limits: MotionLimits = MotionLimits(), *, partial: bool = False
                   ) -> NDArray[np.float64] | None:
    """(K, n) joint waypoints moving the TCP in a straight line (position linear, orientation
    interpolated along the shortest rotation) from FK(q0) to ``T_goal``, by IK per waypoint
    seeded with the previous one; None when a waypoint has no IK solution near the previous
    one (``partial``: the waypoints up to there, as far as the arm gets). Waypoints are
    ``cartesian_step`` apart, and at most 5° of rotation."""
    import pinocchio as pin

    T0 = kin.fk(q0)
    dist = float(np.linalg.norm(T_goal[:3, 3] - T0[:3, 3]))
    w = pin.log3(T0[:3, :3].T @ T_goal[:3, :3])
    angle = float(np.linalg.norm(w))
    n = max(1, int(np.ceil(dist / limits.cartesian_step)), int(np.ceil(angle / np.radians(5))))
    out = [np.asarray(q0, float)]
    for k in range(1, n + 1):
        a = k / n
        T = T_goal.copy()
        if k < n:
            T[:3, :3] = T0[:3, :3] @ pin.exp3(a * w)
            T[:3, 3] = (1 - a) * T0[:3, 3] + a * T_goal[:3, 3]
        res = kin.ik(T, seed=out[-1], max_attempts=1)
        if not res.success or np.abs(res.q - out[-1]).max() > limits.max_joint_jump:
            return np.array(out) if partial else None
        out.append(res.q)
    return np.array(out)


def path_self_collides(kin: Kinematics, waypoints: NDArray[np.float64],
                       step: float = 0.1) -> bool:
    """True when a configuration along the (K, n) joint path, checked every ``step`` [rad], is
    in self-collision (the URDF's collision geometry; the MJCF's may differ by a few mm — a
    contact then is a collision the F/T sensor senses)."""
    qs = [waypoints[0]]
    for a, b in zip(waypoints[:-1], waypoints[1:], strict=True):
        n = max(1, int(np.ceil(np.abs(b - a).max() / step)))
        qs.extend(a + s * (b - a) for s in np.linspace(0.0, 1.0, n + 1)[1:])
    return any(kin.self_collision(q) for q in qs)
