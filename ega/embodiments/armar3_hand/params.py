"""The numbers of the ARMAR-III right arm + five-finger hand model, in one place, with sources.

Everything the model files (``model/armar3_hand.urdf``, ``model/armar3_hand.xml``) and the plugin
state comes from here; ``model/README.md`` explains each number. Tags as in
``notes/robot-facts.md``: [V] verified in a primary source, [S] secondary source (a public model
file, read for its dimensions only), [R] recalled and unconfirmed, [P] proposed default.

Sources:
    [SX] Simox (KIT, LGPL-2.1; github:softbankrobotics-research/Simox), read for dimensions only,
        no file copied: master ``VirtualRobot/data/robots/ArmarIII/ArmarIII.xml``,
        ``ArmarIII-RightArm.xml`` (DH, limits, masses, 1 rad/s joint speeds),
        ``ArmarIII-RightHand.xml`` (palm, finger and thumb offsets, joint axes, TCP/GCP frames,
        "Precision" preshape); branch v3 ``data/robots/Armar3/urdf/Armar3.urdf`` (collision
        extents, right-hand 0–90° finger limits).
    [PAPER] Popović et al. 2010, §6 and Fig. 17 (six independent DOF, eleven joints, pneumatic,
        no position control; VF1 = thumb, VF2 = index + middle; both orientations; no EGA 2).
    [RF] notes/robot-facts.md §4 (the numbers above, collected).
"""

from __future__ import annotations

import math

DEG = math.pi / 180.0
MM = 1e-3

# --- platform and torso (fixed) [SX ArmarIII.xml] [S] ---------------------------------------------
# Simox's robot frame has x to the robot's right, y forward, z up; ours has x forward, y left,
# z up (the world convention), so Simox (x, y, z) -> ours (y, -x, z).
HIP_POSITION = (0.158, 0.0, 0.890)
"""Platform frame (on the floor, at the platform centre) -> hip joints [m] [S]."""
ARMS_CENTRE_FROM_HIP = (-0.035, 0.0, 0.485)
"""Hip -> "Center of Arms" [m] [S]; the shoulders are 1.375 m above the floor at q = 0."""
SHOULDER_HALF_WIDTH = 0.232
"""Arm centre -> each shoulder, sideways [m] [S]; the right shoulder is at y = −0.232."""
HEAD_ABOVE_ARMS = 0.118
"""Arm centre -> head base (neck), up [m] [S] (master XML)."""
PLATFORM_BOX = (0.677, 0.682, 0.954)
"""Collision extents of the holonomic platform (x, y, z) [m] [S] (v3 STL bounding box)."""
TORSO_BOX = (0.295, 0.361, 0.611)
"""Collision extents of the torso (depth, width, height) [m] [S] (v3 STL: 361 × 295 × 611 mm)."""

# --- right arm: 7 DOF [SX ArmarIII-RightArm.xml] --------------------------------------------------
ARM_JOINTS = ("shoulder_1", "shoulder_2", "upperarm", "elbow", "underarm", "wrist_1", "wrist_2")
"""Arm joint names, shoulder to wrist (Simox: Shoulder 1 R … Wrist 2 R)."""
UPPER_ARM_LENGTH = 0.310
"""Shoulder centre -> elbow axis, along the upper arm (DH d = −310 mm) [m] [S]."""
ELBOW_OFFSET = 0.020
"""Elbow axis offset from the upper-arm axis, outwards (DH a = 20 mm) [m] [S]."""
FOREARM_ROLL_OFFSET = 0.0075
"""Elbow -> forearm-roll frame (DH d = 7.5 mm, towards the shoulder) [m] [S]."""
FOREARM_LENGTH = 0.240
"""Forearm-roll frame -> wrist (DH d = −240 mm) [m] [S]; elbow -> wrist = 232.5 mm."""
UPPER_ARM_BOX_LENGTH = 0.18
"""The upper arm's collision box, from 55 mm below the shoulder centre [m] [P]: it ends 75 mm
above the elbow axis, so the forearm clears it over the whole flexion range (to 114.6°); at
200 mm (ending 55 mm above) the two overlapped beyond 100° of flexion."""
JOINT_LIMITS_DEG = (
    (-106.94, 80.0),
    (-13.85, 94.62),
    (-108.11, 73.94),
    (-114.58, 55.0),
    (-69.65, 108.25),
    (-29.18, 29.88),
    (-30.9, 50.87),
)
"""Right-arm joint ranges [°] [S] (master XML; the v3 URDF has tighter elbow/wrist ranges)."""
JOINT_LIMITS = tuple((lo * DEG, hi * DEG) for lo, hi in JOINT_LIMITS_DEG)
"""Joint ranges [rad]."""
JOINT_SPEED = 1.0
"""Joint speed limit, every arm and hand joint [rad/s] [S] (Simox ``MaxVelocity`` 1 rad/s)."""
JOINT_EFFORTS = (60.0, 60.0, 40.0, 40.0, 15.0, 10.0, 10.0)
"""Actuator torque limits [N·m] [P] (not published)."""
LINK_MASSES = {
    "shoulder_1_link": 3.65, "shoulder_2_link": 2.5, "upperarm_link": 1.557,
    "elbow_link": 1.157, "underarm_link": 2.266, "wrist_1_link": 1.299, "wrist_2_link": 0.2,
}
"""Arm link masses [kg] [S] (Simox; the wrist-2 mass is marked "just guessed" there)."""
TORSO_MASS = 15.4
"""Torso mass [kg] [S]; the platform carries it and has no joint here."""
PLATFORM_MASS = 100.0
"""Platform mass [kg] [P] (fixed to the world; only for completeness of the URDF)."""

