"""The model files of a free-floating hand (:mod:`ega.sim.free_hand`): a URDF for Pinocchio and an
``MjSpec`` for MuJoCo, both cut from an embodiment's own models.

The hand is everything on the tool side of the embodiment's last arm joint (the link / body
that joint moves and its subtree: F/T sensor, hand, fingers, TCP). It hangs from a virtual
chain of six joints fixed in the world at the origin: prismatic x, y, z [m], then revolute
yaw (z), pitch (y), roll (x) [rad] whose axes meet at the TCP. At zero the TCP is at the world
origin pointing straight down (T_world_tcp rotation = Rx(π) = diag(1, −1, −1)), so a top-down
grasp is far (90° of pitch) from the chain's one singularity (X_TCP vertical), and the TCP
position equals the three prismatic joints: IK is nearly trivial.
"""

from __future__ import annotations

import copy
import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ega.errors import EgaError

VIRTUAL_JOINTS = ("free_x", "free_y", "free_z", "free_yaw", "free_pitch", "free_roll")
"""The virtual chain's joints (and position actuators), base to hand."""
VIRTUAL_AXES = ((1, 0, 0), (0, 1, 0), (0, 0, 1), (0, 0, 1), (0, 1, 0), (1, 0, 0))
HAND_PREFIX = "hand/"
"""Prepended to the names of the hand's elements in the free hand's MJCF."""
PRISMATIC = 3
"""The first three virtual joints are prismatic [m], the other three revolute [rad]."""
TCP_DOWN = np.diag([1.0, -1.0, -1.0])
"""Rotation of the TCP at the chain's zero: Z_TCP = −z_world, X_TCP = x_world."""
LINK_MASS = 0.01
"""Mass of each virtual MuJoCo body [kg] (gravity compensated; MuJoCo needs some)."""
SLIDE_GAIN, HINGE_GAIN = 20000.0, 400.0
"""Position actuator stiffness: prismatic [N/m], revolute [N·m/rad]."""
SLIDE_FORCE, HINGE_TORQUE = 150.0, 30.0
"""Actuator force [N] and torque [N·m] limits."""
SLIDE_ARMATURE, HINGE_ARMATURE = 0.5, 0.02
"""Joint armature [kg] and [kg·m²]: stabilises the light chain."""


def rot_x_pi() -> NDArray[np.float64]:
    """(3, 3) rotation by π about x."""
    return TCP_DOWN.copy()


def mount_pose(T_hand_tcp: NDArray[np.float64]) -> NDArray[np.float64]:
    """(4, 4) pose of the hand's root frame in the last virtual frame, given the TCP in the
    hand's root frame: the TCP lands on the virtual frame's origin, rotated by Rx(π)."""
    W_tcp = np.eye(4)
    W_tcp[:3, :3] = TCP_DOWN
    return W_tcp @ np.linalg.inv(T_hand_tcp)


# --- URDF ------------------------------------------------------------------------------------


def _rpy(R: NDArray[np.float64]) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw of R = Rz(yaw)·Ry(pitch)·Rx(roll) [rad]."""
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    if abs(math.cos(pitch)) < 1e-9:
        return math.atan2(-R[1, 2], R[1, 1]), pitch, 0.0
    return math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])


def _origin(T: NDArray[np.float64]) -> ET.Element:
    return ET.Element("origin", xyz=" ".join(f"{v:.9g}" for v in T[:3, 3]),
                      rpy=" ".join(f"{v:.12g}" for v in _rpy(T[:3, :3])))


def _end(joint: ET.Element, tag: str) -> str:
    """The link name of a URDF joint's ``parent`` or ``child``."""
    el = joint.find(tag)
    return "" if el is None else el.get("link", "")


def hand_subtree(urdf_root: ET.Element, last_joint: str
                 ) -> tuple[str, list[ET.Element], list[ET.Element]]:
    """(hand root link, links, joints) of the URDF below ``last_joint``."""
    joints = {j.get("name", ""): j for j in urdf_root.findall("joint")}
    if last_joint not in joints:
        raise EgaError(f"the URDF has no joint {last_joint!r} (the last arm joint)")
    root = _end(joints[last_joint], "child")
    names, kept = {root}, []
    grew = True
    while grew:
        grew = False
        for j in joints.values():
            if _end(j, "parent") in names and _end(j, "child") not in names:
                names.add(_end(j, "child"))
                kept.append(j)
                grew = True
    links = [lk for lk in urdf_root.findall("link") if lk.get("name") in names]
    return root, links, kept


