"""Settling: step until the objects rest, then check nothing fell through or interpenetrates."""

from __future__ import annotations

from collections.abc import Set as AbstractSet
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

PENETRATION_TOLERANCE = 0.001
"""Deepest acceptable penetration (−dist) between an object and a rigid geom at rest [m]."""
FOAM_TOLERANCE = 0.005
"""Deepest acceptable sink into the foam floor at rest [m] (objects pressed by others sink more
than the ~0.3 mm of an object resting alone)."""


@dataclass(frozen=True)
class SettleReport:
    """What settling did.

    Attributes:
        sim_time: simulated time [s]. steps: physics steps. wall_time: real time [s].
        at_rest: True when every object's speed fell below the thresholds.
        lowest_z: lowest point of any object geom [m] (≥ −FOAM_TOLERANCE: nothing below the
            floor; the foam gives a little).
        max_penetration: deepest contact of an object geom with anything but the foam floor
            [m] (≥ 0; ≤ PENETRATION_TOLERANCE: no interpenetration).
        warnings: MuJoCo warning counters that fired, by name.
    """

    sim_time: float
    steps: int
    wall_time: float
    at_rest: bool
    lowest_z: float
    max_penetration: float
    warnings: dict[str, int]

    @property
    def ok(self) -> bool:
        """At rest, nothing below the floor, no penetration beyond the tolerance, no warning."""
        return (self.at_rest and self.lowest_z >= -FOAM_TOLERANCE
                and self.max_penetration <= PENETRATION_TOLERANCE and not self.warnings)


def warnings_of(data: mujoco.MjData) -> dict[str, int]:
    """MuJoCo warnings that fired since the last reset: name → count."""
    out = {}
    for name, w in mujoco.mjtWarning.__members__.items():
        if name == "mjNWARNING":
            continue
        n = int(data.warning[int(w)].number)
        if n:
            out[name] = n
    return out


def geom_lowest_z(model: mujoco.MjModel, data: mujoco.MjData, gid: int) -> float:
    """Lowest world z of geom ``gid`` [m] (exact for primitives and meshes)."""
    p = data.geom_xpos[gid]
    R = data.geom_xmat[gid].reshape(3, 3)
    s = model.geom_size[gid]
    t = model.geom_type[gid]
    az = abs(R[2, 2])
    if t == mujoco.mjtGeom.mjGEOM_SPHERE:
        return float(p[2] - s[0])
    if t == mujoco.mjtGeom.mjGEOM_CAPSULE:
        return float(p[2] - az * s[1] - s[0])
    if t == mujoco.mjtGeom.mjGEOM_CYLINDER:
        return float(p[2] - az * s[1] - s[0] * np.sqrt(max(0.0, 1.0 - az * az)))
    if t == mujoco.mjtGeom.mjGEOM_BOX:
        return float(p[2] - np.abs(R[2, :]) @ s[:3])
    if t == mujoco.mjtGeom.mjGEOM_MESH:
        mid = model.geom_dataid[gid]
        a, n = model.mesh_vertadr[mid], model.mesh_vertnum[mid]
        v = model.mesh_vert[a:a + n]
        return float(p[2] + (v @ R[2, :]).min())
    c, h = model.geom_aabb[gid, :3], model.geom_aabb[gid, 3:]
    return float(p[2] + R[2, :] @ c - np.abs(R[2, :]) @ h)


def settle(model: mujoco.MjModel, data: mujoco.MjData, body_ids: list[int],
           geom_ids: AbstractSet[int], soft_ids: AbstractSet[int] = frozenset(), *,
           max_time: float = 4.0, lin_tol: float = 0.005, ang_tol: float = 0.05,
           hold: float = 0.1) -> SettleReport:
    """Step until every body in ``body_ids`` has moved slower than ``lin_tol`` [m/s] and
    ``ang_tol`` [rad/s] for ``hold`` [s], or ``max_time`` [s] has passed; then check.
    Contacts with ``soft_ids`` (the foam floor) do not count as interpenetration."""
    import time

    t0 = time.perf_counter()
    dofs = _free_dofs(model, body_ids)
    check_every = max(1, int(round(0.02 / model.opt.timestep)))
    need = max(1, int(round(hold / (check_every * model.opt.timestep))))
    calm, steps, at_rest = 0, 0, not dofs.size
    max_steps = int(max_time / model.opt.timestep)
    while not at_rest and steps < max_steps:
        for _ in range(check_every):
            mujoco.mj_step(model, data)
        steps += check_every
        v = data.qvel[dofs].reshape(-1, 6)
        still = np.all(np.linalg.norm(v[:, :3], axis=1) < lin_tol) and \
            np.all(np.linalg.norm(v[:, 3:], axis=1) < ang_tol)
        calm = calm + 1 if still else 0
        at_rest = calm >= need
    mujoco.mj_forward(model, data)
    lowest = min((geom_lowest_z(model, data, g) for g in geom_ids), default=0.0)
    return SettleReport(sim_time=steps * model.opt.timestep, steps=steps,
                        wall_time=time.perf_counter() - t0, at_rest=at_rest, lowest_z=lowest,
                        max_penetration=max_penetration(data, geom_ids, soft_ids),
                        warnings=warnings_of(data))


def max_penetration(data: mujoco.MjData, geom_ids: AbstractSet[int],
                    ignore: AbstractSet[int] = frozenset()) -> float:
    """Deepest penetration (−dist, ≥ 0) [m] of any contact involving a geom in ``geom_ids``
    and none in ``ignore``."""
    n = data.ncon
    if n == 0 or not geom_ids:
        return 0.0
    ids = np.fromiter(geom_ids, dtype=np.int64)
    c = data.contact
    g1, g2 = c.geom1[:n], c.geom2[:n]
    mine = np.isin(g1, ids) | np.isin(g2, ids)
    if ignore:
        skip = np.fromiter(ignore, dtype=np.int64)
        mine &= ~(np.isin(g1, skip) | np.isin(g2, skip))
    return float(max(0.0, -c.dist[:n][mine].min())) if mine.any() else 0.0


def _free_dofs(model: mujoco.MjModel, body_ids: list[int]) -> NDArray[np.int64]:
    dofs: list[int] = []
    for b in body_ids:
        j = model.body_jntadr[b]
        if j >= 0 and model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
            a = model.jnt_dofadr[j]
            dofs.extend(range(a, a + 6))
    return np.asarray(dofs, dtype=np.int64)
