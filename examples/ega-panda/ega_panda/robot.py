"""The ``panda`` embodiment: a Franka Emika Panda (7 DOF) with the Franka Hand.

VF1/VF2 are the two fingers (``panda_leftfinger`` on +X_TCP, ``panda_rightfinger`` on −X_TCP):
an opposition maps onto the hand's TCP frame one to one; the hand is symmetric about its ZY
plane, so X_TCP and −X_TCP are the same grasp. Pinocchio and MuJoCo are imported only when
:attr:`Panda.kinematics` or :meth:`Panda.simulation` is first used.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from ega.api import GraspCapabilities, Oppositions
from numpy.typing import NDArray

from ega_panda import params as P

if TYPE_CHECKING:
    from ega.api import SimulationInterface

    from ega_panda.kinematics import PandaKinematics

NAME = "panda"
SUMMARY = "Franka Emika Panda (7 DOF) + Franka Hand (80 mm), from example-robot-data; EGA 1–4"

CAPABILITIES = GraspCapabilities(
    ega_types=frozenset({1, 2, 3, 4}),
    max_aperture=P.MAX_APERTURE,
    pinch_aperture=P.PINCH_APERTURE,
    grasp_depth=P.GRASP_DEPTH,
    approach_distance=P.APPROACH_DISTANCE,
    symmetric=True,
)

BASE_POSE = np.eye(4)
"""T_world_base: ``panda_link0`` on the floor at the world origin, facing +x, beside (behind)
the workspace; the stereo rig looks at the workspace from the other side."""

WORKSPACE = np.array([[0.30, -0.20, 0.0], [0.60, 0.20, 0.20]])
"""[[x_min, y_min, z_min], [x_max, y_max, z_max]] in the world frame [m]: where objects may lie
(on the floor in front of the robot); top-down grasps are reachable throughout."""


@dataclass(eq=False)
class Panda:
    """The Panda embodiment (satisfies :class:`ega.sim.embodiment.SimulatedEmbodiment`).

    Attributes:
        name: ``"panda"``.
        capabilities: EGA 1–4, apertures [0, 0.08] m, pinch 0.03 m, grasp depth 9.5 mm.
        tcp_frame: the TCP frame's name in both models (``tcp``).
        arm_joints: the seven arm joints, base to flange.
        home: (7,) home configuration [rad].
        joint_limits: (7, 2) joint position limits [rad] (Franka).
        joint_speeds: (7,) maximum joint speeds [rad/s] (Franka).
        base_pose: (4, 4) T_world_base.
        workspace: (2, 3) min/max corners of the object workspace in the world [m].
    """

    name: str = NAME
    capabilities: GraspCapabilities = CAPABILITIES
    tcp_frame: str = "tcp"
    arm_joints: tuple[str, ...] = P.ARM_JOINTS
    home: NDArray[np.float64] = field(default_factory=lambda: np.array(P.HOME))
    joint_limits: NDArray[np.float64] = field(default_factory=lambda: np.array(P.JOINT_LIMITS))
    joint_speeds: NDArray[np.float64] = field(default_factory=lambda: np.array(P.JOINT_SPEEDS))
    base_pose: NDArray[np.float64] = field(default_factory=lambda: BASE_POSE.copy())
    workspace: NDArray[np.float64] = field(default_factory=lambda: WORKSPACE.copy())
    _by_aperture: dict[float, PandaKinematics] = field(default_factory=dict, repr=False)

    @property
    def urdf_path(self) -> Path:
        """The derived URDF (example-robot-data's Panda plus the ``tcp`` link)."""
        from ega_panda.model import urdf_path

        return urdf_path()

    @property
    def package_dirs(self) -> list[Path]:
        """Roots of the URDF's ``package://`` mesh URIs (example-robot-data's ``share``)."""
        from ega_panda.model import share_dir

        return [share_dir()]

    @property
    def mjcf_path(self) -> Path:
        """The model file MuJoCo starts from (the same derived URDF; :mod:`ega_panda.mjcf`
        completes it with ``MjSpec``)."""
        return self.urdf_path

    @cached_property
    def kinematics(self) -> PandaKinematics:
        """Pinocchio kinematics of the arm's TCP, fingers closed (world frame = ``base_pose``);
        built on first use."""
        return self.kinematics_at(0.0)

    def kinematics_at(self, aperture: float) -> PandaKinematics:
        """The arm with the fingers opened to ``aperture`` [m] (for the filters' collision
        checks; the TCP is the same for every aperture). Cached per aperture rounded to 1 mm."""
        from ega_panda.kinematics import PandaKinematics

        key = round(float(np.clip(aperture, 0.0, P.MAX_APERTURE)), 3)
        if key not in self._by_aperture:
            self._by_aperture[key] = PandaKinematics(
                self.urdf_path, tcp_frame=self.tcp_frame, arm_joints=self.arm_joints,
                base_pose=self.base_pose, package_dirs=self.package_dirs,
                locked={j: key / 2 for j in P.FINGER_JOINTS})
        return self._by_aperture[key]

    def simulation(self) -> SimulationInterface:
        """The robot in MuJoCo (:class:`ega.sim.embodiment.SimulationInterface`): attached at
        ``base_pose`` with prefix ``panda/``, at home with the fingers open; the two fingers as
        virtual fingers; the wrist F/T sensor; the drop zone; the world's default stereo rig."""
        from ega_panda.sim import simulation_interface

        return simulation_interface(self)

    def realise(self, oppositions: Oppositions) -> Oppositions:
        """One Franka Hand grasp per opposition it can do, with the TCP pose unchanged.

        Keeps EGA types in ``capabilities.ega_types``; drops encompassing (EGA 1) and
        inside-out (EGA 2) oppositions whose parents lie farther apart than the 80 mm opening;
        clips the apertures to [0, 0.08] m. ``source`` keeps the index of the core opposition.
        """
        from ega.api import parallel_gripper_grasps

        return parallel_gripper_grasps(oppositions, self.capabilities)
