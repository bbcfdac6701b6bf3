"""A free-floating hand: any simulated embodiment's hand without its arm, as VGN simulates its
gripper (Breyer et al. 2020), so that benchmark figures compare with theirs
(``ega bench ... --free-gripper``).

``FreeHand(embodiment)`` is itself a :class:`~ega.sim.embodiment.SimulatedEmbodiment`, named
``<name>+free``: the same capabilities, virtual-finger mapping, hand interface, F/T sensor,
workspace, drop zone, rig, table and thresholds, but its "arm" is a virtual chain of six joints
fixed in the world (prismatic x, y, z, then revolute yaw, pitch, roll about axes through the
TCP; see :mod:`ega.sim.free_hand_models`) carrying only the bodies on the tool side of the
embodiment's last arm joint. Outcome and collision sensing work unchanged: the hand, its
sensor and its tool bodies are the embodiment's own.
"""

from __future__ import annotations

import dataclasses
import math
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ega.geometry.oppositions import Oppositions
from ega.sim.cache import write_cached
from ega.sim.embodiment import SimulatedEmbodiment, kinematics_at, require_simulated
from ega.sim.free_hand_models import (
    HAND_PREFIX,
    PRISMATIC,
    VIRTUAL_JOINTS,
    RobotProbe,
    hand_spec,
    hand_subtree,
    hand_urdf,
    probe_robot,
    urdf_root_to_tcp,
)
from ega.specs import GraspCapabilities

if TYPE_CHECKING:
    from ega.robot.kinematics import Kinematics
    from ega.sim.embodiment import SimulationInterface

SUFFIX = "+free"
"""Appended to the wrapped embodiment's name."""
POSITION_MARGIN = 0.5
"""The prismatic joints reach this far beyond the workspace, the drop pose and home [m]."""
ROTATION_LIMITS = ((-2 * math.pi, 2 * math.pi), (-math.pi, math.pi), (-2 * math.pi, 2 * math.pi))
"""Yaw, pitch, roll limits [rad]: generous, so IK and the planner are never boxed in."""
LINEAR_SPEED, ANGULAR_SPEED = 1.0, math.pi
"""Joint speed limits of the virtual chain [m/s], [rad/s] (the executor uses a fraction)."""
HOME_CLEARANCE = 0.10
"""Home TCP at least this far above the top of the workspace [m]."""


