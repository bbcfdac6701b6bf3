"""The Panda in MuJoCo, built from the derived URDF with ``mujoco.MjSpec`` at run time.

MuJoCo's URDF importer gives bodies, joints, collision meshes and one equality for the
``<mimic>`` finger, but no actuators, no sensors and no sites, and it cannot open
``package://`` URIs. :func:`build_spec` fixes that:

- every mesh path ``package://…`` → the absolute path under ``example-robot-data``'s ``share``
  directory (the collision meshes are STL; the visual .dae meshes, which MuJoCo cannot read,
  are dropped by the importer);
- ``fusestatic`` off, so the fixed links ``panda_hand`` and ``tcp`` stay bodies;
- gravity compensation on every body (a real Panda compensates gravity in its controller; the
  wrist F/T sensor still feels the tool's weight);
- one position actuator per arm joint (ctrl = joint target [rad]), gains from
  :mod:`ega_panda.params`, force-limited at the published joint torques; armature and damping
  on the arm joints;
- the fingers: the importer's mimic equality keeps them symmetric; a fixed tendon
  ``aperture`` = q1 + q2 (the distance between the pads [m]) carries one force-limited position
  actuator ``gripper`` (70 N per finger once blocked);
- sites ``tcp`` (on the ``tcp`` body), ``ft`` (the hand's mounting face) and ``flange``;
  sensors ``wrist_force``/``wrist_torque`` at ``ft``, ``aperture`` and the finger positions;
- contact excludes for the SRDF's ``disable_collisions`` pairs; rubber-like pads.

No ``<option>`` is set: the world sets the options (attaching a robot that sets its own would
conflict).
"""

from __future__ import annotations

import mujoco
import numpy as np

from ega_panda import params as P
from ega_panda.model import HAND_LINK, TCP_LINK, disabled_collision_pairs, mesh_file, urdf_path

GRIPPER_ACTUATOR = "gripper"
APERTURE_TENDON = "aperture"
TCP_SITE = "tcp"
FT_SITE = "ft"
FORCE_SENSOR = "wrist_force"
TORQUE_SENSOR = "wrist_torque"
FINGER_BODIES = ("panda_leftfinger", "panda_rightfinger")
TOOL_BODIES = (HAND_LINK, *FINGER_BODIES, TCP_LINK)
"""Bodies on the tool side of the wrist F/T sensor (the first is the sensor's body)."""
PAD_Z = P.PAD_CENTRE - 0.0584
"""Pad centre along z in the finger body frame [m]; the pad geoms are found by it."""


def _set_damping(joint: mujoco.MjsJoint, value: float) -> None:
    """Joint damping: a polynomial array in MuJoCo ≥ 3.7 ([linear, 0, 0]), a scalar before."""
    try:
        joint.damping = [value, 0.0, 0.0]
    except TypeError:
        joint.damping = value


def build_spec() -> mujoco.MjSpec:
    """The Panda robot alone as an ``MjSpec`` (root body ``panda_link0`` on the world)."""
    spec = mujoco.MjSpec.from_file(str(urdf_path()))
    spec.modelname = "panda"
    spec.compiler.fusestatic = False
    for mesh in spec.meshes:
        mesh.file = mesh_file(mesh.file)
    for body in spec.bodies:
        if body.name != "world":
            body.gravcomp = 1.0
    for geom in spec.geoms:
        geom.friction = [0.8, 0.005, 0.0001]
        geom.solref = [0.004, 1.0]
    _arm(spec)
    _hand(spec)
    _sites_and_sensors(spec)
    for a, b in disabled_collision_pairs():
        spec.add_exclude(bodyname1=a, bodyname2=b)
    return spec


