"""The ``rx60_parallel`` embodiment: a Stäubli RX60 with a Schunk PowerCube PG70 gripper.

VF1/VF2 are the two jaws: an opposition maps onto the gripper's TCP frame one to one (the
gripper is symmetric about its ZY plane, so X_TCP and −X_TCP are the same grasp). Pinocchio is
imported only when :attr:`Rx60Parallel.kinematics` is first used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ega.api import GraspCapabilities, MjcfNames, Oppositions
from ega.embodiments.rx60_parallel import params as P

if TYPE_CHECKING:
    from ega.api import Kinematics, SimulationInterface

MODEL_DIR = Path(__file__).parent / "model"

NAME = "rx60_parallel"
SUMMARY = "Stäubli RX60 (6 DOF) + F/T sensor + Schunk PG70 parallel gripper (68 mm); EGA 1–4"

CAPABILITIES = GraspCapabilities(
    ega_types=frozenset({1, 2, 3, 4}),
    max_aperture=P.MAX_APERTURE,
    pinch_aperture=P.PINCH_APERTURE,
    grasp_depth=P.GRASP_DEPTH,
    approach_distance=P.APPROACH_DISTANCE,
    symmetric=True,
)

HOME = (0.0, 0.5, 1.1, 0.0, math.pi - 1.6, 0.0)
"""Home configuration [rad]: the TCP 0.45 m in front of the base and 0.34 m above the floor
(above the middle of the workspace), Z_TCP pointing straight down (q2 + q3 + q5 = π), the jaws
opening along the world x axis."""

BASE_POSE = np.eye(4)
"""T_world_base: the base stands on the floor at the world origin, J1 axis vertical, facing +x."""

WORKSPACE = np.array([[0.30, -0.20, 0.0], [0.55, 0.20, 0.20]])
"""[[x_min, y_min, z_min], [x_max, y_max, z_max]] in the world frame [m]: where objects may lie
(on the floor in front of the robot); top-down grasps are reachable throughout."""


@dataclass(frozen=True)
class GripperInterface:
    """How to command and read the PG70 in the MJCF (names before any attach prefix).

    Attributes:
        actuator: the one gripper actuator; its control is an aperture target [m].
        close_ctrl: control that closes with the constant ``grip_force`` [m].
        open_ctrl: control that opens with the constant ``grip_force`` [m].
        grip_force: the force each jaw pushes with once blocked [N].
        aperture_sensor: ``tendonpos`` sensor = distance between the pads [m].
        jaw_joints: the two slide joints (each 0 … ``max_aperture``/2 [m]).
        jaw_sensors: their ``jointpos`` sensors.
        closed_aperture: aperture when fully closed with nothing between the pads [m].
        open_aperture: aperture when fully open [m].
    """

    actuator: str = "gripper"
    close_ctrl: float = -P.GRIP_OVERDRIVE
    open_ctrl: float = P.MAX_APERTURE + P.GRIP_OVERDRIVE
    grip_force: float = P.GRIP_FORCE
    aperture_sensor: str = "aperture"
    jaw_joints: tuple[str, str] = ("jaw_left", "jaw_right")
    jaw_sensors: tuple[str, str] = ("jaw_left_pos", "jaw_right_pos")
    closed_aperture: float = 0.0
    open_aperture: float = P.MAX_APERTURE

    def aperture(self, jaw_positions: NDArray) -> float:
        """Aperture [m] from the two jaw joint positions [m] (each 0 when closed)."""
        q = np.asarray(jaw_positions, dtype=float)
        return float(q[0] + q[1])

    def preshape_ctrl(self, aperture: float) -> float:
        """Control that moves the jaws to ``aperture`` [m] (clipped to the stroke)."""
        return float(np.clip(aperture, self.closed_aperture, self.open_aperture))


@dataclass(frozen=True)
class MujocoNames(MjcfNames):
    """Names in ``rx60_parallel.xml`` (:class:`ega.api.MjcfNames`; the F/T frame is the PG70's
    bottom face)."""

    arm_actuators: tuple[str, ...] = P.ARM_JOINTS
    tool_bodies: tuple[str, ...] = ("pg70", "jaw_left_link", "jaw_right_link")


@dataclass(eq=False)
class Rx60Parallel:
    """The RX60 + PG70 embodiment (satisfies :class:`ega.sim.embodiment.SimulatedEmbodiment`).

    Attributes:
        name: ``"rx60_parallel"``.
        capabilities: EGA 1–4, apertures [0, 0.068] m, pinch 0.03 m, grasp depth 0.02 m.
        urdf_path, mjcf_path: the model files (package data).
        tcp_frame: the TCP frame's name in both models.
        arm_joints: the six arm joint names, base to flange.
        home: (6,) home configuration [rad].
        joint_limits: (6, 2) lower/upper joint limits [rad] (Stäubli manual).
        joint_speeds: (6,) nominal joint speeds [rad/s] (Stäubli manual).
        base_pose: (4, 4) T_world_base.
        workspace: (2, 3) min/max corners of the object workspace in the world [m].
        gripper: how to command and read the gripper in MuJoCo.
        mujoco: the MJCF's names for attaching and sensing.
    """

    name: str = NAME
    capabilities: GraspCapabilities = CAPABILITIES
    urdf_path: Path = MODEL_DIR / "rx60_parallel.urdf"
    mjcf_path: Path = MODEL_DIR / "rx60_parallel.xml"
    tcp_frame: str = "tcp"
    arm_joints: tuple[str, ...] = P.ARM_JOINTS
    home: NDArray[np.float64] = field(default_factory=lambda: np.array(HOME))
    joint_limits: NDArray[np.float64] = field(default_factory=lambda: np.array(P.JOINT_LIMITS))
    joint_speeds: NDArray[np.float64] = field(default_factory=lambda: np.array(P.JOINT_SPEEDS))
    base_pose: NDArray[np.float64] = field(default_factory=lambda: BASE_POSE.copy())
    workspace: NDArray[np.float64] = field(default_factory=lambda: WORKSPACE.copy())
    gripper: GripperInterface = field(default_factory=GripperInterface)
    mujoco: MujocoNames = field(default_factory=MujocoNames)
    _by_aperture: dict[float, Kinematics] = field(default_factory=dict, repr=False)

    @cached_property
    def kinematics(self) -> Kinematics:
        """Pinocchio kinematics of the arm (TCP frame, world frame = ``base_pose``); built on
        first use."""
        from ega.api import Kinematics

        return Kinematics(self.urdf_path, tcp_frame=self.tcp_frame, arm_joints=self.arm_joints,
                          base_pose=self.base_pose)

    def kinematics_at(self, aperture: float) -> Kinematics:
        """The arm with the PG70 opened to ``aperture`` [m] (each jaw at half of it, clipped to
        the stroke), for collision checking the tool as it will be preshaped; the TCP is the
        same for every aperture. Cached per aperture rounded to 1 mm.

        Without it the collision filter saw the jaws closed at the TCP, so the edge an EGA 3 or
        4 straddles (and anything between open fingers) was always a tool collision.
        """
        from ega.api import Kinematics

        g = self.gripper
        key = round(float(np.clip(aperture, g.closed_aperture, g.open_aperture)), 3)
        if key not in self._by_aperture:
            self._by_aperture[key] = Kinematics(
                self.urdf_path, tcp_frame=self.tcp_frame, arm_joints=self.arm_joints,
                base_pose=self.base_pose, locked={j: key / 2 for j in g.jaw_joints})
        return self._by_aperture[key]

    def simulation(self) -> SimulationInterface:
        """The robot in MuJoCo (:class:`ega.sim.embodiment.SimulationInterface`): attached at
        ``base_pose`` with prefix ``rx60/``, at home with the jaws open; the PG70 as virtual
        fingers; the wrist F/T sensor; the drop zone; the stereo rig beside the robot."""
        from ega.embodiments.rx60_parallel.sim import simulation_interface

        return simulation_interface(self)

    def realise(self, oppositions: Oppositions) -> Oppositions:
        """One PG70 grasp per opposition it can do, with the TCP pose unchanged.

        Keeps EGA types in ``capabilities.ega_types``; drops encompassing (EGA 1) and
        inside-out (EGA 2) oppositions whose parents lie farther apart than the 68 mm opening;
        clips the apertures to [0, 0.068] m. ``source`` keeps the index of the core opposition.
        """
        from ega.api import parallel_gripper_grasps

        return parallel_gripper_grasps(oppositions, self.capabilities)
