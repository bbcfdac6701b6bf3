"""IK for a redundant (7-DOF) arm, with the redundancy resolved towards a rest posture.

:class:`PostureKinematics` is :class:`ega.robot.kinematics.Kinematics` whose :meth:`ik` first
solves as
usual (damped least squares from the seed, then random restarts, :func:`ega.robot.ik.solve_dls`) and
then moves the solution through the arm's null space towards ``rest``: each step takes
dq = N·g·(rest − q), N = I − J⁺J the null-space projector of the TCP Jacobian, followed by a
damped-least-squares correction of the remaining TCP error and a clip to the joint limits. The
refined solution is kept only if it still meets the tolerances. Generic: nothing here is
specific to ARMAR-III.
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ega.api import IKOptions, IKResult, Kinematics

POSTURE_STEPS = 25
"""Null-space steps after a successful solve."""
POSTURE_GAIN = 0.3
"""Fraction of (rest − q) taken per step (before projection)."""
POSTURE_CONVERGED = 1e-3
"""The null-space steps stop early when the posture step is below this [rad] (the solution is
as close to rest as the task allows: seeded from a neighbouring solution, as along a straight
approach, that takes a few steps instead of :data:`POSTURE_STEPS`)."""


class PostureKinematics(Kinematics):
    """:class:`~ega.robot.kinematics.Kinematics` with a rest posture for the redundancy.

    Args:
        rest: (n,) the comfortable configuration [rad]; default the middle of the limits.
        joint_weights: (n,) weights of the posture error per joint (default 1).
        Other arguments as :class:`~ega.robot.kinematics.Kinematics`.
    """

    def __init__(self, urdf_path: str | Path, *args: object, rest: ArrayLike | None = None,
                 joint_weights: ArrayLike | None = None, **kwargs: object) -> None:
        super().__init__(urdf_path, *args, **kwargs)  # type: ignore[arg-type]
        mid = 0.5 * (self.lower + self.upper)
        self.rest = mid if rest is None else self.clip(self._check_q(rest))
        self.joint_weights = (np.ones(self.nq) if joint_weights is None
                              else np.asarray(joint_weights, float))

    def ik(self, target: ArrayLike, seed: ArrayLike | None = None, *,
           position_tolerance: float | None = None, orientation_tolerance: float | None = None,
           max_attempts: int | None = None, rng: np.random.Generator | int | None = None,
           options: IKOptions | None = None, restarts: str = "random",
           posture: bool = True) -> IKResult:
        """As :meth:`ega.robot.kinematics.Kinematics.ik` (``seed`` defaults to :attr:`rest`), then
        (``posture``) the solution drawn towards :attr:`rest` in the null space."""
        t0 = time.perf_counter()
        res = super().ik(target, self.rest if seed is None else seed,
                         position_tolerance=position_tolerance,
                         orientation_tolerance=orientation_tolerance, max_attempts=max_attempts,
                         rng=rng, options=options, restarts=restarts)
        if not (posture and res.success):
            return res
        o = options or self.options
        o = replace(o, position_tolerance=o.position_tolerance if position_tolerance is None
                    else position_tolerance,
                    orientation_tolerance=o.orientation_tolerance if orientation_tolerance is None
                    else orientation_tolerance)
        T = np.asarray(target, float)
        M = self._base_inv * pin.SE3(T[:3, :3], T[:3, 3])
        q, dp, dr = self._towards_rest(res.q, M, o)
        if dp <= o.position_tolerance and dr <= o.orientation_tolerance:
            res = replace(res, q=q, position_error=dp, orientation_error=dr)
        return replace(res, seconds=time.perf_counter() - t0)

    def _error(self, q: NDArray, M: pin.SE3) -> tuple[pin.SE3, NDArray, float, float]:
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacement(self.model, self.data, self._fid)
        iMd = self.data.oMf[self._fid].actInv(M)
        err = pin.log6(iMd).vector
        return iMd, err, float(np.linalg.norm(iMd.translation)), float(np.linalg.norm(err[3:]))

    def _towards_rest(self, q: NDArray, M: pin.SE3,
                      o: IKOptions) -> tuple[NDArray[np.float64], float, float]:
        q = np.array(q, float)
        lam = o.damping * np.eye(6)
        w = self.joint_weights
        for _ in range(POSTURE_STEPS):
            iMd, err, dp, dr = self._error(q, M)
            J = pin.getFrameJacobian(self.model, self.data, self._fid, pin.LOCAL)
            Je = pin.Jlog6(iMd.inverse()) @ J
            pinv = Je.T @ np.linalg.inv(Je @ Je.T + lam)
            N = np.eye(self.nq) - pinv @ Je
            towards = N @ (POSTURE_GAIN * w * (self.rest - q))
            q_next = np.clip(q + pinv @ err + towards, self.lower, self.upper)
            moved = float(np.abs(q_next - q).max())
            q = q_next
            if moved < POSTURE_CONVERGED:
                break
        # converge the task exactly again
        for _ in range(10):
            iMd, err, dp, dr = self._error(q, M)
            if dp <= o.position_tolerance * 0.1 and dr <= o.orientation_tolerance * 0.1:
                break
            J = pin.getFrameJacobian(self.model, self.data, self._fid, pin.LOCAL)
            Je = pin.Jlog6(iMd.inverse()) @ J
            q = np.clip(q + Je.T @ np.linalg.solve(Je @ Je.T + lam, err), self.lower,
                        self.upper)
        _, _, dp, dr = self._error(q, M)
        return q, dp, dr

    def posture_cost(self, q: ArrayLike) -> float:
        """Weighted squared distance of ``q`` from :attr:`rest` [rad²]."""
        d = self._check_q(q) - self.rest
        return float(np.sum(self.joint_weights * d * d))

