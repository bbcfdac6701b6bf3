"""The RX60 + F/T + PG70 as a tree of links with primitive geometry, from :mod:`.params`.

Both model files are written from this one description (:mod:`.modelgen`), so the URDF and the
MJCF cannot drift apart. Frames follow the URDF convention: each link's frame is its parent
joint's frame; at the zero pose every frame is parallel to the base frame (z up, x forward).
Inertias are those of the link's own primitives as uniform solids scaled to the link's mass.
"""

from __future__ import annotations

from ega.api import Geom, Joint, Link
from ega.embodiments.rx60_parallel import params as P

Y, Z = (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)
_box, _cyl = Geom.box, Geom.cylinder


def _jaw(side: str) -> Link:
    s = 1.0 if side == "right" else -1.0
    cx, cy, cz = P.CARRIER
    fx, fy, fz = P.FINGER
    px, py, pz = P.PAD
    geoms = (
        _box(P.CARRIER, (s * (P.CARRIER_GAP + cx / 2), 0.0, cz / 2), "dark"),
        _box(P.FINGER, (s * (px + fx / 2), 0.0, cz + fz / 2), "gripper"),
        _box(P.PAD, (s * px / 2, 0.0, cz + fz - pz / 2), "pad"),
    )
    joint = Joint(f"jaw_{side}", "prismatic", (0.0, 0.0, P.PG70_BODY[2]),
                  axis=(s, 0.0, 0.0), limits=(0.0, P.JAW_STROKE), speed=0.095 / 2,
                  effort=P.GRIP_FORCE, mimic="jaw_left" if s > 0 else None)
    return Link(f"jaw_{side}_link", joint, P.JAW_MASS, geoms)


def _arm_joint(i: int, origin: tuple[float, float, float],
               axis: tuple[float, float, float]) -> Joint:
    return Joint(P.ARM_JOINTS[i], "revolute", origin, axis=axis, limits=P.JOINT_LIMITS[i],
                 speed=P.JOINT_SPEEDS[i], effort=P.JOINT_EFFORTS[i])


def robot() -> Link:
    """The whole tree, rooted at ``base_link`` (on the floor, under J1)."""
    M = P.LINK_MASSES
    bx, by, bz = P.PG70_BODY
    tcp = Link("tcp", Joint("tcp_joint", "fixed", (0.0, 0.0, P.TCP_IN_PG70)), 0.0, ())
    pg70 = Link("pg70", Joint("ft_to_pg70", "fixed", (0.0, 0.0, P.FT_HEIGHT)), P.PG70_BODY_MASS,
                (_box(P.PG70_BODY, (0.0, 0.0, bz / 2), "gripper"),),
                (_jaw("left"), _jaw("right"), tcp))
    ft = Link("ft_sensor", Joint("flange_to_ft", "fixed", (0.0, 0.0, 0.0)), P.FT_MASS,
              (_cyl(P.FT_RADIUS, P.FT_HEIGHT, (0.0, 0.0, P.FT_HEIGHT / 2), material="sensor"),),
              (pg70,))
    flange = Link("flange", _arm_joint(5, (0.0, 0.0, P.FLANGE_LENGTH), Z), M["flange"],
                  (_cyl(P.FLANGE_RADIUS, 0.010, (0.0, 0.0, -0.005), material="dark"),), (ft,))
    wrist = Link("wrist_link", _arm_joint(4, (0.0, 0.0, P.FOREARM_LENGTH - P.J4_OFFSET), Y),
                 M["wrist_link"],
                 (_cyl(P.WRIST_RADIUS, P.WRIST_WIDTH, (0.0, 0.0, 0.0), "y", "dark"),
                  _cyl(0.025, 0.035, (0.0, 0.0, 0.0375), material="dark")), (flange,))
    fork_z = P.FOREARM_LENGTH - P.J4_OFFSET - 0.03
    forearm = Link("forearm_link", _arm_joint(3, (0.0, 0.0, P.J4_OFFSET), Z), M["forearm_link"],
                   (_cyl(0.045, 0.15, (0.0, 0.0, 0.075), material="arm"),
                    _box((0.06, 0.012, 0.08), (0.0, 0.052, fork_z), "arm"),
                    _box((0.06, 0.012, 0.08), (0.0, -0.052, fork_z), "arm")), (wrist,))
    elbow = Link("elbow_link", _arm_joint(2, (0.0, P.LATERAL_OFFSET, P.ARM_LENGTH), Y),
                 M["elbow_link"],
                 (_cyl(P.FOREARM_RADIUS, 0.09, (0.0, 0.0, 0.0), "y", "arm"),
                  _cyl(0.05, P.J4_OFFSET, (0.0, 0.0, P.J4_OFFSET / 2), material="arm")),
                 (forearm,))
    arm = Link("arm_link", _arm_joint(1, (0.0, 0.0, P.SHOULDER_HEIGHT - P.J1_HEIGHT), Y),
               M["arm_link"],
               (_box((0.09, 0.06, P.ARM_LENGTH + 0.09), (0.0, -0.035, P.ARM_LENGTH / 2),
                     "arm"),), (elbow,))
    shoulder = Link("shoulder_link", _arm_joint(0, (0.0, 0.0, P.J1_HEIGHT), Z),
                    M["shoulder_link"],
                    (_cyl(0.09, 0.12, (0.0, 0.0, 0.06), material="arm"),
                     _cyl(0.085, 0.14, (0.0, -0.02, P.SHOULDER_HEIGHT - P.J1_HEIGHT), "y",
                          "arm")),
                    (arm,))
    return Link("base_link", None, M["base_link"],
                (_cyl(0.10, P.J1_HEIGHT, (0.0, 0.0, P.J1_HEIGHT / 2), material="arm"),
                 _box((0.10, 0.14, 0.12), (-0.14, 0.0, 0.06), "dark")), (shoulder,))