def hand_urdf(urdf_path: Path, last_joint: str, T_root_tcp: NDArray[np.float64],
              limits: NDArray[np.float64], speeds: Sequence[float] | NDArray[np.float64],
              name: str) -> str:
    """The free hand's URDF text: the virtual chain (``limits`` (6, 2), ``speeds`` (6,)) and the
    links below ``last_joint`` of ``urdf_path``; ``T_root_tcp`` (4, 4) is the TCP in the hand's
    root link. Relative mesh paths are made absolute (``package://`` ones are kept)."""
    src = ET.parse(urdf_path).getroot()
    root, links, joints = hand_subtree(src, last_joint)
    out = ET.Element("robot", name=name)
    out.extend(copy.deepcopy(m) for m in src.findall("material"))
    chain = ["free_base", *(f"{j}_link" for j in VIRTUAL_JOINTS)]
    out.extend(ET.Element("link", name=n) for n in chain)
    for k, jname in enumerate(VIRTUAL_JOINTS):
        j = ET.SubElement(out, "joint", name=jname,
                          type="prismatic" if k < PRISMATIC else "revolute")
        ET.SubElement(j, "parent", link=chain[k])
        ET.SubElement(j, "child", link=chain[k + 1])
        j.append(_origin(np.eye(4)))
        ET.SubElement(j, "axis", xyz=" ".join(str(a) for a in VIRTUAL_AXES[k]))
        ET.SubElement(j, "limit", lower=f"{limits[k, 0]:.9g}", upper=f"{limits[k, 1]:.9g}",
                      effort="100", velocity=f"{speeds[k]:.9g}")
    mount = ET.SubElement(out, "joint", name="free_mount", type="fixed")
    ET.SubElement(mount, "parent", link=chain[-1])
    ET.SubElement(mount, "child", link=root)
    mount.append(_origin(mount_pose(T_root_tcp)))
    base = urdf_path.parent
    for lk in links:
        lk = copy.deepcopy(lk)
        for mesh in lk.iter("mesh"):
            f = mesh.get("filename", "")
            if f and "://" not in f and not os.path.isabs(f):
                mesh.set("filename", str((base / f).resolve()))
        out.append(lk)
    out.extend(copy.deepcopy(j) for j in joints)
    ET.indent(out)
    return '<?xml version="1.0"?>\n' + ET.tostring(out, encoding="unicode") + "\n"


# --- MJCF ------------------------------------------------------------------------------------


def hand_spec(robot: object, hand_body: str, arm_joints: Sequence[str],
              arm_actuators: Sequence[str], T_body_tcp: NDArray[np.float64],
              limits: NDArray[np.float64], hand_mass: float) -> object:
    """The free hand's ``MjSpec``.

    ``robot`` (the embodiment's robot ``MjSpec``, consumed) is cut at ``hand_body`` (the body
    its last arm joint moves; that joint removed, the arm's actuators deleted) and attached
    under the virtual chain with its actuators, tendons, equalities, sensors, sites and
    defaults, every name prefixed with :data:`HAND_PREFIX`. ``T_body_tcp`` (4, 4) is the TCP
    site in that body's frame [m]. The chain has position actuators (ctrl = joint target
    [m or rad]), the prismatic ones critically damped for ``hand_mass`` [kg]; its bodies are
    gravity compensated.
    """
    import mujoco

    from ega.sim.objects import matrix_to_quat

    spec: mujoco.MjSpec = robot  # type: ignore[assignment]
    for name in arm_actuators:
        try:
            spec.delete(spec.actuator(name))
        except Exception:
            raise EgaError(f"the robot's MJCF has no arm actuator {name!r}") from None
    body = spec.body(hand_body)
    spec.delete(spec.joint(arm_joints[-1]))
    M = mount_pose(T_body_tcp)
    body.pos, body.quat = M[:3, 3].tolist(), list(matrix_to_quat(M[:3, :3]))
    out = mujoco.MjSpec()
    out.modelname = "free_hand"
    out.compiler.autolimits = True
    # the hand keeps the angle unit its own MJCF was written in (MuJoCo's default is degrees);
    # the chain's hinge ranges are given in that unit (they were once read as ±6° instead of ±2π)
    out.compiler.degree = bool(spec.compiler.degree)
    to_unit = math.degrees(1.0) if out.compiler.degree else 1.0
    parent = out.worldbody
    for k, name in enumerate(VIRTUAL_JOINTS):
        slide = k < PRISMATIC
        parent = parent.add_body(name=name, mass=LINK_MASS, inertia=[1e-5] * 3, gravcomp=1.0)
        joint_range = limits[k] if slide else limits[k] * to_unit
        parent.add_joint(name=name, axis=list(VIRTUAL_AXES[k]), range=joint_range.tolist(),
                         armature=SLIDE_ARMATURE if slide else HINGE_ARMATURE,
                         type=mujoco.mjtJoint.mjJNT_SLIDE if slide
                         else mujoco.mjtJoint.mjJNT_HINGE)
        act = out.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        kp = SLIDE_GAIN if slide else HINGE_GAIN
        mass = hand_mass + SLIDE_ARMATURE if slide else None
        if mass is not None:
            act.set_to_position(kp=kp, kv=2.0 * math.sqrt(kp * mass))
        else:
            act.set_to_position(kp=kp, dampratio=1.0)
        act.ctrlrange = limits[k].tolist()
        lim = SLIDE_FORCE if slide else HINGE_TORQUE
        act.forcerange = [-lim, lim]
    parent.add_frame().attach_body(body, HAND_PREFIX, "")
    return out


