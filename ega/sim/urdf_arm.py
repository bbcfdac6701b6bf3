"""An embodiment from one URDF: an arm with a :class:`~ega.robot.parallel_gripper.ParallelGripper`
on its flange, in Pinocchio and in MuJoCo (what ``ega new embodiment`` generates packages of).

:class:`UrdfArm` satisfies :class:`ega.sim.embodiment.SimulatedEmbodiment`. Its URDF is the
derived one (:func:`ega.robot.urdf_arm.derive_urdf`): the arm, the gripper and the ``tcp``
link. Both models load that one file, so the TCP is the same in both. The MuJoCo model is built
from it with ``MjSpec`` at run time (:func:`build_spec`):

- ``package://`` mesh paths → absolute files under :attr:`UrdfArm.package_dirs`;
- ``fusestatic`` off (the palm and ``tcp`` stay bodies); gravity compensation on every body;
- one position actuator per arm joint (:class:`ArmServos`), force-limited at the effort;
- the fingers: the importer's mimic equality keeps them symmetric; a fixed tendon
  ``aperture`` = q1 + q2 carries one position actuator ``gripper`` whose targets lie past the
  stroke, force-limited at the grip force, so it closes and opens with a constant force;
- sites ``tcp`` and ``ft`` (the palm's mounting face), sensors ``wrist_force`` /
  ``wrist_torque`` at ``ft``; contact excludes for the disabled collision pairs.

``mujoco`` and ``pinocchio`` are imported only when a model is built.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ega.robot.home import top_down
from ega.robot.parallel_gripper import ParallelGripper
from ega.sim.embodiment import HandInterface, SimulationInterface, tool_inertia
from ega.specs import GraspCapabilities

if TYPE_CHECKING:
    import mujoco

    from ega.geometry.oppositions import Oppositions
    from ega.robot.filtered_kinematics import FilteredKinematics

GRIPPER_ACTUATOR = "gripper"
APERTURE_TENDON = "aperture"
TCP_SITE = "tcp"
FT_SITE = "ft"
FORCE_SENSOR = "wrist_force"
TORQUE_SENSOR = "wrist_torque"
GRIP_OVERDRIVE = 0.02
"""How far past the stroke the close/open controls aim [m], so that the force saturates."""
FINGER_ARMATURE = 1.0
"""Reflected inertia of each finger drive [kg]: MuJoCo's soft limits and contacts scale with
the effective mass; light fingers sink into the object under the grip force (docs FAQ)."""
PAD_FRICTION = 1.2
"""Sliding friction of the pads (rubber-like)."""


@dataclass(frozen=True)
class ArmServos:
    """The arm's simulated position servos, per joint.

    Attributes:
        kp: stiffness [N·m/rad] (or [N/m]).
        kv: damping [N·m·s/rad].
        effort: the force limit [N·m]; the servo saturates there.
        armature: reflected rotor inertia [kg·m²].
        damping: viscous joint friction [N·m·s/rad].
    """

    kp: tuple[float, ...]
    kv: tuple[float, ...]
    effort: tuple[float, ...]
    armature: tuple[float, ...]
    damping: tuple[float, ...]


@dataclass(eq=False)
class UrdfArm:
    """An arm with a generic parallel gripper, from one derived URDF.

    Attributes:
        name: the embodiment's CLI name.
        urdf_path: the derived URDF (arm + gripper + ``tcp``).
        arm_joints: the arm joints, base to flange.
        home: (n,) home configuration [rad].
        joint_limits: (n, 2) [rad]; joint_speeds: (n,) [rad/s].
        gripper: the gripper's numbers.
        servos: the arm's simulated servos.
        base_pose: (4, 4) T_world_base; workspace: (2, 3) object box in the world [m].
        package_dirs: roots of the URDF's ``package://`` mesh URIs.
        disabled_pairs: link pairs that touch by design (left out of both collision checks).
        base_link: the URDF's root link (the body MuJoCo attaches).
        drop_point: where the TCP releases a held object, top-down [m]; drop_zone: the world
            box the object should land in [m].
        prefix: the attach prefix in the world.
        tcp_frame: ``tcp``.
    """

    name: str
    urdf_path: Path
    arm_joints: tuple[str, ...]
    home: NDArray[np.float64]
    joint_limits: NDArray[np.float64]
    joint_speeds: NDArray[np.float64]
    gripper: ParallelGripper
    servos: ArmServos
    base_pose: NDArray[np.float64] = field(default_factory=lambda: np.eye(4))
    workspace: NDArray[np.float64] = field(
        default_factory=lambda: np.array([[0.30, -0.20, 0.0], [0.55, 0.20, 0.20]]))
    package_dirs: tuple[Path, ...] = ()
    disabled_pairs: tuple[tuple[str, str], ...] = ()
    base_link: str = "base_link"
    drop_point: tuple[float, float, float] = (0.10, 0.45, 0.25)
    drop_zone: NDArray[np.float64] = field(
        default_factory=lambda: np.array([[-0.05, 0.30, -0.01], [0.25, 0.60, 0.15]]))
    prefix: str = "robot/"
    tcp_frame: str = "tcp"
    _by_aperture: dict[float, FilteredKinematics] = field(default_factory=dict, repr=False)

    @property
    def capabilities(self) -> GraspCapabilities:
        """EGA 1–4 of the gripper (:meth:`ParallelGripper.capabilities`)."""
        return self.gripper.capabilities()

    @cached_property
    def kinematics(self) -> FilteredKinematics:
        """Pinocchio kinematics of the TCP, fingers closed (world frame = ``base_pose``)."""
        return self.kinematics_at(0.0)

    def kinematics_at(self, aperture: float) -> FilteredKinematics:
        """The arm with the fingers opened to ``aperture`` [m] (the filters' tool-collision
        check); cached per aperture rounded to 1 mm."""
        from ega.robot.filtered_kinematics import FilteredKinematics

        g = self.gripper
        key = round(float(np.clip(aperture, 0.0, g.max_aperture)), 3)
        if key not in self._by_aperture:
            self._by_aperture[key] = FilteredKinematics(
                self.urdf_path, tcp_frame=self.tcp_frame, arm_joints=self.arm_joints,
                base_pose=self.base_pose, package_dirs=self.package_dirs,
                locked={j: key / 2 for j in g.finger_joints},
                disabled_pairs=self.disabled_pairs)
        return self._by_aperture[key]

    def realise(self, oppositions: Oppositions) -> Oppositions:
        """One gripper grasp per opposition it can do (:func:`parallel_gripper_grasps`)."""
        from ega.grasping.virtual_fingers import parallel_gripper_grasps

        return parallel_gripper_grasps(oppositions, self.capabilities)

    def build_spec(self) -> mujoco.MjSpec:
        """The robot alone as an ``MjSpec`` (module docstring)."""
        return build_spec(self)

    def simulation(self) -> SimulationInterface:
        """The robot in MuJoCo: attached at ``base_pose`` with :attr:`prefix`, at home with
        the fingers open; the world's default stereo rig."""
        from ega.sim.builder import RobotAttachment

        g = self.gripper
        spec = self.build_spec()
        mass, com = tool_inertia(spec.copy().compile(), FT_SITE, g.root_link,
                                 {j: g.stroke for j in g.finger_joints})
        return SimulationInterface(
            attachment=RobotAttachment(spec, np.asarray(self.base_pose, float), self.prefix,
                                       _init(self)),
            arm_joints=self.arm_joints, arm_actuators=self.arm_joints, tcp_site=TCP_SITE,
            hand=hand_interface(g), ft_site=FT_SITE, force_sensor=FORCE_SENSOR,
            torque_sensor=TORQUE_SENSOR, tool_bodies=(*g.link_names,), tool_mass=mass,
            tool_com=com, drop_tcp=top_down(self.drop_point), drop_zone=self.drop_zone.copy())