# --- arm simulation (MJCF) [P] --------------------------------------------------------------------
ARMATURE = (0.15, 0.15, 0.08, 0.08, 0.03, 0.02, 0.02)
"""Reflected rotor inertia per joint [kg·m²] (harmonic drives; not published) [P]."""
JOINT_DAMPING = (3.0, 3.0, 1.5, 1.5, 0.5, 0.3, 0.3)
"""Viscous joint friction [N·m·s/rad] [P]."""
KP = (600.0, 600.0, 300.0, 300.0, 100.0, 60.0, 60.0)
"""Position-actuator stiffness [N·m/rad] [P]."""
KV = (40.0, 40.0, 15.0, 15.0, 4.0, 2.0, 2.0)
"""Position-actuator damping [N·m·s/rad] [P] (about critical at ``home``)."""

# --- hand [SX ArmarIII-RightHand.xml] -------------------------------------------------------------
# Hand frame H (Simox "Hand R Base", at the wrist): z out along the hand, −x the palm side (the
# thumb's side), y across the palm from the index towards the pinky.
PALM1_IN_HAND = (0.0, 0.0, 0.036)
"""H -> Palm 1 frame [m] [S]."""
PALM2_IN_PALM1 = (-0.0087, -0.0135, 0.02925)
"""Palm 1 -> Palm 2 joint (palm flex, axis −y, ±90°) [m] [S]."""
PALM_LIMITS = (-90.0 * DEG, 90.0 * DEG)
"""Palm joint range [rad] [S]."""
THUMB_IN_PALM1 = (-0.0489, 0.0, 0.02925)
"""Palm 1 -> thumb J0 (axis +y) [m] [S]; the thumb points along −x (out of the palm)."""
FINGER_BASES = {"index": (0.0, 0.0, 0.0402), "middle": (0.0, 0.027, 0.0404),
                "ring": (0.0, 0.051, 0.0404), "pinky": (0.0, 0.073, 0.0404)}
"""Palm 2 -> each finger's J0 (axis −y) [m] [S]: index and middle lie ±13.5 mm either side of
the thumb's plane (the paper: "the thumb is located between index and middle finger")."""
PROXIMAL_LENGTH = 0.0402
"""J0 -> J1 of every finger and of the thumb [m] [S]."""
DISTAL_LENGTH = {"thumb": 0.059, "index": 0.059, "middle": 0.059, "ring": 0.059, "pinky": 0.044}
"""J1 -> fingertip [m] [S] (v3 collision meshes: ≈59 mm, pinky 44 mm)."""
FINGER_WIDTH = 0.018
"""Phalanx width across the palm [m] [S]/[P] (the v3 meshes are ≈20 mm; 18 mm keeps a 9 mm
gap between index and middle)."""
FINGER_THICKNESS = 0.017
"""Phalanx thickness in the flexion plane [m] [S] (≈17 mm)."""
PALM1_BOX = (0.046, 0.092, 0.073)
"""Palm 1 collision box (x thickness, y width, z length) [m] [S] (≈73 × 92 × 46 mm)."""
PALM1_BOX_CENTRE = (-0.003, 0.023, 0.0)
"""Its centre in the Palm 1 frame [m] [P] (covers the finger bases across y)."""
PALM1_WRIST_CLEARANCE = 0.015
"""The Palm 1 box starts this far above the wrist [m] [P], so the wrist can flex ±50° without
the palm's corners touching the forearm (the forearm tube ends 60 mm before the wrist)."""
PALM2_BOX = (0.017, 0.090, 0.036)
"""Palm 2 plate (x, y width ≈90 mm [S], z) [m] [P]."""
FINGER_RANGE = 90.0 * DEG
"""Upper limit of each finger joint [rad] [S] (v3 right hand: 0–90°)."""
PINCH_CLOSED = 35.0 * DEG
"""Upper limit of the thumb, index and middle joints [rad] [P], derived in README.md: with
J1 = J0 the thumb and the index/middle pads meet here (gap ≈ 2 mm); further flexion would drive
the fingertips through each other."""
HAND_MASSES = {"palm1": 0.40, "palm2": 0.15, "proximal": 0.025, "distal": 0.025}
"""Hand masses [kg] [P]; Simox's 0.8 kg per palm part and 0.5 kg per phalanx are placeholders."""

