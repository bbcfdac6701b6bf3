"""Damped-least-squares inverse kinematics with random restarts, on a Pinocchio model.

Closed-loop IK (CLIK): at each step the 6-D error e = log6(T_tcp(q)⁻¹ · T_target) (local
frame) is reduced by the Levenberg–Marquardt step dq = Jₑᵀ (Jₑ Jₑᵀ + λ I)⁻¹ e with
Jₑ = Jlog6(T_target⁻¹ · T_tcp(q)) · J_local, the joint step is capped and q clipped to the
limits. An attempt stops when the error is within tolerance, stalls, or runs out of steps; the
next attempt starts from a random configuration within the limits.
"""

from __future__ import annotations

import time
import zlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray


@dataclass(frozen=True)
class IKResult:
    """The outcome of an IK solve; unpacks as ``q, success, error``.

    Attributes:
        q: (n,) the best configuration found, within the joint limits [rad].
        success: both errors are within the requested tolerances.
        position_error: |p_tcp(q) − p_target| [m].
        orientation_error: rotation angle between the TCP and the target orientation [rad].
        iterations: damped-least-squares steps taken in total.
        attempts: starting configurations tried (1 = the seed only).
        seconds: wall-clock time of the solve [s].
    """

    q: NDArray[np.float64]
    success: bool
    position_error: float
    orientation_error: float
    iterations: int
    attempts: int
    seconds: float

    @property
    def error(self) -> tuple[float, float]:
        """(position error [m], orientation error [rad])."""
        return self.position_error, self.orientation_error

    def __iter__(self) -> Iterator[object]:
        return iter((self.q, self.success, self.error))


@dataclass(frozen=True)
class IKOptions:
    """Tuning of the damped-least-squares IK (defaults suit a 6-DOF industrial arm).

    Attributes:
        position_tolerance: accepted TCP position error [m].
        orientation_tolerance: accepted TCP orientation error [rad].
        max_attempts: starting configurations: the seed, then random ones.
        max_iterations: steps per attempt.
        damping: Levenberg–Marquardt damping λ added to Jₑ·Jₑᵀ.
        step: fraction of the damped Gauss–Newton step taken per iteration.
        max_joint_step: largest change of one joint per iteration [rad].
        stall_iterations: an attempt is abandoned when its (tolerance-scaled) error has not
            halved in this many steps (stuck at a joint limit or in a local minimum).
    """

    position_tolerance: float = 1e-4
    orientation_tolerance: float = 1e-3
    max_attempts: int = 30
    max_iterations: int = 60
    damping: float = 1e-5
    step: float = 1.0
    max_joint_step: float = 1.0
    stall_iterations: int = 12


def solve_dls(
    model: pin.Model,
    data: pin.Data,
    frame_id: int,
    target: pin.SE3,
    seed: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    options: IKOptions,
    rng: np.random.Generator | int | None = None,
    restarts: NDArray[np.float64] | Callable[[], NDArray[np.float64]] | None = None,
) -> IKResult:
    """Solve for ``q`` with ``oMf[frame_id](q) = target`` (both in the model's root frame).

    ``model`` must be a fixed-base chain of 1-DOF joints (q and its tangent coincide). The
    seed is tried first; a successful result is wrapped by ±2π towards the seed on joints whose
    range exceeds a turn. ``rng``: generator or seed for the restarts; default a seed derived
    from the target, so results are reproducible. ``restarts``: (m, n) configurations to start
    from after the seed instead of random ones (then at most ``1 + m`` attempts), or a function
    giving them, called only when the seed fails.
    """
    t0 = time.perf_counter()
    o = options
    if not isinstance(rng, np.random.Generator):
        rng = np.random.default_rng(
            rng if rng is not None else zlib.crc32(target.homogeneous.tobytes()))
    best: tuple[float, NDArray[np.float64], float, float] | None = None
    iterations = 0
    attempts = max(1, o.max_attempts)
    attempt = 0
    while attempt < attempts:
        if attempt == 0:
            q0 = seed
        elif restarts is not None:
            if callable(restarts):
                restarts = restarts()
            attempts = min(attempts, 1 + len(restarts))
            if attempt >= attempts:
                break
            q0 = restarts[attempt - 1]
        else:
            q0 = lower + rng.random(len(lower)) * (upper - lower)
        q, dp, dr, it = _descend(model, data, frame_id, target, q0, lower, upper, o)
        iterations += it
        score = dp / o.position_tolerance + dr / o.orientation_tolerance
        if best is None or score < best[0]:
            best = (score, q, dp, dr)
        if dp <= o.position_tolerance and dr <= o.orientation_tolerance:
            q = wrap_towards(q, seed, lower, upper)
            return IKResult(q, True, dp, dr, iterations, attempt + 1, time.perf_counter() - t0)
        attempt += 1
    assert best is not None
    return IKResult(best[1], False, best[2], best[3], iterations, attempts,
                    time.perf_counter() - t0)


def _descend(model: pin.Model, data: pin.Data, fid: int, target: pin.SE3, q: NDArray,
             lower: NDArray, upper: NDArray,
             o: IKOptions) -> tuple[NDArray[np.float64], float, float, int]:
    """One damped-least-squares descent: (q, position error [m], angle [rad], steps)."""
    lam = o.damping * np.eye(6)
    q = np.array(q, dtype=float)
    best_err, best_it = np.inf, 0
    dp = dr = np.inf
    for it in range(o.max_iterations + 1):
        pin.computeJointJacobians(model, data, q)  # also the joint placements oMi
        pin.updateFramePlacement(model, data, fid)
        iMd = data.oMf[fid].actInv(target)
        err = pin.log6(iMd).vector
        dp = float(np.linalg.norm(iMd.translation))
        dr = float(np.linalg.norm(err[3:]))
        if (dp <= o.position_tolerance and dr <= o.orientation_tolerance) \
                or it == o.max_iterations:
            return q, dp, dr, it
        e = dp / o.position_tolerance + dr / o.orientation_tolerance
        if e < 0.5 * best_err:
            best_err, best_it = e, it
        elif it - best_it > o.stall_iterations:
            return q, dp, dr, it
        J = pin.getFrameJacobian(model, data, fid, pin.LOCAL)
        Je = pin.Jlog6(iMd.inverse()) @ J  # d(err) = −Je·dq
        step = o.step * (Je.T @ np.linalg.solve(Je @ Je.T + lam, err))
        big = float(np.abs(step).max())
        if big > o.max_joint_step:
            step *= o.max_joint_step / big
        q = np.clip(q + step, lower, upper)
    return q, dp, dr, o.max_iterations


def wrap_towards(q: NDArray, seed: NDArray, lower: NDArray, upper: NDArray) -> NDArray:
    """``q`` with joints whose range exceeds a turn shifted by multiples of 2π towards
    ``seed`` where that stays within [lower, upper] (the same TCP pose, less motion)."""
    q = np.array(q, dtype=float)
    for k in np.flatnonzero((upper - lower) > 2 * np.pi):
        turns = float(np.round((seed[k] - q[k]) / (2 * np.pi)))
        for t in (turns, turns - np.sign(turns)):
            cand = q[k] + 2 * np.pi * t
            if t != 0 and lower[k] <= cand <= upper[k]:
                q[k] = cand
                break
    return q
