"""The numbers of the RX60 + F/T placeholder + PG70 model, in one place, with their sources.

Everything the model files (``model/rx60_parallel.urdf`` and ``model/rx60_parallel.xml``) and the
plugin state comes from here; ``model/README.md`` explains each number. Tags as in
``notes/robot-facts.md``: [V] verified in a primary source, [S] secondary, [P] proposed default.

Sources:
    [M] Stäubli, "Arm – RX series 60B family", manual D28045004E, 02/2008 (§2.3 dimensions,
        §2.5.2 performance table, §2.6 payload, fig. 2.6 flange).
    [RW] RobWork (SDU, Apache-2.0): ``StaubliRX60.wc.xml`` (DH of the real SDU RX60),
        ``rwhw/schunkpg70/SchunkPG70.cpp`` (PG70 stroke), ``devices/hands/PG70/PG70.wc.xml``.
    [IPA] ipa320/schunk_modular_robotics ``pg70.urdf.xacro`` (PG70 body 80×100×93 mm, 0–34 mm jaws).
"""

from __future__ import annotations

import math

DEG = math.pi / 180.0

# --- arm kinematics [M fig. 2.3] [V] ------------------------------------------------------------
SHOULDER_HEIGHT = 0.341
"""Floor (base mounting face) to the J2 axis [m]."""
ARM_LENGTH = 0.290
"""J2 axis to J3 axis [m]."""
FOREARM_LENGTH = 0.310
"""J3 axis to the J5 axis, along J4 [m]."""
FLANGE_LENGTH = 0.065
"""J5 axis to the tool flange face [m] (RobWork uses 0.068; we follow the manual)."""
LATERAL_OFFSET = 0.049
"""Lateral offset of the forearm from the upper arm, along the J2 axis [m]."""

J1_HEIGHT = 0.200
"""Where the J1 joint frame is put on the J1 axis [m] (any height gives the same kinematics)
[P]."""
J4_OFFSET = 0.100
"""Where the J4 joint frame is put along the forearm, from J3 [m] (kinematically free) [P]."""

ARM_JOINTS = ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6")
"""Arm joint names, base to flange, in both model files."""

JOINT_LIMITS_DEG = (
    (-160.0, 160.0),
    (-127.5, 127.5),
    (-134.5, 134.5),
    (-270.0, 270.0),
    (-109.5, 120.5),
    (-270.0, 270.0),
)
"""Joint ranges [°], [M §2.5.2] [V]; J6 is software-configurable, ±270° is the default."""
JOINT_LIMITS = tuple((lo * DEG, hi * DEG) for lo, hi in JOINT_LIMITS_DEG)
"""Joint ranges [rad]."""

JOINT_SPEEDS_DEG = (287.0, 287.0, 319.0, 410.0, 320.0, 700.0)
"""Nominal joint speeds [°/s], [M §2.5.2] [V]."""
JOINT_SPEEDS = tuple(v * DEG for v in JOINT_SPEEDS_DEG)
"""Nominal joint speeds [rad/s]."""

JOINT_EFFORTS = (300.0, 300.0, 150.0, 40.0, 36.0, 14.5)
"""Actuator torque limits [N·m]: J5 and J6 are the manual's peak wrist torques [M §2.6] [V];
J1–J4 are not published and are proposed [P]."""

# --- arm simulation (MJCF) [P] ------------------------------------------------------------------
ARMATURE = (0.6, 0.6, 0.3, 0.05, 0.05, 0.02)
"""Reflected rotor inertia per joint [kg·m²] (geared joints; not published) [P]."""
JOINT_DAMPING = (2.0, 2.0, 1.0, 0.3, 0.3, 0.1)
"""Viscous joint friction [N·m·s/rad] [P]."""
KP = (3000.0, 3000.0, 2000.0, 300.0, 300.0, 100.0)
"""Position-actuator stiffness [N·m/rad] [P], tuned for ~1 mm tracking under a 1 kg load."""
KV = (150.0, 170.0, 80.0, 10.0, 10.0, 3.0)
"""Position-actuator damping [N·m·s/rad] [P]: critical (ζ ≈ 1) for the joint-space inertia at
``home``."""

# --- link masses [M §2.6: arm 44 kg] and geometry [M fig. 2.3] ----------------------------------
LINK_MASSES = {
    "base_link": 16.8,
    "shoulder_link": 10.0,
    "arm_link": 8.0,
    "elbow_link": 5.0,
    "forearm_link": 3.0,
    "wrist_link": 1.0,
    "flange": 0.2,
}
"""Link masses [kg]; they sum to the manual's 44 kg [V]; the split is proposed [P]."""

