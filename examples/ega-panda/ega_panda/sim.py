"""The Panda in the MuJoCo world: attachment, hand, F/T sensor, drop zone.

The robot stands at its ``base_pose`` behind the workspace; the arm is position controlled (the
executor keeps every motion within Franka's joint speeds) and the hand closes or opens with a
constant 70 N per finger (its control aims 20 mm past the stroke). The world's default stereo
rig looks at the workspace from the far side. ``mujoco`` is imported only when this module is
used.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np
from ega.api import HandInterface, SimulationInterface
from numpy.typing import NDArray

from ega_panda import mjcf
from ega_panda import params as P

if TYPE_CHECKING:
    import mujoco

    from ega_panda.robot import Panda

PREFIX = "panda/"

DROP_POINT = (0.10, 0.45, 0.25)
"""Where the TCP releases a grasped object (top-down): beside the robot [m]."""
DROP_ZONE = np.array([[-0.05, 0.30, -0.01], [0.25, 0.60, 0.15]])
"""World box the released object should land in [m]."""


def drop_tcp() -> NDArray[np.float64]:
    """(4, 4) TCP pose above the drop zone: Z_TCP down, X_TCP along world x."""
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = DROP_POINT
    return T


def aperture(finger_positions: NDArray[np.float64]) -> float:
    """Distance between the pads [m] from the two finger joint positions [m] (0 = closed)."""
    q = np.asarray(finger_positions, dtype=float)
    return float(q[0] + q[1])


def preshape(width: float) -> tuple[float]:
    """Gripper control that moves the fingers to ``width`` [m] (clipped to the stroke)."""
    return (float(np.clip(width, 0.0, P.MAX_APERTURE)),)


def make_hand() -> HandInterface:
    """The Franka Hand as virtual fingers: one actuator, aperture = q1 + q2.

    "Fully closed" is 0 m: the rubber pads touch (the URDF's pads meet at q = 0); "fully open"
    is 0.08 m. Both within 1.5 mm count as at the limit.
    """
    stroke_time = P.MAX_APERTURE / (2 * P.FINGER_SPEED)
    return HandInterface(
        actuators=(mjcf.GRIPPER_ACTUATOR,), close_ctrl=(-P.GRIP_OVERDRIVE,),
        open_ctrl=(P.MAX_APERTURE + P.GRIP_OVERDRIVE,), preshape=preshape,
        joints=P.FINGER_JOINTS, aperture=aperture, closed_aperture=0.0,
        open_aperture=P.MAX_APERTURE, tolerance=0.0015,
        close_time=math.ceil(stroke_time * 10 + 3) / 10)


def make_init(robot: Panda, prefix: str) -> Callable[[mujoco.MjModel, mujoco.MjData], None]:
    """``init(model, data)``: arm at and commanded to home, fingers open."""
    home = np.asarray(robot.home, float)

    def init(model: mujoco.MjModel, data: mujoco.MjData) -> None:
        for name, q in zip(robot.arm_joints, home, strict=True):
            data.qpos[model.joint(prefix + name).qposadr[0]] = q
            data.ctrl[model.actuator(prefix + name).id] = q
        for name in P.FINGER_JOINTS:
            data.qpos[model.joint(prefix + name).qposadr[0]] = P.FINGER_STROKE
        data.ctrl[model.actuator(prefix + mjcf.GRIPPER_ACTUATOR).id] = P.MAX_APERTURE

    return init


@lru_cache(maxsize=1)
def _tool() -> tuple[float, tuple[float, float, float]]:
    mass, com = mjcf.tool_inertia()
    return mass, (float(com[0]), float(com[1]), float(com[2]))


def simulation_interface(robot: Panda) -> SimulationInterface:
    """The :class:`SimulationInterface` of ``robot`` (a new ``MjSpec`` each call)."""
    from ega.api import RobotAttachment

    mass, com = _tool()
    attachment = RobotAttachment(mjcf.build_spec(), np.asarray(robot.base_pose, float), PREFIX,
                                 make_init(robot, PREFIX))
    return SimulationInterface(
        attachment=attachment, arm_joints=tuple(robot.arm_joints),
        arm_actuators=tuple(robot.arm_joints), tcp_site=mjcf.TCP_SITE, hand=make_hand(),
        ft_site=mjcf.FT_SITE, force_sensor=mjcf.FORCE_SENSOR, torque_sensor=mjcf.TORQUE_SENSOR,
        tool_bodies=mjcf.TOOL_BODIES, tool_mass=mass, tool_com=np.asarray(com),
        drop_tcp=drop_tcp(), drop_zone=DROP_ZONE.copy(), rig=None)