def hand_interface(g: ParallelGripper) -> HandInterface:
    """The gripper as virtual fingers: one actuator; aperture = q1 + q2; 0 … max_aperture."""
    stroke_time = g.stroke / g.finger_speed
    return HandInterface(
        actuators=(GRIPPER_ACTUATOR,), close_ctrl=(-GRIP_OVERDRIVE,),
        open_ctrl=(g.max_aperture + GRIP_OVERDRIVE,),
        preshape=lambda d: (float(np.clip(d, 0.0, g.max_aperture)),),
        joints=g.finger_joints, aperture=lambda q: float(np.sum(q)), closed_aperture=0.0,
        open_aperture=g.max_aperture, tolerance=0.0015,
        close_time=math.ceil(stroke_time * 10 + 3) / 10)


def _init(robot: UrdfArm) -> Callable[[mujoco.MjModel, mujoco.MjData], None]:
    home, g, prefix = np.asarray(robot.home, float), robot.gripper, robot.prefix

    def init(model: mujoco.MjModel, data: mujoco.MjData) -> None:
        for name, q in zip(robot.arm_joints, home, strict=True):
            data.qpos[model.joint(prefix + name).qposadr[0]] = q
            data.ctrl[model.actuator(prefix + name).id] = q
        for name in g.finger_joints:
            data.qpos[model.joint(prefix + name).qposadr[0]] = g.stroke
        data.ctrl[model.actuator(prefix + GRIPPER_ACTUATOR).id] = g.max_aperture

    return init