FOREARM_RADIUS = 0.059
"""Forearm/elbow housing radius [m] (Ø118 mm, [M fig. 2.3]) [V]."""
WRIST_RADIUS = 0.040
"""Wrist block radius [m] (Ø80 [P]; the manual gives the 91 mm block width and Ø40 on the tool
side, [M fig. 2.3])."""
WRIST_WIDTH = 0.091
"""Wrist block width along J5 [m] [V]."""
FLANGE_RADIUS = 0.023
"""Flange radius [m] (Ø46, ISO 9409-1-A31.5, [M fig. 2.6]) [V]."""

# --- F/T sensor placeholder (Schunk FTACL 50-80: no public data) [P] -----------------------------
FT_RADIUS = 0.040
"""F/T sensor radius [m] (Ø80, placeholder) [P]."""
FT_HEIGHT = 0.035
"""F/T sensor height, flange to tool face [m] (placeholder) [P]."""
FT_MASS = 0.3
"""F/T sensor mass [kg] (placeholder) [P]."""

# --- Schunk PowerCube PG70 ----------------------------------------------------------------------
PG70_BODY = (0.100, 0.080, 0.093)
"""PG70 body (x along the jaw motion, y, z along the fingers) [m] [IPA] [V]."""
PG70_BODY_MASS = 1.2
"""PG70 body mass [kg] (the ~1.4 kg catalogue mass minus the jaws) [R]/[P]."""
JAW_STROKE = 0.034
"""Stroke of each jaw [m]: 0 (closed) … 0.034 [RW][IPA] [V]."""
MAX_APERTURE = 2 * JAW_STROKE
"""Widest opening between the pads [m] (68 mm, RobWork ``MAXPOS``) [V]."""
JAW_MASS = 0.1
"""Mass of each jaw: carrier, finger and pad [kg] (RobWork PG70.dwc.xml) [S]."""
CARRIER = (0.020, 0.030, 0.012)
"""Jaw carrier block on the PG70 slide (x, y, z) [m] [P]."""
CARRIER_GAP = 0.004
"""Distance from the gripper centre plane to the carrier's inner face when closed [m] [P]."""
FINGER = (0.008, 0.024, 0.058)
"""Finger plate (x thickness, y width, z length beyond the carrier) [m] [P] (the paper's
fingers are unknown; the standard PG70 jaws are 60 mm long [IPA])."""
PAD = (0.003, 0.022, 0.040)
"""Finger pad on the inner face at the fingertip (x thickness, y width, z length) [m] [P]."""
PAD_FRICTION = 1.2
"""Pad sliding friction coefficient (rubber-like) [P]."""
GRIP_FORCE = 40.0
"""The constant closing force of each jaw [N] (RobWork's simulated PG70 ``ForceLimit`` 40 N;
the PG70's real maximum, ~200 N, is unconfirmed [R])."""
GRIP_KP = 4000.0
"""Gain of the aperture actuator [N/m]; with targets beyond the stroke it saturates at
``GRIP_FORCE`` [P]."""
GRIP_OVERDRIVE = 0.02
"""How far past the stroke the close/open commands aim [m], so the force saturates [P]."""
JAW_DAMPING = 1100.0
"""Viscous damping of each jaw [N·s/m]: the grip force moves a jaw at about 0.035 m/s, i.e. the
aperture at ~0.07 m/s (RobWork PG70 ``VEL``) [S]/[P]."""

FINGER_LENGTH = CARRIER[2] + FINGER[2]
"""PG70 top face to the fingertips [m]."""
GRASP_DEPTH = PAD[2] / 2
"""TCP behind the fingertips along Z_TCP [m]: the middle of the pads (20 mm)."""
TCP_IN_PG70 = PG70_BODY[2] + FINGER_LENGTH - GRASP_DEPTH
"""TCP height above the PG70's bottom face [m]."""
TCP_IN_FLANGE = FT_HEIGHT + TCP_IN_PG70
"""TCP along the flange z axis from the flange face [m] (0.178)."""

# --- the plugin's choices [P] -------------------------------------------------------------------
PINCH_APERTURE = 0.030
"""Initial opening for EGA 3 and 4 (pinching a wall or rim) [m] [P]."""
APPROACH_DISTANCE = 0.10
"""Approach pose offset back along Z_TCP [m] [P]."""
