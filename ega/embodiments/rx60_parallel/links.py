"""The RX60 + F/T + PG70 as a tree of links with primitive geometry, from :mod:`.params`.

Both model files are written from this one description (:mod:`.modelgen`), so the URDF and the
MJCF cannot drift apart. Frames follow the URDF convention: each link's frame is its parent
joint's frame; at the zero pose every frame is parallel to the base frame (z up, x forward).
Inertias are those of the link's own primitives as uniform solids scaled to the link's mass.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ega.embodiments.rx60_parallel import params as P

AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0),
        "-x": (-1.0, 0.0, 0.0)}


@dataclass(frozen=True)
class Geom:
    """A collision/visual primitive in its link's frame.

    Attributes:
        kind: ``"box"`` or ``"cylinder"``.
        size: box full extents (x, y, z) [m]; cylinder (radius, length) [m].
        pos: centre in the link frame [m].
        axis: the cylinder's axis (``"x"``, ``"y"`` or ``"z"``); boxes are axis-aligned.
        material: colour class (``arm``, ``dark``, ``gripper``, ``pad``, ``sensor``).
    """

    kind: str
    size: tuple[float, ...]
    pos: tuple[float, float, float]
    axis: str = "z"
    material: str = "arm"

    def volume(self) -> float:
        """[m³]"""
        if self.kind == "box":
            return float(np.prod(self.size))
        r, h = self.size
        return float(np.pi * r * r * h)

    def inertia(self, mass: float) -> NDArray[np.float64]:
        """(3, 3) inertia about the centre, in the link frame, for ``mass`` [kg·m²]."""
        if self.kind == "box":
            x, y, z = self.size
            return mass / 12.0 * np.diag([y * y + z * z, x * x + z * z, x * x + y * y])
        r, h = self.size
        radial = mass * (3 * r * r + h * h) / 12.0
        axial = mass * r * r / 2.0
        d = {"x": [axial, radial, radial], "y": [radial, axial, radial],
             "z": [radial, radial, axial]}[self.axis]
        return np.diag(d)


@dataclass(frozen=True)
class Joint:
    """The joint from the parent link to this link.

    Attributes:
        name: joint name.
        kind: ``"revolute"``, ``"prismatic"`` or ``"fixed"``.
        origin: the child frame's origin in the parent frame [m] (no rotation).
        axis: joint axis in the child frame.
        limits: (lower, upper) [rad] or [m].
        speed: velocity limit [rad/s] or [m/s].
        effort: torque [N·m] or force [N] limit.
    """

    name: str
    kind: str
    origin: tuple[float, float, float]
    axis: str = "z"
    limits: tuple[float, float] = (0.0, 0.0)
    speed: float = 0.0
    effort: float = 0.0


@dataclass(frozen=True)
class Link:
    """A rigid body: its parent joint, mass, primitives and child links."""

    name: str
    joint: Joint | None
    mass: float
    geoms: tuple[Geom, ...]
    children: tuple[Link, ...] = field(default_factory=tuple)

    def inertial(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Centre of mass [m] and (3, 3) inertia about it [kg·m²], in the link frame."""
        from ega.api import composite_inertial

        return composite_inertial(self.geoms, self.mass)

    def walk(self) -> list[Link]:
        """This link and its descendants, depth first."""
        out = [self]
        for c in self.children:
            out.extend(c.walk())
        return out


def _cyl(r: float, h: float, pos: tuple[float, float, float], axis: str = "z",
         material: str = "arm") -> Geom:
    return Geom("cylinder", (r, h), pos, axis, material)


def _box(size: tuple[float, float, float], pos: tuple[float, float, float],
         material: str = "arm") -> Geom:
    return Geom("box", size, pos, "z", material)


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
                  "x" if s > 0 else "-x", (0.0, P.JAW_STROKE), 0.095 / 2, P.GRIP_FORCE)
    return Link(f"jaw_{side}_link", joint, P.JAW_MASS, geoms)


def _arm_joint(i: int, origin: tuple[float, float, float], axis: str) -> Joint:
    return Joint(P.ARM_JOINTS[i], "revolute", origin, axis, P.JOINT_LIMITS[i],
                 P.JOINT_SPEEDS[i], P.JOINT_EFFORTS[i])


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
    flange = Link("flange", _arm_joint(5, (0.0, 0.0, P.FLANGE_LENGTH), "z"), M["flange"],
                  (_cyl(P.FLANGE_RADIUS, 0.010, (0.0, 0.0, -0.005), material="dark"),), (ft,))
    wrist = Link("wrist_link", _arm_joint(4, (0.0, 0.0, P.FOREARM_LENGTH - P.J4_OFFSET), "y"),
                 M["wrist_link"],
                 (_cyl(P.WRIST_RADIUS, P.WRIST_WIDTH, (0.0, 0.0, 0.0), "y", "dark"),
                  _cyl(0.025, 0.035, (0.0, 0.0, 0.0375), material="dark")), (flange,))
    fork_z = P.FOREARM_LENGTH - P.J4_OFFSET - 0.03
    forearm = Link("forearm_link", _arm_joint(3, (0.0, 0.0, P.J4_OFFSET), "z"), M["forearm_link"],
                   (_cyl(0.045, 0.15, (0.0, 0.0, 0.075)),
                    _box((0.06, 0.012, 0.08), (0.0, 0.052, fork_z)),
                    _box((0.06, 0.012, 0.08), (0.0, -0.052, fork_z))), (wrist,))
    elbow = Link("elbow_link", _arm_joint(2, (0.0, P.LATERAL_OFFSET, P.ARM_LENGTH), "y"),
                 M["elbow_link"],
                 (_cyl(P.FOREARM_RADIUS, 0.09, (0.0, 0.0, 0.0), "y"),
                  _cyl(0.05, P.J4_OFFSET, (0.0, 0.0, P.J4_OFFSET / 2))), (forearm,))
    arm = Link("arm_link", _arm_joint(1, (0.0, 0.0, P.SHOULDER_HEIGHT - P.J1_HEIGHT), "y"),
               M["arm_link"],
               (_box((0.09, 0.06, P.ARM_LENGTH + 0.09), (0.0, -0.035, P.ARM_LENGTH / 2)),),
               (elbow,))
    shoulder = Link("shoulder_link", _arm_joint(0, (0.0, 0.0, P.J1_HEIGHT), "z"),
                    M["shoulder_link"],
                    (_cyl(0.09, 0.12, (0.0, 0.0, 0.06)),
                     _cyl(0.085, 0.14, (0.0, -0.02, P.SHOULDER_HEIGHT - P.J1_HEIGHT), "y")),
                    (arm,))
    return Link("base_link", None, M["base_link"],
                (_cyl(0.10, P.J1_HEIGHT, (0.0, 0.0, P.J1_HEIGHT / 2)),
                 _box((0.10, 0.14, 0.12), (-0.14, 0.0, 0.06), "dark")), (shoulder,))
