"""Choosing an arm's home configuration, and checking what it can reach from there.

:func:`choose_home` solves IK for the TCP pointing straight down above the middle of the
workspace and keeps, among the solutions from several seeds, the one nearest the arm's zero
pose that is within the limits, free of self-collision and keeps every link above the floor.
:func:`unreachable` lists the points of a workspace that no top-down grasp reaches from home.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ega.errors import EgaError
from ega.robot.kinematics import Kinematics

HOME_HEIGHT = 0.30
"""TCP height of the default home above the work surface [m]."""
LINK_CLEARANCE = 0.05
"""How far above the floor every link origin past the second joint stays at home [m]."""
SELF_CLEARANCE = 0.03
"""Least distance between two links checked for self-collision at home [m]: a simulator
that collides meshes' convex hulls (MuJoCo) sees them closer than the meshes are."""


def top_down(position: ArrayLike) -> NDArray[np.float64]:
    """(4, 4) a TCP pose at ``position`` [m]: Z_TCP straight down, X_TCP along world x."""
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = np.asarray(position, float)
    return T


def self_clearance(kin: Kinematics, q: ArrayLike) -> float:
    """The least distance between two collision geometries of a registered self-collision
    pair at ``q`` [m] (negative: they intersect; inf: no pairs)."""
    import pinocchio as pin

    geom = kin.collision_model
    if not len(geom.collisionPairs):
        return float("inf")
    data = pin.GeometryData(geom)
    pin.computeDistances(kin.model, kin.data, geom, data, np.asarray(q, float))
    return float(min(r.min_distance for r in data.distanceResults))


def _wrapped(kin: Kinematics, q: NDArray[np.float64]) -> NDArray[np.float64]:
    """``q`` with each joint turned by whole turns towards 0 where the limits allow."""
    out = q.copy()
    for i, v in enumerate(q):
        w = v - 2 * np.pi * np.round(v / (2 * np.pi))
        if kin.lower[i] <= w <= kin.upper[i]:
            out[i] = w
    return out


def choose_home(kin: Kinematics, workspace: ArrayLike, links: Sequence[str] = (),
                height: float = HOME_HEIGHT, seeds: int = 40, rng: int = 0
                ) -> NDArray[np.float64]:
    """(n,) a home configuration [rad]: the TCP ``height`` [m] above the middle of the
    ``workspace`` (2, 3) box's floor, pointing down; the collision-free IK solution nearest
    zero that keeps :data:`SELF_CLEARANCE` between its links and whose ``links`` origins stay
    :data:`LINK_CLEARANCE` above the floor."""
    lo, hi = np.asarray(workspace, float)
    target = top_down([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2] + height])
    gen = np.random.default_rng(rng)
    starts = [kin.clip(np.zeros(kin.nq)), *kin.random_configuration(gen, seeds)]
    best: NDArray[np.float64] | None = None
    for seed in starts:
        res = kin.ik(target, seed=seed, max_attempts=1)
        if not res.success:
            continue
        q = _wrapped(kin, res.q)
        if not kin.within_limits(q) or self_clearance(kin, q) < SELF_CLEARANCE:
            continue
        if any(kin.frame_pose(q, link)[2, 3] < LINK_CLEARANCE for link in links):
            continue
        if best is None or np.linalg.norm(q) < np.linalg.norm(best):
            best = q
    if best is None:
        raise EgaError(f"no collision-free IK solution puts the TCP {height:g} m above the "
                       f"workspace centre ({target[0, 3]:.2f}, {target[1, 3]:.2f}) m pointing "
                       "down: choose a workspace the arm reaches (ega new embodiment "
                       "--workspace) or move the base")
    return best


def unreachable(kin: Kinematics, home: ArrayLike, points: Iterable[ArrayLike],
                approach: float = 0.10) -> list[tuple[float, float, float]]:
    """The ``points`` [m] at which the TCP pointing down, and its approach pose ``approach``
    [m] above, have no IK solution from ``home`` (four turns about Z_TCP tried)."""
    out = []
    for p in points:
        ok = False
        for a in (0.0, np.pi / 2, np.pi, -np.pi / 2):
            T = top_down(p)
            c, s = np.cos(a), np.sin(a)
            T[:3, :3] = T[:3, :3] @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
            A = T.copy()
            A[2, 3] += approach
            pre = kin.ik(A, seed=np.asarray(home, float))
            if pre.success and kin.ik(T, seed=pre.q).success:
                ok = True
                break
        if not ok:
            x, y, z = (float(v) for v in np.asarray(p, float)[:3])
            out.append((x, y, z))
    return out