@dataclass(frozen=True)
class RobotProbe:
    """What the free hand keeps of the embodiment's robot, read from its compiled MJCF at home.

    Attributes:
        hand_body: the body its last arm joint moves (the hand's root).
        hand_qpos: hand joint positions by name (without prefix) [m or rad].
        hand_ctrl: hand actuator controls by name (without prefix).
        T_body_tcp: (4, 4) the TCP site in ``hand_body``'s frame [m].
        hand_mass: mass of ``hand_body`` and its subtree [kg].
    """

    hand_body: str
    hand_qpos: dict[str, float]
    hand_ctrl: dict[str, float]
    T_body_tcp: NDArray[np.float64]
    hand_mass: float


def probe_robot(attachment: object, arm_joints: Sequence[str], arm_actuators: Sequence[str],
                tcp_site: str) -> RobotProbe:
    """Compile the embodiment's robot (a :class:`~ega.sim.builder.RobotAttachment`) alone,
    run its ``init`` and read the :class:`RobotProbe`."""
    import mujoco

    from ega.sim.builder import RobotAttachment

    att: RobotAttachment = attachment  # type: ignore[assignment]
    robot = att.spec()
    try:
        hand_body = robot.joint(arm_joints[-1]).parent.name
    except Exception:
        raise EgaError(f"the robot's MJCF has no joint {arm_joints[-1]!r} (its last arm "
                       "joint)") from None
    world = mujoco.MjSpec()
    world.attach(robot, prefix=att.prefix, frame=world.worldbody.add_frame())
    model = world.compile()
    data = mujoco.MjData(model)
    if att.init is not None:
        att.init(model, data)
    mujoco.mj_kinematics(model, data)
    p = att.prefix
    skip_j, skip_a = {p + n for n in arm_joints}, {p + n for n in arm_actuators}
    one_dof = (int(mujoco.mjtJoint.mjJNT_SLIDE), int(mujoco.mjtJoint.mjJNT_HINGE))
    qpos = {model.joint(i).name[len(p):]: float(data.qpos[model.jnt_qposadr[i]])
            for i in range(model.njnt)
            if model.joint(i).name not in skip_j and int(model.jnt_type[i]) in one_dof}
    ctrl = {model.actuator(i).name[len(p):]: float(data.ctrl[i]) for i in range(model.nu)
            if model.actuator(i).name not in skip_a}
    b, s = model.body(p + hand_body).id, model.site(p + tcp_site).id
    T_b, T_s = np.eye(4), np.eye(4)
    T_b[:3, :3], T_b[:3, 3] = data.xmat[b].reshape(3, 3), data.xpos[b]
    T_s[:3, :3], T_s[:3, 3] = data.site_xmat[s].reshape(3, 3), data.site_xpos[s]
    return RobotProbe(hand_body, qpos, ctrl, np.linalg.inv(T_b) @ T_s,
                      float(model.body_subtreemass[b]))


def urdf_root_to_tcp(full_model: object, root_link: str, tcp_frame: str,
                     positions: Mapping[str, float]) -> NDArray[np.float64]:
    """(4, 4) the TCP frame in ``root_link``'s frame of a Pinocchio model, with the joints of
    ``positions`` [rad or m] set (others at neutral)."""
    import pinocchio as pin

    model: pin.Model = full_model  # type: ignore[assignment]
    data = model.createData()
    q = np.clip(pin.neutral(model), model.lowerPositionLimit, model.upperPositionLimit)
    for name, v in positions.items():
        if model.existJointName(name):
            q[model.joints[model.getJointId(name)].idx_q] = v
    pin.framesForwardKinematics(model, data, q)
    for name in (root_link, tcp_frame):
        if not model.existFrame(name):
            raise EgaError(f"the URDF has no frame {name!r}")
    a = data.oMf[model.getFrameId(root_link)]
    return (a.inverse() * data.oMf[model.getFrameId(tcp_frame)]).homogeneous
