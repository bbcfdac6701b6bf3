"""What an embodiment gives so that the core can simulate, execute and sense its grasps.

:class:`SimulatedEmbodiment` extends :class:`ega.specs.Embodiment` with the robot's kinematics
and its MuJoCo binding, :class:`SimulationInterface`. Everything robot-specific the executor
(:mod:`ega.execution`) and the conformance suite (:mod:`ega.testing`) need is in there, by name;
the core never names a robot. Names are those of the robot's own MJCF, *without* the attach
prefix (the core adds :attr:`SimulationInterface.prefix`).

Requirements on the MJCF (checked by ``pytest -p ega.testing``):

- one position actuator per arm joint (ctrl = joint target [rad]); the executor time-
  parameterises every motion within :attr:`SimulatedEmbodiment.joint_speeds` (MuJoCo does not
  enforce speeds);
- hand actuators whose controls :class:`HandInterface` gives for close / open (with a constant,
  predefined force) and for a preshape to an aperture;
- a site at the TCP, equal to the URDF's TCP frame;
- a 3-axis ``force`` and a 3-axis ``torque`` sensor at a wrist site, on the body that carries
  the tool (they report the wrench on the tool side in the site frame). Robot bodies may use
  gravity compensation (it does not reach the sensor), so at rest with nothing held the sensor
  reads R_world_ftᵀ·(0, 0, +m_tool·g) and c_tool × that.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from ega.specs import Embodiment

if TYPE_CHECKING:
    from ega.execution.ftmonitor import CollisionThresholds
    from ega.robot.kinematics import Kinematics
    from ega.sim.builder import RobotAttachment
    from ega.sim.rig import RigConfig
    from ega.sim.scene import TableConfig, Workspace


@dataclass(frozen=True)
class HandInterface:
    """How to command a hand and read its virtual fingers' aperture from its own joints.

    Attributes:
        actuators: the hand's actuator names.
        close_ctrl: controls (one per actuator) that close with the constant grip force.
        open_ctrl: controls that open with the constant grip force.
        preshape: aperture [m] → controls that move the virtual fingers to that aperture.
        joints: the hand joints whose positions :attr:`aperture` reads.
        aperture: (len(joints),) joint positions [m or rad] → aperture [m] of the virtual
            fingers.
        closed_aperture: aperture when fully closed on nothing [m].
        open_aperture: aperture when fully open [m].
        tolerance: an aperture within this of a limit counts as at the limit [m].
        close_time: how long a full close or open takes at most [s].
    """

    actuators: tuple[str, ...]
    close_ctrl: tuple[float, ...]
    open_ctrl: tuple[float, ...]
    preshape: Callable[[float], Sequence[float]]
    joints: tuple[str, ...]
    aperture: Callable[[NDArray[np.float64]], float]
    closed_aperture: float
    open_aperture: float
    tolerance: float = 0.0015
    close_time: float = 1.5


@dataclass(frozen=True)
class SimulationInterface:
    """An embodiment's robot in MuJoCo.

    Attributes:
        attachment: the :class:`~ega.sim.builder.RobotAttachment` (MJCF, base pose, prefix, and
            an ``init`` that puts the robot at home, controls included).
        arm_joints: arm joint names in the MJCF, in the order of the kinematics.
        arm_actuators: the arm's position actuators, same order.
        tcp_site: site at the TCP.
        hand: the hand's commands and aperture sensing.
        ft_site: the wrist force/torque sensor's frame.
        force_sensor, torque_sensor: the 3-axis ``force`` [N] and ``torque`` [N·m] sensors.
        tool_bodies: bodies on the tool side of the sensor (excluded from nothing; used for
            ground truth only: which robot geoms touched what).
        tool_mass: mass on the tool side of the sensor [kg].
        tool_com: (3,) its centre of mass in the ``ft_site`` frame [m].
        drop_tcp: (4, 4) TCP pose above the drop zone, where grasped objects are released.
        drop_zone: (2, 3) world box [min, max] where released objects should land [m]: a
            bin whose footprint is (x, y) and whose floor is z min; an object resting on
            others already in it counts as in it however high the heap (:func:`in_drop_zone`).
        rig: the embodiment's own stereo rig, or None for the world's default.
        table: the work surface the robot stands at (a counter), or None for the scene's own
            (the floor or the scene file's table). When given it replaces the scene's table.
        placement: where scene objects go on the work surface (x, y ranges [m]), or None for
            where the scene puts them. Presets draw their objects inside it; a resolved scene
            placed elsewhere is translated so its workspace centre lands on this one's.
        ft_thresholds: the wrist F/T collision thresholds calibrated for this robot, or None
            for :data:`ega.execution.ftmonitor.DEFAULT_THRESHOLDS`.
    """

    attachment: RobotAttachment
    arm_joints: tuple[str, ...]
    arm_actuators: tuple[str, ...]
    tcp_site: str
    hand: HandInterface
    ft_site: str
    force_sensor: str
    torque_sensor: str
    tool_bodies: tuple[str, ...]
    tool_mass: float
    tool_com: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    drop_tcp: NDArray[np.float64] = field(default_factory=lambda: np.eye(4))
    drop_zone: NDArray[np.float64] = field(default_factory=lambda: np.zeros((2, 3)))
    rig: RigConfig | None = None
    table: TableConfig | None = None
    placement: Workspace | None = None
    ft_thresholds: CollisionThresholds | None = None

    @property
    def prefix(self) -> str:
        """The attach prefix of every robot name in the world."""
        return self.attachment.prefix


@runtime_checkable
class SimulatedEmbodiment(Embodiment, Protocol):
    """An embodiment that can be simulated and executed (every built-in one is).

    Attributes:
        kinematics: Pinocchio kinematics of the arm's TCP (world frame = ``base_pose``).
        home: (n,) home configuration [rad].
        joint_speeds: (n,) the manufacturer's maximum joint speeds [rad/s].
        urdf_path, mjcf_path: the model files.
        tcp_frame: the TCP frame's name in the URDF.
        workspace: (2, 3) world box where objects may lie [m].

    Optional member (not required, so embodiments written before it still conform):

    - ``kinematics_at(aperture: float) -> Kinematics`` — the arm with the hand preshaped to
      ``aperture`` [m], for collision checking the tool as it will be opened (the TCP is the
      same for every aperture). Without it :func:`kinematics_at` falls back to
      :attr:`kinematics` for every aperture. Read it through :func:`kinematics_at`.
    """

    kinematics: Kinematics
    home: NDArray[np.float64]
    joint_speeds: NDArray[np.float64]
    tcp_frame: str
    workspace: NDArray[np.float64]

    def simulation(self) -> SimulationInterface:
        """The robot's MuJoCo binding (a new attachment each call)."""
        ...


def kinematics_at(embodiment: SimulatedEmbodiment) -> Callable[[float], Kinematics]:
    """``aperture [m] -> Kinematics``: the embodiment's own ``kinematics_at`` when it has one,
    else its :attr:`~SimulatedEmbodiment.kinematics` for every aperture."""
    own = getattr(embodiment, "kinematics_at", None)
    if callable(own):
        return own  # type: ignore[no-any-return]
    return lambda aperture: embodiment.kinematics


def require_simulated(embodiment: object) -> SimulatedEmbodiment:
    """``embodiment`` if it implements :class:`SimulatedEmbodiment`, else a one-line error
    naming what is missing."""
    from ega.errors import EgaError

    needed = ("name", "capabilities", "realise", "kinematics", "home", "joint_speeds",
              "tcp_frame", "workspace", "simulation")
    missing = [n for n in needed if not hasattr(embodiment, n)]
    if missing:
        name = getattr(embodiment, "name", type(embodiment).__name__)
        raise EgaError(f"embodiment {name!r} cannot be simulated: it lacks "
                       f"{', '.join(missing)} (see ega.sim.embodiment.SimulatedEmbodiment)")
    return embodiment  # type: ignore[return-value]


def tool_inertia(model: Any, ft_site: str, tool_root: str,
                 joints: Mapping[str, float] | None = None
                 ) -> tuple[float, NDArray[np.float64]]:
    """(mass [kg], (3,) centre of mass in the F/T site's frame [m]) of the tool side of a wrist
    F/T sensor — the subtree of body ``tool_root`` — in a compiled ``mujoco.MjModel``, with the
    ``joints`` (name → position [rad or m]) set first (the hand open, say). What
    :attr:`SimulationInterface.tool_mass` and ``tool_com`` want."""
    import mujoco

    data = mujoco.MjData(model)
    for name, value in (joints or {}).items():
        data.qpos[model.joint(name).qposadr[0]] = value
    mujoco.mj_forward(model, data)
    root, site = model.body(tool_root).id, model.site(ft_site).id
    R = data.site_xmat[site].reshape(3, 3)
    com = R.T @ (data.subtree_com[root] - data.site_xpos[site])
    return float(model.body_subtreemass[root]), np.asarray(com, dtype=np.float64)


def in_drop_zone(points: NDArray[np.float64], zone: NDArray[np.float64]) -> NDArray[np.bool_]:
    """(N,) each (N, 3) point [m] lies in the drop zone: inside its (x, y) footprint and above
    its floor (released objects heap up in it; the box's top does not bound them)."""
    p = np.asarray(points, float).reshape(-1, 3)
    z = np.asarray(zone, float)
    return np.all((p[:, :2] >= z[0, :2]) & (p[:, :2] <= z[1, :2]), axis=1) & (p[:, 2] >= z[0, 2])