class FreeHand:
    """``embodiment``'s hand on a virtual 6-DOF chain (see the module docstring).

    Args:
        embodiment: any :class:`~ega.sim.embodiment.SimulatedEmbodiment`.

    Attributes:
        wrapped: the embodiment.
        name: ``<wrapped name>+free``.
        arm_joints: :data:`~ega.sim.free_hand_models.VIRTUAL_JOINTS`.
        base_pose: identity (the chain's origin is the world origin).
        joint_limits: (6, 2) [m] and [rad].
        home: (6,) TCP where the wrapped robot holds it at home (at least
            :data:`HOME_CLEARANCE` above the workspace), pointing straight down, X_TCP along
            world x.
    """

    def __init__(self, embodiment: object) -> None:
        self.wrapped: SimulatedEmbodiment = require_simulated(embodiment)
        self.name = f"{self.wrapped.name}{SUFFIX}"
        self.arm_joints = VIRTUAL_JOINTS
        self.base_pose = np.eye(4)
        self.joint_speeds = np.array([LINEAR_SPEED] * PRISMATIC
                                     + [ANGULAR_SPEED] * (len(VIRTUAL_JOINTS) - PRISMATIC))
        self._by_aperture: dict[float, Kinematics] = {}

    # --- what is the wrapped embodiment's --------------------------------------------------

    @property
    def capabilities(self) -> GraspCapabilities:
        """The wrapped embodiment's."""
        return self.wrapped.capabilities

    @property
    def tcp_frame(self) -> str:
        """The wrapped embodiment's TCP frame."""
        return self.wrapped.tcp_frame

    @property
    def workspace(self) -> NDArray[np.float64]:
        """(2, 3) the wrapped embodiment's workspace [m]."""
        return np.asarray(self.wrapped.workspace, float)

    @property
    def summary(self) -> str:
        """One line."""
        return f"the hand of {self.wrapped.name} floating on a virtual 6-DOF chain (no arm)"

    def realise(self, oppositions: Oppositions) -> Oppositions:
        """The wrapped embodiment's virtual-finger mapping."""
        return self.wrapped.realise(oppositions)

    # --- the virtual chain -----------------------------------------------------------------

    @cached_property
    def _wrapped_home_tcp(self) -> NDArray[np.float64]:
        return self.wrapped.kinematics.fk(np.asarray(self.wrapped.home, float))

    @cached_property
    def _sim(self) -> SimulationInterface:
        return self.wrapped.simulation()

    @cached_property
    def joint_limits(self) -> NDArray[np.float64]:
        """(6, 2) lower/upper limits: positions [m] (workspace, drop pose and home TCP ±
        :data:`POSITION_MARGIN`), rotations [rad] (:data:`ROTATION_LIMITS`)."""
        points = np.vstack([self.workspace, self._sim.drop_tcp[:3, 3],
                            self._wrapped_home_tcp[:3, 3]])
        lo, hi = points.min(axis=0) - POSITION_MARGIN, points.max(axis=0) + POSITION_MARGIN
        return np.vstack([np.column_stack([lo, hi]), np.array(ROTATION_LIMITS)])

    @cached_property
    def home(self) -> NDArray[np.float64]:
        """(6,) home configuration [m, rad] (see the class docstring)."""
        p = self._wrapped_home_tcp[:3, 3].copy()
        p[2] = max(p[2], float(self.workspace[1, 2]) + HOME_CLEARANCE)
        return np.concatenate([p, np.zeros(3)])

    @cached_property
    def _probe(self) -> RobotProbe:
        s = self.wrapped.simulation()
        return probe_robot(s.attachment, s.arm_joints, s.arm_actuators, s.tcp_site)

    # --- kinematics ------------------------------------------------------------------------

    @property
    def urdf_path(self) -> Path:
        """The generated URDF (in a cache directory; same content, same file)."""
        return self._urdf[0]

    @cached_property
    def _urdf(self) -> tuple[Path, frozenset[str]]:
        """(the URDF's path, the names of the hand's joints in it)."""
        import xml.etree.ElementTree as ET

        kin = self.wrapped.kinematics
        last = kin.arm_joints[-1]
        root, _, joints = hand_subtree(ET.parse(kin.urdf_path).getroot(), last)
        T = urdf_root_to_tcp(kin.full_model, root, self.tcp_frame, kin.locked_positions)
        text = hand_urdf(kin.urdf_path, last, T, self.joint_limits, self.joint_speeds,
                         self.name)
        path = write_cached(text, "free-hand", self.name, ".urdf")  # in the user cache
        return path, frozenset(j.get("name", "") for j in joints)

    def _kinematics(self, locked: dict[str, float]) -> Kinematics:
        from ega.robot.kinematics import Kinematics

        return Kinematics(self.urdf_path, tcp_frame=self.tcp_frame, arm_joints=VIRTUAL_JOINTS,
                          base_pose=self.base_pose, locked=locked,
                          package_dirs=self.wrapped.kinematics.package_dirs)

    @cached_property
    def kinematics(self) -> Kinematics:
        """Pinocchio kinematics of the TCP on the virtual chain (hand joints locked where the
        wrapped embodiment's kinematics locks them)."""
        return self._kinematics(self._hand_locked(self.wrapped.kinematics))

    def kinematics_at(self, aperture: float) -> Kinematics:
        """The chain with the hand preshaped to ``aperture`` [m] as the wrapped embodiment's
        ``kinematics_at`` preshapes it; cached per aperture rounded to 1 mm."""
        key = round(float(aperture), 3)
        if key not in self._by_aperture:
            own = kinematics_at(self.wrapped)(key)
            self._by_aperture[key] = self._kinematics(self._hand_locked(own))
        return self._by_aperture[key]

    def _hand_locked(self, kin: Kinematics) -> dict[str, float]:
        """The locked positions of ``kin`` (a wrapped kinematics) for the hand's joints."""
        hand = self._urdf[1]
        return {k: v for k, v in kin.locked_positions.items() if k in hand}

    # --- simulation ------------------------------------------------------------------------

    def simulation(self) -> SimulationInterface:
        """The wrapped embodiment's :class:`SimulationInterface` with the free hand as the
        robot (the hand's names prefixed with :data:`~ega.sim.free_hand_models.HAND_PREFIX`):
        a new ``MjSpec`` each call, the chain's position actuators as the arm, the
        world origin as base pose, and an ``init`` that puts the chain at home and the hand
        as the wrapped ``init`` puts it."""
        from ega.sim.builder import RobotAttachment

        src = self.wrapped.simulation()
        probe = self._probe
        spec = hand_spec(src.attachment.spec(), probe.hand_body, src.arm_joints,
                         src.arm_actuators, probe.T_body_tcp, self.joint_limits,
                         probe.hand_mass)
        h = HAND_PREFIX
        attachment = RobotAttachment(spec, np.eye(4), src.prefix, _Init(
            src.prefix, self.home, {h + k: v for k, v in probe.hand_qpos.items()},
            {h + k: v for k, v in probe.hand_ctrl.items()}))
        hand = dataclasses.replace(src.hand, actuators=tuple(h + a for a in src.hand.actuators),
                                   joints=tuple(h + j for j in src.hand.joints))
        return dataclasses.replace(
            src, attachment=attachment, arm_joints=VIRTUAL_JOINTS, arm_actuators=VIRTUAL_JOINTS,
            tcp_site=h + src.tcp_site, hand=hand, ft_site=h + src.ft_site,
            force_sensor=h + src.force_sensor, torque_sensor=h + src.torque_sensor,
            tool_bodies=tuple(h + b for b in src.tool_bodies))


@dataclasses.dataclass(frozen=True)
class _Init:
    """``init(model, data)`` of the free hand: chain at and commanded to ``home``; hand joints
    and controls as the wrapped robot's ``init`` left them (by name, without prefix)."""

    prefix: str
    home: NDArray[np.float64]
    hand_qpos: dict[str, float]
    hand_ctrl: dict[str, float]

    def __call__(self, model: Any, data: Any) -> None:
        p = self.prefix
        for name, q in zip(VIRTUAL_JOINTS, self.home, strict=True):
            data.qpos[model.joint(p + name).qposadr[0]] = q
            data.ctrl[model.actuator(p + name).id] = q
        for name, q in self.hand_qpos.items():
            data.qpos[model.joint(p + name).qposadr[0]] = q
        for name, c in self.hand_ctrl.items():
            data.ctrl[model.actuator(p + name).id] = c