def _arm(spec: mujoco.MjSpec) -> None:
    for i, name in enumerate(P.ARM_JOINTS):
        j = spec.joint(name)
        j.armature = P.ARMATURE[i]
        _set_damping(j, P.JOINT_DAMPING[i])
        lo, hi = P.JOINT_LIMITS[i]
        a = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        a.set_to_position(kp=P.KP[i], kv=P.KV[i])
        a.ctrlrange = [lo, hi]
        a.forcerange = [-P.JOINT_TORQUES[i], P.JOINT_TORQUES[i]]


def _hand(spec: mujoco.MjSpec) -> None:
    for name in P.FINGER_JOINTS:
        j = spec.joint(name)
        j.armature = P.FINGER_ARMATURE
        _set_damping(j, P.FINGER_DAMPING)
        j.range = [0.0, P.FINGER_STROKE]
        j.solref_limit = [0.004, 1.0]
        j.solimp_limit = [0.99, 0.999, 0.001, 0.5, 2.0]
    for eq in spec.equalities:  # the importer's <mimic> coupling
        eq.name = "finger_coupling"
        eq.solref = [0.004, 1.0]
    for body_name, side in zip(FINGER_BODIES, ("left", "right"), strict=True):
        for geom in spec.body(body_name).geoms:
            if abs(geom.pos[2] - PAD_Z) < 1e-4:
                geom.name = f"pad_{side}"
                geom.condim = 4
                geom.friction = [P.PAD_FRICTION, 0.02, 0.001]
                geom.solimp = [0.95, 0.99, 0.001, 0.5, 2.0]
    tendon = spec.add_tendon(name=APERTURE_TENDON)
    for name in P.FINGER_JOINTS:
        tendon.wrap_joint(name, 1.0)
    a = spec.add_actuator(name=GRIPPER_ACTUATOR, target=APERTURE_TENDON,
                          trntype=mujoco.mjtTrn.mjTRN_TENDON)
    a.set_to_position(kp=P.GRIP_KP)
    a.ctrlrange = [-P.GRIP_OVERDRIVE, P.MAX_APERTURE + P.GRIP_OVERDRIVE]
    a.forcerange = [-P.GRIP_FORCE, P.GRIP_FORCE]
    spec.add_exclude(bodyname1=FINGER_BODIES[0], bodyname2=FINGER_BODIES[1])


def _sites_and_sensors(spec: mujoco.MjSpec) -> None:
    spec.body(TCP_LINK).add_site(name=TCP_SITE, size=[0.004] * 3, rgba=[1, 0, 0, 1], group=4)
    hand = spec.body(HAND_LINK)
    hand.add_site(name=FT_SITE, size=[0.005] * 3, rgba=[1, 0, 1, 1], group=4)
    spec.body("panda_link8").add_site(name="flange", size=[0.005] * 3, group=4)
    S = mujoco.mjtSensor
    spec.add_sensor(name=FORCE_SENSOR, type=S.mjSENS_FORCE, objtype=mujoco.mjtObj.mjOBJ_SITE,
                    objname=FT_SITE)
    spec.add_sensor(name=TORQUE_SENSOR, type=S.mjSENS_TORQUE, objtype=mujoco.mjtObj.mjOBJ_SITE,
                    objname=FT_SITE)
    spec.add_sensor(name=APERTURE_TENDON, type=S.mjSENS_TENDONPOS,
                    objtype=mujoco.mjtObj.mjOBJ_TENDON, objname=APERTURE_TENDON)
    for name in P.FINGER_JOINTS:
        spec.add_sensor(name=f"{name}_pos", type=S.mjSENS_JOINTPOS,
                        objtype=mujoco.mjtObj.mjOBJ_JOINT, objname=name)


def tool_inertia() -> tuple[float, np.ndarray]:
    """(mass [kg], (3,) centre of mass in the ``ft`` site frame [m]) of the tool side of the
    wrist sensor, fingers open, from the compiled model."""
    from ega.api import tool_inertia as tool_side

    return tool_side(build_spec().compile(), FT_SITE, HAND_LINK,
                     {name: P.FINGER_STROKE for name in P.FINGER_JOINTS})
