"""The ``armar3`` embodiment: ARMAR-III's right arm (7 DOF) and five-finger pneumatic hand.

VF1 = the thumb, VF2 = index + middle (ring and pinky tucked). The hand is not symmetric about
its ZY plane (a thumb against two fingers), so every opposition is offered in both orientations,
the second rotated 180° about Z_TCP (paper §6, Fig. 17); EGA 2 (opening inside an object) is not
offered, as on the real robot. Pinocchio is imported only when the kinematics are first used.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ega.api import GraspCapabilities, MjcfNames, Oppositions, frame_poses
from ega.embodiments.armar3_hand import params as P
from ega.embodiments.armar3_hand.hand import HAND, HandModel
from ega.embodiments.armar3_hand.tree import TIP_SITES, hand, shoulder_position

if TYPE_CHECKING:
    from ega.api import SimulationInterface, SurfaceBox, TableConfig
    from ega.embodiments.armar3_hand.posture import PostureKinematics

MODEL_DIR = Path(__file__).parent / "model"
NAME = "armar3"
SUMMARY = ("ARMAR-III right arm (7 DOF) + five-finger pneumatic hand (11 joints, 6 actuators); "
           "VF1 thumb, VF2 index+middle; EGA 1, 3, 4 in both orientations")


def grasp_depth() -> float:
    """Distance along Z_TCP from the TCP to the fingertips when closed [m] (the pad centres
    are at the TCP; the tips 12 mm beyond, tilted inwards)."""
    T = frame_poses(hand(), HAND.closed_configuration())
    tcp = T["tcp"]
    z = tcp[:3, 2]
    return float(np.mean([(T[s][:3, 3] - tcp[:3, 3]) @ z for s in TIP_SITES.values()]))


CAPABILITIES = GraspCapabilities(
    ega_types=frozenset({1, 3, 4}),
    max_aperture=P.MAX_APERTURE,
    pinch_aperture=P.PINCH_APERTURE,
    grasp_depth=round(grasp_depth(), 4),
    approach_distance=P.APPROACH_DISTANCE,
    symmetric=False,
)

HOME = (-0.4, 0.7, 0.0, -1.5, 0.3, 0.0, 0.4)
"""Home configuration [rad]: upper arm forward and out, elbow bent 86°; the TCP at
(0.56, −0.39, 1.18) m, 0.33 m above the counter at the right edge of the workspace."""
REST = (-0.45, 0.15, -0.35, -1.2, 0.3, 0.0, 0.1)
"""The comfortable posture the IK's redundancy is resolved towards [rad]: mid-range shoulder,
elbow bent ~70°, wrist near centre (every joint well inside its limits)."""

BASE_POSE = np.eye(4)
"""T_world_base: the platform centre on the floor at the world origin, facing +x."""

WORKSPACE = np.array([[0.40, -0.40, P.COUNTER_HEIGHT], [0.58, -0.10, P.COUNTER_HEIGHT + 0.20]])
"""[[x_min, y_min, z_min], [x_max, y_max, z_max]] in the world [m]: where objects may lie on the
counter, in front of the right shoulder (y = −0.232): there a top-down grasp is reachable for
≈70 % of its yaws in at least one of its two orientations."""


def _rz180() -> NDArray[np.float64]:
    return np.diag([-1.0, -1.0, 1.0, 1.0])


@dataclass(frozen=True)
class MujocoNames(MjcfNames):
    """Names in ``armar3_hand.xml`` (:class:`ega.api.MjcfNames`; the F/T frame is the hand
    base, where Simox puts the sensor on Wrist 2), plus the hand's actuators.

    Attributes:
        hand_actuators: the six pneumatic actuators, ctrl = pressure fraction 0…1.
    """

    arm_actuators: tuple[str, ...] = P.ARM_JOINTS
    hand_actuators: tuple[str, ...] = P.ACTUATORS
    tool_bodies: tuple[str, ...] = (
        "hand_base", "palm1", "palm2", "thumb_proximal", "thumb_distal", "index_proximal",
        "index_distal", "middle_proximal", "middle_distal", "ring_proximal", "ring_distal",
        "pinky_proximal", "pinky_distal")


@dataclass(eq=False)
class Armar3Hand:
    """The ARMAR-III embodiment (satisfies :class:`ega.sim.embodiment.SimulatedEmbodiment`).

    Attributes:
        name: ``"armar3"``.
        capabilities: EGA 1, 3, 4; apertures up to 0.09 m; pinch 0.04 m; asymmetric.
        urdf_path, mjcf_path: the model files (package data).
        tcp_frame: the TCP frame's name in both models.
        arm_joints: the seven arm joint names, shoulder to wrist.
        home: (7,) home configuration [rad].
        rest: (7,) the posture IK solutions are drawn towards [rad].
        joint_limits: (7, 2) lower/upper joint limits [rad] (Simox).
        joint_speeds: (7,) joint speed limits [rad/s] (Simox: 1 rad/s).
        base_pose: (4, 4) T_world_base.
        workspace: (2, 3) min/max corners of the object workspace on the counter [m].
        hand: the virtual-finger view of the hand (aperture, preshapes, pressures).
        mujoco: the MJCF's names for attaching and sensing.
    """

    name: str = NAME
    capabilities: GraspCapabilities = CAPABILITIES
    urdf_path: Path = MODEL_DIR / "armar3_hand.urdf"
    mjcf_path: Path = MODEL_DIR / "armar3_hand.xml"
    tcp_frame: str = "tcp"
    arm_joints: tuple[str, ...] = P.ARM_JOINTS
    home: NDArray[np.float64] = field(default_factory=lambda: np.array(HOME))
    rest: NDArray[np.float64] = field(default_factory=lambda: np.array(REST))
    joint_limits: NDArray[np.float64] = field(default_factory=lambda: np.array(P.JOINT_LIMITS))
    joint_speeds: NDArray[np.float64] = field(
        default_factory=lambda: np.full(7, P.JOINT_SPEED))
    base_pose: NDArray[np.float64] = field(default_factory=lambda: BASE_POSE.copy())
    workspace: NDArray[np.float64] = field(default_factory=lambda: WORKSPACE.copy())
    hand: HandModel = HAND
    mujoco: MujocoNames = field(default_factory=MujocoNames)
    _by_aperture: dict[float, PostureKinematics] = field(default_factory=dict, repr=False)

    @property
    def shoulder(self) -> NDArray[np.float64]:
        """(3,) the right shoulder centre in the world [m]."""
        return (self.base_pose @ np.array([*shoulder_position(), 1.0]))[:3]

    @cached_property
    def kinematics(self) -> PostureKinematics:
        """Pinocchio kinematics of the arm's TCP with the hand fully open (world frame =
        ``base_pose``); IK resolves the redundancy towards :attr:`rest`. Built on first use."""
        return self.kinematics_at(self.hand.open_aperture)

    def kinematics_at(self, aperture: float) -> PostureKinematics:
        """The arm with the hand preshaped to ``aperture`` [m] (for collision checking; the TCP
        is the same for every aperture). Cached per aperture rounded to 1 mm."""
        from ega.embodiments.armar3_hand.posture import PostureKinematics

        key = round(float(np.clip(aperture, self.hand.closed_aperture, self.hand.open_aperture)),
                    3)
        if key not in self._by_aperture:
            self._by_aperture[key] = PostureKinematics(
                self.urdf_path, tcp_frame=self.tcp_frame, arm_joints=self.arm_joints,
                base_pose=self.base_pose, locked=self.hand.configuration(key), rest=self.rest)
        return self._by_aperture[key]

    def counter(self) -> TableConfig:
        """The kitchen counter the robot works at, as the scene's ``table`` (world frame)."""
        from ega.embodiments.armar3_hand.sim import counter

        return counter(self)

    def surfaces(self) -> tuple[SurfaceBox, ...]:
        """Known surfaces for the collision filters: the floor and the counter top."""
        from ega.api import FLOOR
        from ega.embodiments.armar3_hand.sim import counter_surface

        return (FLOOR, counter_surface(self))

    def simulation(self) -> SimulationInterface:
        """The robot in MuJoCo (:class:`ega.sim.embodiment.SimulationInterface`): attached at
        ``base_pose`` with prefix ``armar3/``, at home with the hand open; the thumb against
        index + middle as virtual fingers; the wrist F/T sensor; the counter's drop zone; the
        head stereo cameras."""
        from ega.embodiments.armar3_hand.sim import simulation_interface

        return simulation_interface(self)

    def realise(self, oppositions: Oppositions) -> Oppositions:
        """Two hand grasps per opposition the hand can do: the TCP pose unchanged (thumb on the
        −X_TCP side) and rotated 180° about Z_TCP (thumb on +X_TCP), interleaved.

        Keeps EGA types in ``capabilities.ega_types`` (no EGA 2); drops encompassing grasps
        (EGA 1) whose parents lie farther apart than ``max_aperture``; clips apertures to
        [closed, max] of the hand. ``source`` keeps the index of the core opposition.
        """
        cap = self.capabilities
        keep = np.isin(oppositions.ega, sorted(cap.ega_types))
        keep &= (oppositions.ega != 1) | (oppositions.parent_distance <= cap.max_aperture)
        idx = np.repeat(np.flatnonzero(keep), 2)
        out = oppositions.take(idx)
        tcp = out.tcp.copy()
        tcp[1::2] = tcp[1::2] @ _rz180()
        ap = np.clip(out.aperture, self.hand.closed_aperture, cap.max_aperture)
        return Oppositions(**{**out.__dict__, "tcp": tcp, "aperture": ap})

