"""The numbers of the ``panda`` embodiment, in one place, with their sources.

The robot model itself (link geometry, inertias, joint origins and limits) is **not** here: it
is read from the Franka Panda URDF that the ``example-robot-data`` package installs
(:mod:`ega_panda.model`). This module holds what the URDF does not say (the TCP, the hand's
force and speed, the simulation gains) and the published limits the URDF must agree with
(a test checks it).

Sources:
    [F] Franka Emika, "Robot and interface specifications" (Franka Control Interface
        documentation, section "Limits for Panda"): joint position, velocity and torque
        limits; the Franka Hand's 80 mm stroke, 70 N continuous / 140 N maximum force.
    [URDF] ``example-robot-data`` 6.0.0, ``robots/panda_description/urdf/panda.urdf``
        (derived from ``franka_ros``, Apache-2.0): the same limits, the finger geometry, the
        hand's ``panda_hand_tcp`` frame 0.1034 m from the hand flange.
Tags as in ``notes/robot-facts.md``: [V] verified, [S] secondary, [R] recalled, [P] proposed.
"""

from __future__ import annotations

import math

ARM_JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))
"""Arm joint names, base to flange (in the URDF and, unprefixed, in the MJCF)."""
FINGER_JOINTS = ("panda_finger_joint1", "panda_finger_joint2")
"""The two prismatic finger joints: VF1 = ``panda_leftfinger``, VF2 = ``panda_rightfinger``;
each 0 (closed) … 0.04 m (open) [URDF] [V]."""

JOINT_LIMITS = (
    (-2.8973, 2.8973), (-1.7628, 1.7628), (-2.8973, 2.8973), (-3.0718, -0.0698),
    (-2.8973, 2.8973), (-0.0175, 3.7525), (-2.8973, 2.8973))
"""Joint position limits [rad] [F][URDF] [V]."""
JOINT_SPEEDS = (2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100)
"""Maximum joint speeds [rad/s] [F][URDF] [V]."""
JOINT_TORQUES = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
"""Maximum joint torques [N·m] [F][URDF] [V]; the arm's position actuators saturate there."""

# --- hand [F][URDF] -----------------------------------------------------------------------------
FINGER_STROKE = 0.04
"""Stroke of each finger [m] [URDF] [V]."""
MAX_APERTURE = 2 * FINGER_STROKE
"""Widest opening between the finger pads [m] (80 mm) [F] [V]."""
PAD_CENTRE = 0.0584 + 0.04525
"""Middle of the rubber fingertip pads along the hand's z axis, from the hand flange [m]
(finger joint origin 0.0584 + pad box centre 0.04525) [URDF] [V]."""
PAD_LENGTH = 0.0185
"""Length of the fingertip pad along z [m] [URDF] [V]."""
TCP_IN_HAND = 0.1034
"""TCP along the hand's z axis from the hand flange [m]: Franka's own ``panda_hand_tcp``
[URDF] [V], 0.3 mm from the middle of the pads."""
GRASP_DEPTH = PAD_CENTRE + PAD_LENGTH / 2 - TCP_IN_HAND
"""TCP behind the fingertips along Z_TCP [m] (≈ 9.5 mm)."""
GRIP_FORCE = 70.0
"""Constant closing force of each finger [N]: the Franka Hand's continuous force [F] [V]."""
FINGER_SPEED = 0.05
"""Speed of each finger under the grip force [m/s] (≈ 0.1 m/s of aperture) [R]/[P]."""
FINGER_DAMPING = GRIP_FORCE / FINGER_SPEED
"""Viscous damping of each finger joint [N·s/m], so that the grip force moves it at
:data:`FINGER_SPEED` [P]."""
GRIP_KP = 4000.0
"""Gain of the aperture actuator [N/m]; with targets past the stroke it saturates at
:data:`GRIP_FORCE` [P]."""
GRIP_OVERDRIVE = 0.02
"""How far past the stroke the close/open commands aim [m], so that the force saturates [P]."""
FINGER_ARMATURE = 1.0
"""Reflected inertia of each finger's drive (motor, gear and spindle) [kg] [P]. The fingers
weigh 15 g, and MuJoCo's soft contacts and limits scale with the effective mass: with 0.01 kg
the pads sink 3 mm into a gripped object under 70 N; with 0.1 kg a can held by its top 19 mm
rocks out of the short (18.5 mm) pads during the lift; 1 kg holds it."""
PAD_FRICTION = 1.2
"""Sliding friction of the finger pads (rubber-like) [P]."""

# --- arm simulation (MuJoCo) [P] ----------------------------------------------------------------
KP = (4500.0, 4500.0, 3500.0, 3500.0, 2000.0, 2000.0, 2000.0)
"""Position-actuator stiffness [N·m/rad] [P]."""
KV = (450.0, 450.0, 350.0, 350.0, 200.0, 200.0, 200.0)
"""Position-actuator damping [N·m·s/rad] [P]."""
ARMATURE = (0.1,) * 7
"""Reflected rotor inertia per joint [kg·m²] [P] (the URDF has none)."""
JOINT_DAMPING = (1.0,) * 7
"""Viscous joint friction [N·m·s/rad] [P] (the URDF's 0.003 is negligible)."""

# --- the plugin's choices [P] -------------------------------------------------------------------
PINCH_APERTURE = 0.030
"""Initial opening for EGA 3 and 4 [m] [P]."""
APPROACH_DISTANCE = 0.10
"""Approach pose offset back along Z_TCP [m] [P]."""
HOME = (0.0, -0.35, 0.0, -2.45, 0.0, 2.10, math.pi / 4)
"""Home configuration [rad]: the hand above the near edge of the workspace, Z_TCP straight
down, the fingers opening along the world y axis [P]."""
