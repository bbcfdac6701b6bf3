"""ARMAR-III in the MuJoCo world: attachment, hand, F/T sensor, counter, drop zone, head cameras.

The platform stands on the floor at ``base_pose``, in front of a kitchen counter (``counter()``:
give it to the scene as its ``table``); the arm is position controlled (the executor keeps every
motion within 1 rad/s); the hand's six pneumatic actuators take pressures (:mod:`.hand`): closing
is full pressure on thumb, index and middle against their return springs, opening is no
pressure. The stereo pair sits in the head, looking down at the workspace on the counter.
``mujoco`` is imported only when this module is used.
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ega.api import HandInterface, SimulationInterface
from ega.embodiments.armar3_hand import params as P

if TYPE_CHECKING:
    import mujoco

    from ega.api import RigConfig, SurfaceBox, TableConfig
    from ega.embodiments.armar3_hand.robot import Armar3Hand

PREFIX = "armar3/"

DROP_POINT = (0.42, -0.50, 1.05)
"""Where the TCP releases a grasped object (top-down), at the counter's right end [m]
(base frame)."""
DROP_YAW = np.radians(15.0)
"""X_TCP of the drop pose, from the base x axis about z [rad] (reachable top-down)."""
DROP_ZONE = np.array([[0.36, -0.75, P.COUNTER_HEIGHT - 0.01], [0.60, -0.40, 1.05]])
"""Base-frame box the released object should land in [m]."""
FT_THRESHOLDS = dict(force=5.0, torque=0.3, payload_force=16.0, payload_torque=2.2,
                     max_payload=6.0, filter_time=0.01)
"""Wrist F/T collision thresholds (:class:`ega.execution.ftmonitor.CollisionThresholds`),
calibrated on this model with detection off (seed 0): 43 free motions to random poses over the
counter (to_approach + approach, 86 phases): force max 0.79 N (p95 0.74), torque max
0.052 N·m; 11 held objects (boxes, block, can, cup), residual / ((m_tool + m) / m_tool): lift
force max 5.3 N, carry 0.48 N / 0.049 N·m. Free thresholds ≈ 6× the worst free residual
(light touches of 3–10 N contact force are sensed), the payload force 3× the worst lift
force. The payload torque is 2× the worst seen carrying objects pinched off their centre of
mass in the ``complex-*`` scenes (1.1 N·m after scaling: they swing in the compliant
pneumatic fingers), which 0.3 and 1.1 N·m sensed as collisions. The RX60's free defaults
(12 N / 0.75 N·m) are 15× this arm's free residual: its slow 1 rad/s joints and 0.9 kg hand
barely load the sensor."""
HAND_CLOSE_TIME = 1.5
"""Longest full close, open or preshape of the hand [s]: a close takes ≈0.25 s, an open
≈0.45 s, a preshape settles to 1 mm in ≈1.5 s (spring time constant 0.25 s)."""


def _world(robot: Armar3Hand, p: NDArray) -> NDArray[np.float64]:
    return (np.asarray(robot.base_pose, float) @ np.array([*p, 1.0]))[:3]


def counter(robot: Armar3Hand) -> TableConfig:
    """The kitchen counter as the world's work surface (``Scene.table``), in the world frame
    (the base frame must not be rotated about z for this to be exact)."""
    from ega.api import TableConfig

    c = _world(robot, np.array([*P.COUNTER_CENTRE, 0.0]))
    return TableConfig(center=(float(c[0]), float(c[1])), size=P.COUNTER_SIZE,
                       height=float(c[2] + P.COUNTER_HEIGHT), color=(0.55, 0.40, 0.25))


def counter_surface(robot: Armar3Hand) -> SurfaceBox:
    """The counter top as a collision box for the filters
    (:class:`ega.robot.collision.SurfaceBox`)."""
    from ega.api import SurfaceBox

    t = counter(robot)
    return SurfaceBox((t.center[0], t.center[1], t.height - 0.015), (*t.size, 0.03))


def head_rig(robot: Armar3Hand) -> RigConfig:
    """The head stereo pair (640 × 480 px, f = ``CAMERA_FOCAL``; 90 mm baseline), looking at
    the middle of the workspace."""
    from ega.api import RigConfig

    ws = np.asarray(robot.workspace, float)
    look = 0.5 * (ws[0] + ws[1])
    look[2] = ws[0, 2]
    pos = _world(robot, np.asarray(P.HEAD_CAMERA))
    return RigConfig(position=tuple(float(v) for v in pos),  # type: ignore[arg-type]
                     look_at=tuple(float(v) for v in look),  # type: ignore[arg-type]
                     focal=P.CAMERA_FOCAL, baseline=P.CAMERA_BASELINE)


def drop_tcp(robot: Armar3Hand) -> NDArray[np.float64]:
    """(4, 4) world TCP pose above the drop zone: Z_TCP down."""
    c, s = np.cos(DROP_YAW), np.sin(DROP_YAW)
    T = np.eye(4)
    T[:3, :3] = np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]]).T
    T[:3, 3] = DROP_POINT
    return np.asarray(robot.base_pose, float) @ T


def drop_zone(robot: Armar3Hand) -> NDArray[np.float64]:
    """(2, 3) world box [min, max] of the drop zone [m] (axis-aligned in the base frame)."""
    corners = np.array([_world(robot, c) for c in DROP_ZONE])
    return np.stack([corners.min(axis=0), corners.max(axis=0)])


@lru_cache(maxsize=4)
def make_hand(robot: Armar3Hand) -> HandInterface:
    """Thumb against index + middle as virtual fingers; six pressure-controlled actuators."""
    h = robot.hand
    return HandInterface(
        actuators=tuple(h.actuators), close_ctrl=h.close_ctrl, open_ctrl=h.open_ctrl,
        preshape=h.preshape_ctrl, joints=tuple(h.joints), aperture=h.aperture,
        closed_aperture=h.closed_aperture, open_aperture=h.open_aperture, tolerance=0.0015,
        close_time=HAND_CLOSE_TIME)


def make_init(robot: Armar3Hand, prefix: str):
    """``init(model, data)``: arm at and commanded to home, hand open (ring, pinky tucked)."""
    home = np.asarray(robot.home, float)
    h = robot.hand

    def init(model: mujoco.MjModel, data: mujoco.MjData) -> None:
        for name, q in zip(robot.arm_joints, home, strict=True):
            data.qpos[model.joint(prefix + name).qposadr[0]] = q
        for name, q in zip(robot.mujoco.arm_actuators, home, strict=True):
            data.ctrl[model.actuator(prefix + name).id] = q
        for name, q in h.open_configuration().items():
            data.qpos[model.joint(prefix + name).qposadr[0]] = q
        for name, u in zip(h.actuators, h.open_ctrl, strict=True):
            data.ctrl[model.actuator(prefix + name).id] = u

    return init


def simulation_interface(robot: Armar3Hand) -> SimulationInterface:
    """The :class:`SimulationInterface` of ``robot``."""
    import mujoco

    from ega.api import CollisionThresholds, RobotAttachment, region_of_box, tool_inertia
    from ega.embodiments.armar3_hand.hand import HAND

    names = robot.mujoco
    mass, com = tool_inertia(mujoco.MjModel.from_xml_path(str(robot.mjcf_path)), names.ft_site,
                             names.tool_bodies[0], HAND.open_configuration())
    attachment = RobotAttachment(mujoco.MjSpec.from_file(str(robot.mjcf_path)),
                                 np.asarray(robot.base_pose, float), PREFIX,
                                 make_init(robot, PREFIX))
    return SimulationInterface(
        attachment=attachment, arm_joints=tuple(robot.arm_joints),
        arm_actuators=tuple(names.arm_actuators), tcp_site=names.tcp_site,
        hand=make_hand(robot), ft_site=names.ft_site, force_sensor=names.force_sensor,
        torque_sensor=names.torque_sensor, tool_bodies=tuple(names.tool_bodies),
        tool_mass=mass, tool_com=np.asarray(com), drop_tcp=drop_tcp(robot),
        drop_zone=drop_zone(robot), rig=head_rig(robot), table=counter(robot),
        placement=region_of_box(robot.workspace),
        ft_thresholds=CollisionThresholds(**FT_THRESHOLDS))
