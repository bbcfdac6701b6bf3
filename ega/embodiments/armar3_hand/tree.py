"""The ARMAR-III link tree (right arm + hand on a fixed platform and torso), from :mod:`.params`.

Arm joint axes are a human-like assignment [P] of Simox's seven right-arm joints, with signs
chosen so that each published range points the anatomically larger way (README.md, "Arm"):
shoulder_1 flexion (−) / extension about y; shoulder_2 abduction (+, outwards) about −x;
upperarm humeral rotation about −z (internal −); elbow flexion (−) about y; underarm forearm roll
about z; wrist_1 deviation about the palm normal; wrist_2 flexion towards the palm (+).

Both model files are written from this tree (:mod:`.modelgen`); ``ega.api.frame_poses`` gives
its forward kinematics in numpy. Frames follow the URDF convention (a link's frame is its parent
joint's): the arm's are parallel to the base frame at q = 0 (arm hanging down); the hand's are
those of Simox's "Hand R Base" (z out along the hand, −x the palm side), turned once at the
wrist (:data:`R_WRIST_HAND`).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ega.api import Geom, Joint, Link, Site, as_rotation, frame_poses
from ega.embodiments.armar3_hand import params as P

R_WRIST_HAND = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
"""Rotation wrist -> hand frame H (columns: x_H, y_H, z_H in the wrist frame): at q = 0 the hand
points down (z_H = −z), its palm faces the body (−x_H = +y) and the index is forward (y_H = −x)."""
_C45 = np.sqrt(0.5)
R_HAND_TCP = np.array([[_C45, 0.0, -_C45], [0.0, 1.0, 0.0], [_C45, 0.0, _C45]])
"""Rotation H -> TCP: pitch −45° about y_H (Simox's GCP / "TCP R Precision" pitch). Z_TCP is the
thumb/finger symmetry axis (−x_H + z_H)/√2, X_TCP = (x_H + z_H)/√2 points from the thumb to the
index and middle, Y_TCP = y_H."""
_box, _cyl, _sphere = Geom.box, Geom.cylinder, Geom.sphere

FINGERS = ("index", "middle", "ring", "pinky")
HAND_JOINTS = ("palm", "thumb_j0", "thumb_j1", "index_j0", "index_j1", "middle_j0", "middle_j1",
               "ring_j0", "ring_j1", "pinky_j0", "pinky_j1")
"""The hand's 11 joints."""
COUPLINGS = {"palm": ("palm",), "thumb": ("thumb_j0", "thumb_j1"),
             "index": ("index_j0", "index_j1"), "middle": ("middle_j0", "middle_j1"),
             "ring": ("ring_j0", "ring_j1"), "pinky": ("pinky_j0", "pinky_j1")}
"""Actuator -> the joints it drives (the second of a pair follows the first 1:1)."""
TIP_SITES = {"thumb": "thumb_tip", "index": "index_tip", "middle": "middle_tip"}
"""Fingertip sites of the virtual fingers' digits: the tip edge of each pad's surface."""
PAD = (0.004, 0.016, 0.024)
"""Fingertip pad (thickness, width, length) [m] [P]: on the palmar face, at the tip."""
PAD_FROM_TIP = PAD[2] / 2
"""The pad centre lies this far back from the fingertip [m]."""


def _hinge(name: str, origin: tuple[float, float, float], *, axis: tuple[float, float, float],
           limits: tuple[float, float], effort: float, mimic: str | None = None) -> Joint:
    """A revolute joint with the common speed limit."""
    return Joint(name, "revolute", origin, axis=axis, limits=limits, speed=P.JOINT_SPEED,
                 effort=effort, mimic=mimic)


def upper_limit(finger: str) -> float:
    """Upper limit of the finger's joints [rad]: the pinch closure for the virtual fingers'
    digits, the full 90° range for ring and pinky."""
    return P.PINCH_CLOSED if finger in ("thumb", "index", "middle") else P.FINGER_RANGE


def _finger(name: str) -> Link:
    t, w, l0 = P.FINGER_THICKNESS, P.FINGER_WIDTH, P.PROXIMAL_LENGTH
    ld = P.DISTAL_LENGTH[name]
    hi = upper_limit(name)
    m = P.HAND_MASSES
    eff = P.FINGER_GAIN
    pad_z = ld - PAD_FROM_TIP
    distal = Link(f"{name}_distal",
                  _hinge(f"{name}_j1", (0.0, 0.0, l0), axis=(0.0, -1.0, 0.0),
                         limits=(0.0, hi), effort=eff, mimic=f"{name}_j0"),
                  m["distal"],
                  (_box((t, w, ld - 0.002), (0.0, 0.0, ld / 2 + 0.001), "hand"),
                   _box(PAD, (-t / 2, 0.0, pad_z), "pad")),
                  sites=(Site(f"{name}_tip", (-t / 2 - PAD[0] / 2, 0.0, ld)),))
    return Link(f"{name}_proximal",
                _hinge(f"{name}_j0", P.FINGER_BASES[name], axis=(0.0, -1.0, 0.0),
                       limits=(0.0, hi), effort=eff),
                m["proximal"], (_box((t, w, l0 - 0.004), (0.0, 0.0, l0 / 2), "hand"),),
                (distal,))


def _thumb() -> Link:
    t, w, l0 = P.FINGER_THICKNESS, P.FINGER_WIDTH, P.PROXIMAL_LENGTH
    ld = P.DISTAL_LENGTH["thumb"]
    hi = upper_limit("thumb")
    m = P.HAND_MASSES
    eff = P.FINGER_GAIN
    pad_x = -(ld - PAD_FROM_TIP)
    distal = Link("thumb_distal",
                  _hinge("thumb_j1", (-l0, 0.0, 0.0), axis=(0.0, 1.0, 0.0),
                         limits=(0.0, hi), effort=eff, mimic="thumb_j0"),
                  m["distal"],
                  (_box((ld - 0.002, w, t), (-ld / 2 - 0.001, 0.0, 0.0), "hand"),
                   _box((PAD[2], PAD[1], PAD[0]), (pad_x, 0.0, t / 2), "pad")),
                  sites=(Site("thumb_tip", (-ld, 0.0, t / 2 + PAD[0] / 2)),))
    return Link("thumb_proximal",
                _hinge("thumb_j0", P.THUMB_IN_PALM1, axis=(0.0, 1.0, 0.0),
                       limits=(0.0, hi), effort=eff),
                m["proximal"], (_box((l0 - 0.004, w, t), (-l0 / 2, 0.0, 0.0), "hand"),),
                (distal,))


def _palm2() -> Link:
    bx, by, bz = P.PALM2_BOX
    return Link("palm2", _hinge("palm", P.PALM2_IN_PALM1, axis=(0.0, -1.0, 0.0),
                                limits=P.PALM_LIMITS, effort=P.PALM_GAIN),
                P.HAND_MASSES["palm2"], (_box((bx, by, bz), (0.0, 0.0365, bz / 2 + 0.002),
                                              "hand"),),
                tuple(_finger(f) for f in FINGERS))


def _hand_links(tcp: tuple[float, float, float] | None) -> Link:
    bx, by, bz = P.PALM1_BOX
    cx, cy, cz = P.PALM1_BOX_CENTRE
    cut = P.PALM1_WRIST_CLEARANCE  # the box starts this far from the wrist, for flexion
    palm1 = Link("palm1", Joint("palm1_joint", "fixed", P.PALM1_IN_HAND), P.HAND_MASSES["palm1"],
                 (_box((bx, by, bz - cut), (cx, cy, cz + cut / 2), "hand"),
                  _box((0.024, 0.020, 0.020), (-0.037, 0.0, P.THUMB_IN_PALM1[2]), "dark")),
                 (_palm2(), _thumb()))
    sites: tuple[Site, ...] = (Site("ft", (0.0, 0.0, 0.0)),)
    if tcp is not None:
        sites += (Site("tcp", tcp, as_rotation(R_HAND_TCP)),)
    wrist = Joint("hand_joint", "fixed", (0.0, 0.0, 0.0), as_rotation(R_WRIST_HAND))
    return Link("hand_base", wrist, 0.10,
                (_cyl(0.035, 0.012, (0.0, 0.0, 0.006), material="dark"),), (palm1,), sites)


def closed_configuration() -> dict[str, float]:
    """Hand joints when fully closed on nothing [rad]: thumb, index and middle at the pinch
    closure, ring and pinky tucked, the palm flat."""
    q = {j: P.PINCH_CLOSED for j in HAND_JOINTS if j.split("_")[0] in TIP_SITES}
    q.update({j: P.TUCKED_ANGLE for j in ("ring_j0", "ring_j1", "pinky_j0", "pinky_j1")})
    q["palm"] = 0.0
    return q


@lru_cache(maxsize=1)
def tcp_in_hand() -> tuple[float, float, float]:
    """TCP origin in the hand frame H [m]: midway between the thumb pad and the mean of the
    index and middle pads when the hand is closed (they meet there), i.e. the middle of the
    pads, ``PAD_FROM_TIP`` behind the fingertips."""
    T = frame_poses(_hand_links(None), closed_configuration())
    H_inv = np.linalg.inv(T["hand_base"])
    back = {"thumb": np.array([PAD_FROM_TIP, 0.0, 0.0]),  # tip edge -> pad centre, link frame
            "index": np.array([0.0, 0.0, -PAD_FROM_TIP]),
            "middle": np.array([0.0, 0.0, -PAD_FROM_TIP])}
    pad = {f: (H_inv @ T[s])[:3, 3] + (H_inv @ T[s])[:3, :3] @ back[f]
           for f, s in TIP_SITES.items()}
    mid = 0.5 * (pad["thumb"] + 0.5 * (pad["index"] + pad["middle"]))
    mid[1] = 0.0  # on the thumb's plane (index and middle bases differ by 0.2 mm in z)
    return tuple(float(v) for v in mid)  # type: ignore[return-value]


def hand() -> Link:
    """The hand, rooted at ``hand_base`` (the frame H at the wrist), with its TCP site."""
    return _hand_links(tcp_in_hand())


def _arm_joint(i: int, origin: tuple[float, float, float],
               axis: tuple[float, float, float]) -> Joint:
    return _hinge(P.ARM_JOINTS[i], origin, axis=axis, limits=P.JOINT_LIMITS[i],
                  effort=P.JOINT_EFFORTS[i])


def shoulder_position() -> tuple[float, float, float]:
    """The right shoulder centre in the base frame [m]: 1.375 m above the floor."""
    h, a = np.asarray(P.HIP_POSITION), np.asarray(P.ARMS_CENTRE_FROM_HIP)
    c = h + a
    return (float(c[0]), -P.SHOULDER_HALF_WIDTH, float(c[2]))


def robot() -> Link:
    """The whole tree, rooted at ``base_link`` (the platform, on the floor at its centre)."""
    M = P.LINK_MASSES
    wrist2 = Link("wrist_2_link", _arm_joint(6, (0.0, 0.0, 0.0), (1.0, 0.0, 0.0)),
                  M["wrist_2_link"], (_sphere(0.022, (0.0, 0.0, 0.0), "dark"),),
                  (hand(),))
    wrist1 = Link("wrist_1_link", _arm_joint(5, (0.0, 0.0, -P.FOREARM_LENGTH), (0.0, -1.0, 0.0)),
                  M["wrist_1_link"], (_cyl(0.032, 0.05, (0.0, 0.0, 0.0), "x", "dark"),),
                  (wrist2,))
    underarm = Link("underarm_link",
                    _arm_joint(4, (0.0, 0.0, P.FOREARM_ROLL_OFFSET), (0.0, 0.0, 1.0)),
                    M["underarm_link"], (_cyl(0.047, 0.125, (0.0, 0.0, -0.1175), "z", "arm"),),
                    (wrist1,))
    elbow = Link("elbow_link", _arm_joint(3, (0.0, -P.ELBOW_OFFSET, -P.UPPER_ARM_LENGTH),
                                          (0.0, 1.0, 0.0)),
                 M["elbow_link"], (_cyl(0.042, 0.08, (0.0, 0.0, 0.0), "y", "dark"),),
                 (underarm,))
    upper = Link("upperarm_link", _arm_joint(2, (0.0, 0.0, 0.0), (0.0, 0.0, -1.0)),
                 M["upperarm_link"], (_box((0.083, 0.082, P.UPPER_ARM_BOX_LENGTH),
                                             (0.0, -0.01, -0.055 - P.UPPER_ARM_BOX_LENGTH / 2),
                                             "arm"),),
                 (elbow,))
    sh2 = Link("shoulder_2_link", _arm_joint(1, (0.0, 0.0, 0.0), (-1.0, 0.0, 0.0)),
               M["shoulder_2_link"], (_sphere(0.045, (0.0, 0.0, 0.0), "dark"),),
               (upper,))
    sh1 = Link("shoulder_1_link", _arm_joint(0, shoulder_position(), (0.0, 1.0, 0.0)),
               M["shoulder_1_link"], (_cyl(0.05, 0.04, (0.0, 0.01, 0.0), "y", "dark"),),
               (sh2,))
    hip, arms = np.asarray(P.HIP_POSITION), np.asarray(P.ARMS_CENTRE_FROM_HIP)
    tx, ty, tz = P.TORSO_BOX
    torso_c = (float(hip[0] + arms[0] / 2), 0.0, float(hip[2] + tz / 2 - 0.04))
    head_z = float(hip[2] + arms[2] + P.HEAD_ABOVE_ARMS) + 0.09
    px, py, pz = P.PLATFORM_BOX
    return Link("base_link", None, P.PLATFORM_MASS + P.TORSO_MASS,
                (_box((px, py, pz - 0.10), (0.0, 0.0, (pz - 0.10) / 2), "body"),
                 _box((tx, ty, tz), torso_c, "body"),
                 _sphere(0.09, (0.10, 0.0, head_z), "body")),
                (sh1,))