# --- the pneumatic drive (6 actuators, 11 joints) [PAPER] [P] -------------------------------------
ACTUATORS = ("palm", "thumb", "index", "middle", "ring", "pinky")
"""The six independent actuators [PAPER]; each finger actuator drives its J0 and J1 (J1 = J0),
the palm actuator the palm joint."""
FINGER_GAIN = 1.6
"""Torque on each finger joint at full pressure (ctrl 1) [N·m] [P]."""
SPRING_STIFFNESS = 1.2
"""Return-spring stiffness of each finger joint [N·m/rad] [P]."""
SPRING_REF = -0.15
"""Spring rest angle [rad] [P]: below the open limit, so an unpressurised finger rests on it."""
FINGER_DAMPING = 0.3
"""Viscous damping of each finger joint [N·m·s/rad] [P]: a full close takes ≈0.25 s, a
preshape settles with the time constant damping/stiffness = 0.25 s."""
FINGER_ARMATURE = 3e-3
"""Reflected inertia of each finger joint [kg·m²] [P]: with the damping, a 10 ms velocity time
constant, so a pressure step does not jolt the wrist F/T sensor."""
TUCKED_ANGLE = min(FINGER_RANGE, SPRING_REF + FINGER_GAIN / SPRING_STIFFNESS)
"""Ring and pinky joints at full pressure in free space [rad] (≈68°: the spring balances the
pressure before the 90° stop)."""
PALM_GAIN = 2.0
"""Palm actuator torque at ctrl 1 [N·m] [P] (held at 0: the palm stays flat)."""
PALM_STIFFNESS = 8.0
"""Palm return spring [N·m/rad] about 0 [P]."""
PAD_FRICTION = 1.2
"""Fingertip friction (rubber-like skin) [P]."""

# --- the plugin's choices [P] ---------------------------------------------------------------------
PINCH_APERTURE = 0.040
"""Initial aperture for EGA 3 and 4 [m] [P]."""
APPROACH_DISTANCE = 0.06
"""Approach pose offset back along Z_TCP [m] [P]: shorter than the RX60's 0.10 m, since the arm's
window of reachable top-down yaws narrows quickly with height above the counter."""
MAX_APERTURE = 0.090
"""d_max [m] [P]: at this opening the distal phalanges splay 9° from parallel (they are parallel
at 67 mm, digit angle 22.5°); the hand opens to 182 mm, but then the pads face away."""

# --- work surface and head cameras [P] ------------------------------------------------------------
COUNTER_HEIGHT = 0.85
"""Kitchen counter top [m] [P]/[R] (EN 1116 heights are 850/900/950 mm; 0.85 m keeps top-down
grasps in reach of the 1.375 m shoulder)."""
COUNTER_CENTRE = (0.65, -0.15)
"""Counter top centre (x, y) in the robot base frame [m] [P]: its front edge 0.35 m in front of
the platform centre, just clear of the 0.68 m deep platform."""
COUNTER_SIZE = (0.60, 1.20)
"""Counter top (depth, width) [m] [P] (600 mm kitchen-counter depth)."""
HEAD_CAMERA = (0.34, -0.06, 1.60)
"""Centre of the head stereo pair in the base frame [m] [P]: the head pitched forward and
turned towards the right-hand workspace, so both eyes are in front of the torso's front face
(x = 0.288 m, top 1.46 m). At (0.20, 0, 1.62), above the torso, the torso hid the counter."""
CAMERA_FOCAL = 900.0
"""Focal length of the head cameras [px] (640 × 480) [P]: a narrower lens than the fixed rig's
540 px (ARMAR-III's eyes each carry a wide- and a narrow-angle camera [R]); 30° vertical field
of view, which still holds the whole workspace from the head, with twice the stereo primitives
inside it (measured on ``default``, ``complex-1``, ``complex-4``)."""
CAMERA_BASELINE = 0.09
"""Distance between the head cameras [m] [R] (ARMAR-III eyes are ~90 mm apart)."""
