"""Arm kinematics on Pinocchio: TCP forward kinematics, Jacobians, limits and a general IK.

Embodiment-agnostic: a URDF, the name of its TCP frame and the arm joints are all it needs. The
other joints of the URDF (a hand's fingers) are locked at a reference configuration, so the
model here has exactly the arm's degrees of freedom, in the order of ``arm_joints``.

Poses are 4×4 numpy matrices ``T_world_frame`` [m]; the world frame is the URDF's root frame
moved by ``base_pose`` (T_world_base). Configurations are (n,) arrays [rad] (or [m] for a
prismatic arm joint).

IK (:mod:`ega.robot.ik`): damped least squares on the SE(3) log error, clipped to the joint limits,
first from the seed, then from random configurations within the limits.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from functools import cached_property
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ega.errors import EgaError, InputError, UnknownNameError
from ega.robot.ik import IKOptions, IKResult, solve_dls

__all__ = ["RESTARTS", "IKOptions", "IKResult", "Kinematics"]

RESTARTS = ("random", "sampled")
"""How :meth:`Kinematics.ik` restarts after the seed: uniform random configurations, or the
sampled configurations whose TCP is near the target (:mod:`ega.robot.reach`)."""


class Kinematics:
    """Forward and inverse kinematics of an arm's TCP.

    Args:
        urdf_path: the robot's URDF (primitive or mesh geometry; ``package_dirs`` resolves
            ``package://`` meshes).
        tcp_frame: the TCP frame's name in the URDF.
        arm_joints: the arm's joints, in kinematic order; default: every joint of the URDF.
        base_pose: (4, 4) T_world_base, where the URDF root stands; default identity.
        locked: positions of the other (locked) joints [rad or m]; default 0 or their lower
            limit when 0 lies outside.
        package_dirs: directories that hold ``package://`` roots.
        options: default IK tuning.
    """

    def __init__(
        self,
        urdf_path: str | Path,
        tcp_frame: str = "tcp",
        arm_joints: Sequence[str] | None = None,
        base_pose: ArrayLike | None = None,
        locked: Mapping[str, float] | None = None,
        package_dirs: Sequence[str | Path] = (),
        options: IKOptions | None = None,
    ) -> None:
        self.urdf_path = Path(urdf_path)
        if not self.urdf_path.is_file():
            raise InputError(str(self.urdf_path), "urdf_path", "no such file")
        self.package_dirs = [str(p) for p in package_dirs]
        try:
            full = pin.buildModelFromUrdf(str(self.urdf_path))
        except Exception as exc:
            raise InputError(str(self.urdf_path), "urdf", f"Pinocchio cannot load it: {exc}") \
                from None
        self.full_model = full
        names = [full.names[i] for i in range(1, full.njoints)]
        if arm_joints is None:
            arm_joints = names
        self.arm_joints: tuple[str, ...] = tuple(arm_joints)
        for n in self.arm_joints:
            if n not in names:
                raise UnknownNameError(f"joint of {self.urdf_path.name}", n, names)
        q_ref = self._reference(locked or {})
        lock_ids = [full.getJointId(n) for n in names if n not in self.arm_joints]
        self._lock_ids = lock_ids
        self._q_ref_full = q_ref
        self.model = pin.buildReducedModel(full, lock_ids, q_ref) if lock_ids else full
        order = [self.model.names[i] for i in range(1, self.model.njoints)]
        if order != list(self.arm_joints):
            raise EgaError(f"{self.urdf_path.name}: arm_joints must follow the kinematic "
                           f"order {order}, got {list(self.arm_joints)}")
        if not self.model.existFrame(tcp_frame):
            frames = sorted({f.name for f in self.model.frames})
            raise UnknownNameError(f"frame of {self.urdf_path.name}", tcp_frame, frames)
        self.tcp_frame = tcp_frame
        self._fid = self.model.getFrameId(tcp_frame)
        self.data = self.model.createData()
        self.base_pose = np.eye(4) if base_pose is None else np.asarray(base_pose, float)
        self._base = pin.SE3(self.base_pose)
        self._base_inv = self._base.inverse()
        self.options = options or IKOptions()
        self.lower = np.array(self.model.lowerPositionLimit, dtype=float)
        self.upper = np.array(self.model.upperPositionLimit, dtype=float)
        self.velocity_limits = np.array(self.model.velocityLimit, dtype=float)
        self._eye6 = np.eye(6)

    def _reference(self, locked: Mapping[str, float]) -> NDArray[np.float64]:
        full = self.full_model
        q = pin.neutral(full)
        lo, hi = full.lowerPositionLimit, full.upperPositionLimit
        q = np.clip(q, lo, hi)
        for name, value in locked.items():
            if not full.existJointName(name):
                valid = [full.names[i] for i in range(1, full.njoints)]
                raise UnknownNameError(f"joint of {self.urdf_path.name}", name, valid)
            q[full.joints[full.getJointId(name)].idx_q] = value
        return q

    # --- basic queries ---------------------------------------------------------------------

    @property
    def nq(self) -> int:
        """Number of arm joints."""
        return self.model.nq

    @property
    def locked_positions(self) -> dict[str, float]:
        """Positions of the locked (non-arm) one-coordinate joints, by name [rad or m]."""
        full = self.full_model
        out = {}
        for i in range(1, full.njoints):
            name, joint = full.names[i], full.joints[i]
            if name not in self.arm_joints and joint.nq == 1:
                out[name] = float(self._q_ref_full[joint.idx_q])
        return out

    @property
    def joint_limits(self) -> NDArray[np.float64]:
        """(n, 2) lower and upper joint limits [rad]."""
        return np.stack([self.lower, self.upper], axis=1)

    def within_limits(self, q: ArrayLike, tol: float = 1e-9) -> bool:
        """True when every joint of ``q`` lies within its limits (± ``tol``)."""
        q = np.asarray(q, float)
        return bool(np.all(q >= self.lower - tol) and np.all(q <= self.upper + tol))

    def clip(self, q: ArrayLike) -> NDArray[np.float64]:
        """``q`` clipped to the joint limits [rad]."""
        return np.clip(np.asarray(q, float), self.lower, self.upper)

    def random_configuration(self, rng: np.random.Generator | None = None,
                             n: int | None = None) -> NDArray[np.float64]:
        """Uniform random configuration(s) within the limits: (n_joints,) or (n, n_joints)."""
        rng = rng or np.random.default_rng()
        shape = (self.nq,) if n is None else (n, self.nq)
        return self.lower + rng.random(shape) * (self.upper - self.lower)

    def _check_q(self, q: ArrayLike) -> NDArray[np.float64]:
        q = np.asarray(q, dtype=float).reshape(-1)
        if q.shape != (self.nq,):
            raise EgaError(f"expected {self.nq} joint values for {list(self.arm_joints)}, "
                           f"got {q.shape[0]}")
        return q

    # --- forward kinematics ----------------------------------------------------------------

    def frame_pose(self, q: ArrayLike, frame: str | None = None) -> NDArray[np.float64]:
        """(4, 4) T_world_frame at ``q`` (the TCP by default) [m]."""
        fid = self._frame_id(frame)
        pin.forwardKinematics(self.model, self.data, self._check_q(q))
        pin.updateFramePlacement(self.model, self.data, fid)
        return (self._base * self.data.oMf[fid]).homogeneous

    def fk(self, q: ArrayLike) -> NDArray[np.float64]:
        """(4, 4) T_world_tcp at ``q`` [m]."""
        return self.frame_pose(q)

    def jacobian(self, q: ArrayLike, frame: str | None = None,
                 reference: str = "world") -> NDArray[np.float64]:
        """(6, n) frame Jacobian, rows (linear [m/rad], angular [rad/rad]).

        ``reference``: ``"world"`` (velocity of the frame origin, world-aligned axes —
        pinocchio's LOCAL_WORLD_ALIGNED), ``"local"`` (the frame's own axes).
        """
        refs = {"world": pin.LOCAL_WORLD_ALIGNED, "local": pin.LOCAL}
        if reference not in refs:
            raise UnknownNameError("Jacobian reference", reference, refs)
        J = pin.computeFrameJacobian(self.model, self.data, self._check_q(q),
                                     self._frame_id(frame), refs[reference])
        if reference == "world":
            R = self.base_pose[:3, :3]
            J = np.vstack([R @ J[:3], R @ J[3:]])
        return np.array(J)

    def _frame_id(self, frame: str | None) -> int:
        if frame is None:
            return self._fid
        if not self.model.existFrame(frame):
            raise UnknownNameError(f"frame of {self.urdf_path.name}", frame,
                                   sorted({f.name for f in self.model.frames}))
        return self.model.getFrameId(frame)

    # --- inverse kinematics ----------------------------------------------------------------

    def ik(
        self,
        target: ArrayLike,
        seed: ArrayLike | None = None,
        *,
        position_tolerance: float | None = None,
        orientation_tolerance: float | None = None,
        max_attempts: int | None = None,
        rng: np.random.Generator | int | None = None,
        options: IKOptions | None = None,
        restarts: str = "random",
    ) -> IKResult:
        """A configuration whose TCP reaches ``target`` (4×4 T_world_tcp).

        Tries the seed first (the current configuration: solutions near it are preferred),
        then random configurations within the limits (:func:`ega.robot.ik.solve_dls`), or, with
        ``restarts="sampled"``, the sampled configurations whose TCP is near the target
        (:mod:`ega.robot.reach`; none near it: the seed alone, a fast "unreachable"). Joints with
        more than one turn of range are wrapped by ±2π towards the seed when that stays within
        the limits. On failure, returns the attempt with the smallest error.

        Args:
            target: (4, 4) desired T_world_tcp [m].
            seed: (n,) starting configuration [rad]; default the middle of the limits.
            position_tolerance: accepted position error [m] (default ``options``).
            orientation_tolerance: accepted orientation error [rad] (default ``options``).
            max_attempts: starting configurations, 1 = the seed only (default ``options``).
            rng: random generator or seed for the restarts (default: seeded from the target,
                so a solve is reproducible).
            options: IK tuning for this call (default :attr:`options`).
            restarts: ``"random"`` or ``"sampled"``.
        """
        if restarts not in RESTARTS:
            raise UnknownNameError("IK restarts", restarts, list(RESTARTS))
        o = options or self.options
        o = replace(
            o,
            position_tolerance=o.position_tolerance if position_tolerance is None
            else position_tolerance,
            orientation_tolerance=o.orientation_tolerance if orientation_tolerance is None
            else orientation_tolerance,
            max_attempts=o.max_attempts if max_attempts is None else max_attempts,
        )
        T = np.asarray(target, dtype=float)
        if T.shape != (4, 4):
            raise EgaError(f"IK target must be a 4×4 pose, got shape {T.shape}")
        q_seed = 0.5 * (self.lower + self.upper) if seed is None else self.clip(self._check_q(seed))
        M_target = self._base_inv * pin.SE3(T[:3, :3], T[:3, 3])
        near: Callable[[], NDArray[np.float64]] | None = None
        if restarts == "sampled":
            from ega.robot.reach import reach_samples

            k = o.max_attempts - 1
            near = lambda: reach_samples(self).near(T, k)  # noqa: E731  (only if the seed fails)
        return solve_dls(self.model, self.data, self._fid, M_target, q_seed, self.lower,
                         self.upper, o, rng, near)

    # --- collision geometry ----------------------------------------------------------------

    @cached_property
    def collision_model(self) -> pin.GeometryModel:
        """The URDF's collision geometry on the arm model, with every pair of geometries on
        non-adjacent joints registered (self-collision); adjacent links overlap by design."""
        try:
            geom = pin.buildGeomFromUrdf(self.full_model, str(self.urdf_path), pin.COLLISION,
                                         package_dirs=self.package_dirs)
        except Exception as exc:
            raise InputError(str(self.urdf_path), "collision",
                             f"Pinocchio cannot load the collision geometry: {exc}") from None
        if self._lock_ids:
            _, geom = pin.buildReducedModel(self.full_model, geom, self._lock_ids,
                                            self._q_ref_full)
        parents = self.model.parents
        objs = geom.geometryObjects
        for a in range(len(objs)):
            for b in range(a + 1, len(objs)):
                ja, jb = objs[a].parentJoint, objs[b].parentJoint
                if ja == jb or parents[ja] == jb or parents[jb] == ja:
                    continue
                geom.addCollisionPair(pin.CollisionPair(a, b))
        return geom

    @cached_property
    def _collision_data(self) -> pin.GeometryData:
        return pin.GeometryData(self.collision_model)

    def self_collision(self, q: ArrayLike) -> bool:
        """True when two non-adjacent links' collision geometries intersect at ``q``."""
        return bool(pin.computeCollisions(self.model, self.data, self.collision_model,
                                          self._collision_data, self._check_q(q), True))
