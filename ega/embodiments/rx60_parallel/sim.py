"""The rx60_parallel robot in the MuJoCo world: attachment, hand, F/T sensor, drop zone, rig.

The robot stands at its ``base_pose`` beside the workspace; the arm is position controlled
(the executor keeps every motion within the manual's joint speeds) and the PG70 closes or
opens with the constant 40 N per jaw of :mod:`params` (its control aims 20 mm past the stroke).
The stereo rig stands fixed beside the robot and in front of it, looking down obliquely at the
floor of the workspace, as in the paper's Fig. 8 (the robot appears in the top-left corner of
the left image, as in its Fig. 11 and 14). ``mujoco`` is imported only when this module is used.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ega.api import HandInterface, SimulationInterface

if TYPE_CHECKING:
    import mujoco

    from ega.embodiments.rx60_parallel.robot import Rx60Parallel

PREFIX = "rx60/"

DROP_POINT = (0.10, 0.45, 0.20)
"""Where the TCP releases a grasped object (top-down): beside the robot, away from the rig [m]."""
DROP_ZONE = np.array([[-0.05, 0.30, -0.01], [0.25, 0.60, 0.15]])
"""World box the released object should land in [m]."""

RIG_POSITION = (0.60, -0.40, 0.55)
"""Centre of the stereo rig: beside the workspace on the robot's right, 0.68 m from its centre,
looking down at 53° [m]. Measured (``ega run`` funnel, stereo, default + complex-1..5): the
former pose (0.42, −0.68, 0.72), 1.0 m away and square to the workspace, showed the region of
interest in 290 × 370 px of 1024 × 768 and the box tops' world-x edges parallel to the rows
(lost to edge stereo), and gave 0 accepted hypotheses; this oblique pose frames the region of
interest (u 273–830, v 82–691 px) and sees edges along both world axes at 20–70° to the rows."""
RIG_LOOK_AT = (0.43, 0.0, 0.03)
"""The point the rig looks at: the middle of the region of interest, 3 cm up [m]."""
RIG_SIZE = (1024, 768)
"""Image size [px]: the Bumblebee2's 1024 × 768 mode. At 640 × 480 a cup's rim is 4–6 primitives
per side at this distance and breaks into contours too short to be associated."""
RIG_FOCAL = 864.0
"""Focal length [px]: the same 61° horizontal field of view as 540 px at 640 × 480."""


def drop_tcp() -> NDArray[np.float64]:
    """(4, 4) TCP pose above the drop zone: Z_TCP down, X_TCP along world x."""
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = DROP_POINT
    return T


@lru_cache(maxsize=4)
def make_hand(robot: Rx60Parallel) -> HandInterface:
    """The PG70 as virtual fingers: one actuator, the aperture = sum of the jaw positions."""
    g = robot.gripper
    stroke_time = (g.open_aperture - g.closed_aperture) / 0.07  # ~0.07 m/s under 40 N
    return HandInterface(
        actuators=(g.actuator,), close_ctrl=(g.close_ctrl,), open_ctrl=(g.open_ctrl,),
        preshape=lambda d: (g.preshape_ctrl(d),), joints=tuple(g.jaw_joints),
        aperture=g.aperture, closed_aperture=g.closed_aperture,
        open_aperture=g.open_aperture, tolerance=0.0015,
        close_time=math.ceil(stroke_time * 10 + 3) / 10)


def make_init(robot: Rx60Parallel, prefix: str):
    """``init(model, data)``: arm at and commanded to home, jaws open."""
    home = np.asarray(robot.home, float)
    g = robot.gripper

    def init(model: mujoco.MjModel, data: mujoco.MjData) -> None:
        for name, q in zip(robot.arm_joints, home, strict=True):
            data.qpos[model.joint(prefix + name).qposadr[0]] = q
        for name, q in zip(robot.mujoco.arm_actuators, home, strict=True):
            data.ctrl[model.actuator(prefix + name).id] = q
        for name in g.jaw_joints:
            data.qpos[model.joint(prefix + name).qposadr[0]] = g.open_aperture / 2
        data.ctrl[model.actuator(prefix + g.actuator).id] = g.preshape_ctrl(g.open_aperture)

    return init


def simulation_interface(robot: Rx60Parallel) -> SimulationInterface:
    """The :class:`SimulationInterface` of ``robot``."""
    import mujoco

    from ega.api import RigConfig, RobotAttachment, tool_inertia

    names = robot.mujoco
    mass, com = tool_inertia(mujoco.MjModel.from_xml_path(str(robot.mjcf_path)), names.ft_site,
                             names.tool_bodies[0])
    attachment = RobotAttachment(mujoco.MjSpec.from_file(str(robot.mjcf_path)),
                                 np.asarray(robot.base_pose, float), PREFIX,
                                 make_init(robot, PREFIX))
    return SimulationInterface(
        attachment=attachment, arm_joints=tuple(robot.arm_joints),
        arm_actuators=tuple(names.arm_actuators), tcp_site=names.tcp_site,
        hand=make_hand(robot), ft_site=names.ft_site, force_sensor=names.force_sensor,
        torque_sensor=names.torque_sensor, tool_bodies=tuple(names.tool_bodies),
        tool_mass=mass, tool_com=np.asarray(com), drop_tcp=drop_tcp(),
        drop_zone=DROP_ZONE.copy(),
        rig=RigConfig(position=RIG_POSITION, look_at=RIG_LOOK_AT, width=RIG_SIZE[0],
                      height=RIG_SIZE[1], focal=RIG_FOCAL))
