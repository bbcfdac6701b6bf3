"""Sampled reach of an arm: TCP poses at random configurations, indexed by position.

IK restarts usually start from uniform random configurations, and a pose the arm cannot reach
costs every one of them. :class:`ReachSamples` holds the TCP poses of ``n`` random
configurations (forward kinematics, once per arm and process) in a k-d tree. For a target pose,
:meth:`ReachSamples.near` gives the sampled configurations whose TCP lies within ``radius`` of
the target's position and whose orientation is within ``angle`` of its orientation, closest
first: restarts from them converge in a few steps, and a pose with none near it is very likely
out of reach, so the solver can give up after the seed alone (:mod:`ega.robot.ik`'s ``"sampled"``
restarts). This is a sampled *capability map* (Zacharias et al. 2007) used for seeding, not a
verdict: a pose with samples near it still needs IK to be reachable.

Embodiment-agnostic: any :class:`~ega.robot.kinematics.Kinematics`. Arms with the same chain (the
same limits, base and TCP poses at probe configurations: one arm with its hand preshaped to
several openings) share one set of samples.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray
from scipy.spatial import cKDTree

if TYPE_CHECKING:
    from ega.robot.kinematics import Kinematics

SAMPLES = 50_000
"""Configurations sampled per arm (~0.4 s of forward kinematics for a 7-DOF arm)."""
RADIUS = 0.10
"""Largest distance of a restart's TCP from the target position [m]."""
ANGLE = 0.7
"""Largest rotation between a restart's TCP and the target orientation [rad] (40°)."""

_SHARED: dict[bytes, ReachSamples] = {}


class ReachSamples:
    """TCP poses of ``n`` uniform random configurations of ``kinematics`` (seeded: the same
    samples every time).

    Attributes:
        q: (n, dof) the sampled configurations [rad].
        position: (n, 3) their TCP positions, world frame [m].
        rotation: (n, 3, 3) their TCP orientations, world frame.
    """

    def __init__(self, kinematics: Kinematics, n: int = SAMPLES, seed: int = 0) -> None:
        self.q = kinematics.random_configuration(np.random.default_rng(seed), n)
        self.position = np.empty((n, 3))
        self.rotation = np.empty((n, 3, 3))
        model, data = kinematics.model, kinematics.model.createData()
        fid = model.getFrameId(kinematics.tcp_frame)
        base = pin.SE3(kinematics.base_pose)
        for i, q in enumerate(self.q):
            pin.framesForwardKinematics(model, data, q)
            M = base * data.oMf[fid]
            self.position[i], self.rotation[i] = M.translation, M.rotation
        self._tree = cKDTree(self.position)

    def __len__(self) -> int:
        return len(self.q)

    def near(self, target: NDArray, k: int, radius: float = RADIUS,
             angle: float = ANGLE) -> NDArray[np.float64]:
        """(m ≤ k, dof) sampled configurations whose TCP is within ``radius`` [m] and
        ``angle`` [rad] of the 4×4 ``target``, best first (distance/radius + angle/angle)."""
        T = np.asarray(target, float)
        idx = np.asarray(self._tree.query_ball_point(T[:3, 3], radius), dtype=np.int64)
        if k <= 0 or len(idx) == 0:
            return self.q[:0]
        cos = (np.einsum("kij,ij->k", self.rotation[idx], T[:3, :3]) - 1.0) / 2.0
        rot = np.arccos(np.clip(cos, -1.0, 1.0))
        dist = np.linalg.norm(self.position[idx] - T[:3, 3], axis=1)
        close = rot <= angle
        idx, score = idx[close], (dist / radius + rot / angle)[close]
        return self.q[idx[np.argsort(score, kind="stable")[:k]]]


def reach_samples(kinematics: Kinematics, n: int = SAMPLES) -> ReachSamples:
    """The samples of ``kinematics``' chain, made on first use and shared by every
    :class:`~ega.robot.kinematics.Kinematics` of the same chain in this process."""
    key = _fingerprint(kinematics, n)
    if key not in _SHARED:
        _SHARED[key] = ReachSamples(kinematics, n)
    return _SHARED[key]


def _fingerprint(kinematics: Kinematics, n: int) -> bytes:
    """Bytes that differ between chains: limits, and the TCP pose at three probe
    configurations (which covers the base pose and every link offset)."""
    lo, hi = kinematics.lower, kinematics.upper
    probes = [lo + f * (hi - lo) for f in (0.25, 0.5, 0.8)]
    parts = [np.int64(n).tobytes(), lo.tobytes(), hi.tobytes()]
    parts += [np.round(kinematics.fk(q), 9).tobytes() for q in probes]
    return b"".join(parts)