def _mesh_file(uri: str, package_dirs: tuple[Path, ...]) -> str:
    if not uri.startswith("package://"):
        return uri
    rel = uri[len("package://"):]
    for d in package_dirs:
        if (Path(d) / rel).is_file():
            return str(Path(d) / rel)
    return uri  # MuJoCo names the missing file


def _set_damping(joint: mujoco.MjsJoint, value: float) -> None:
    """Joint damping: a polynomial array in MuJoCo ≥ 3.7 ([linear, 0, 0]), a scalar before."""
    try:
        joint.damping = [value, 0.0, 0.0]
    except TypeError:
        joint.damping = value


def build_spec(robot: UrdfArm) -> mujoco.MjSpec:
    """``robot`` alone as an ``MjSpec``, completed from its derived URDF (module docstring)."""
    import mujoco

    spec = mujoco.MjSpec.from_file(str(robot.urdf_path))
    spec.modelname = robot.name
    spec.compiler.fusestatic = False
    for mesh in spec.meshes:
        mesh.file = _mesh_file(mesh.file, robot.package_dirs)
    for body in spec.bodies:
        if body.name != "world":
            body.gravcomp = 1.0
    for geom in spec.geoms:
        geom.friction = [0.8, 0.005, 0.0001]
        geom.solref = [0.004, 1.0]
    s = robot.servos
    for i, name in enumerate(robot.arm_joints):
        j = spec.joint(name)
        j.armature = s.armature[i]
        _set_damping(j, s.damping[i])
        a = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        a.set_to_position(kp=s.kp[i], kv=s.kv[i])
        a.ctrlrange = list(robot.joint_limits[i])
        a.forcerange = [-s.effort[i], s.effort[i]]
    _hand(spec, robot.gripper)
    palm = spec.body(robot.gripper.root_link)
    palm.add_site(name=FT_SITE, size=[0.005] * 3, rgba=[1, 0, 1, 1], group=4)
    spec.body("tcp").add_site(name=TCP_SITE, size=[0.004] * 3, rgba=[1, 0, 0, 1], group=4)
    S, site = mujoco.mjtSensor, mujoco.mjtObj.mjOBJ_SITE
    spec.add_sensor(name=FORCE_SENSOR, type=S.mjSENS_FORCE, objtype=site, objname=FT_SITE)
    spec.add_sensor(name=TORQUE_SENSOR, type=S.mjSENS_TORQUE, objtype=site, objname=FT_SITE)
    spec.add_sensor(name=APERTURE_TENDON, type=S.mjSENS_TENDONPOS,
                    objtype=mujoco.mjtObj.mjOBJ_TENDON, objname=APERTURE_TENDON)
    for a_name, b_name in robot.disabled_pairs:
        spec.add_exclude(bodyname1=a_name, bodyname2=b_name)
    return spec


def _hand(spec: mujoco.MjSpec, g: ParallelGripper) -> None:
    import mujoco

    for name in g.finger_joints:
        j = spec.joint(name)
        j.armature = FINGER_ARMATURE
        _set_damping(j, g.grip_force / g.finger_speed)
        j.range = [0.0, g.stroke]
        j.solref_limit = [0.004, 1.0]
        j.solimp_limit = [0.99, 0.999, 0.001, 0.5, 2.0]
    for eq in spec.equalities:  # the importer's <mimic> coupling
        eq.solref = [0.004, 1.0]
    for body_name in g.finger_links:
        for geom in spec.body(body_name).geoms:
            geom.condim = 4
            geom.friction = [PAD_FRICTION, 0.02, 0.001]
            geom.solimp = [0.95, 0.99, 0.001, 0.5, 2.0]
    tendon = spec.add_tendon(name=APERTURE_TENDON)
    for name in g.finger_joints:
        tendon.wrap_joint(name, 1.0)
    a = spec.add_actuator(name=GRIPPER_ACTUATOR, target=APERTURE_TENDON,
                          trntype=mujoco.mjtTrn.mjTRN_TENDON)
    a.set_to_position(kp=4000.0)
    a.ctrlrange = [-GRIP_OVERDRIVE, g.max_aperture + GRIP_OVERDRIVE]
    a.forcerange = [-g.grip_force, g.grip_force]
    spec.add_exclude(bodyname1=g.finger_links[0], bodyname2=g.finger_links[1])
