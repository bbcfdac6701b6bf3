"""The link tree: :class:`Link`, :class:`Joint`, :class:`Geom`, :class:`Site` and its numpy
forward kinematics (:func:`frame_poses`). Units: m, rad, kg (see the package docstring)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ega.robot.rigid_body import composite_inertial

Vec3 = tuple[float, float, float]
Rotation = tuple[tuple[float, ...], ...]
"""A (3, 3) rotation matrix as nested tuples (rows), hashable for the frozen dataclasses."""
IDENTITY: Rotation = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))

GEOM_KINDS = {"box": 3, "cylinder": 2, "sphere": 1}
"""Geom kind -> how many numbers its ``size`` has."""
JOINT_KINDS = ("revolute", "prismatic", "fixed")
CYLINDER_AXES = ("x", "y", "z")


def as_rotation(R: ArrayLike) -> Rotation:
    """``R`` (3, 3) as the nested tuples :class:`Joint` and :class:`Site` take."""
    return tuple(tuple(float(v) for v in row) for row in np.asarray(R, float).reshape(3, 3))


@dataclass(frozen=True)
class Geom:
    """A collision/visual primitive in its link's frame.

    Attributes:
        kind: ``"box"``, ``"cylinder"`` or ``"sphere"``.
        size: box full extents (x, y, z) [m]; cylinder (radius, length) [m]; sphere (radius,).
        pos: centre in the link frame [m].
        axis: the cylinder's axis (``"x"``, ``"y"`` or ``"z"``); boxes are axis-aligned.
        material: colour name (a key of the writers' ``materials``).
    """

    kind: str
    size: tuple[float, ...]
    pos: Vec3
    axis: str = "z"
    material: str = "default"

    def __post_init__(self) -> None:
        if GEOM_KINDS.get(self.kind) != len(self.size) or self.axis not in CYLINDER_AXES:
            raise ValueError(f"bad geom {self.kind!r} size {self.size} axis {self.axis!r}")

    @classmethod
    def box(cls, size: Vec3, pos: Vec3, material: str = "default") -> Geom:
        """A box of full extents ``size`` [m] centred at ``pos`` [m]."""
        return cls("box", size, pos, "z", material)

    @classmethod
    def cylinder(cls, radius: float, length: float, pos: Vec3, axis: str = "z",
                 material: str = "default") -> Geom:
        """A cylinder [m] along the link's ``axis``, centred at ``pos`` [m]."""
        return cls("cylinder", (radius, length), pos, axis, material)

    @classmethod
    def sphere(cls, radius: float, pos: Vec3, material: str = "default") -> Geom:
        """A sphere of ``radius`` [m] centred at ``pos`` [m]."""
        return cls("sphere", (radius,), pos, "z", material)

    def volume(self) -> float:
        """[m³]"""
        if self.kind == "box":
            return float(np.prod(self.size))
        if self.kind == "sphere":
            return float(4.0 / 3.0 * np.pi * self.size[0] ** 3)
        r, h = self.size
        return float(np.pi * r * r * h)

    def inertia(self, mass: float) -> NDArray[np.float64]:
        """(3, 3) inertia about the centre, in the link frame, for ``mass`` [kg·m²]."""
        if self.kind == "box":
            x, y, z = self.size
            return mass / 12.0 * np.diag([y * y + z * z, x * x + z * z, x * x + y * y])
        if self.kind == "sphere":
            return np.eye(3) * 0.4 * mass * self.size[0] ** 2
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
        origin: the child frame's origin in the parent frame [m].
        rotation: (3, 3) the child frame's orientation in the parent frame at q = 0.
        axis: joint axis in the child frame (unit 3-vector).
        limits: (lower, upper) [rad] or [m].
        speed: velocity limit [rad/s] or [m/s].
        effort: torque [N·m] or force [N] limit.
        mimic: the joint this one follows 1:1 (URDF ``<mimic>``), or None.
    """

    name: str
    kind: str
    origin: Vec3
    rotation: Rotation = IDENTITY
    axis: Vec3 = (0.0, 0.0, 1.0)
    limits: tuple[float, float] = (0.0, 0.0)
    speed: float = 0.0
    effort: float = 0.0
    mimic: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in JOINT_KINDS:
            raise ValueError(f"joint {self.name!r}: kind {self.kind!r} not in {JOINT_KINDS}")


@dataclass(frozen=True)
class Site:
    """A named frame on a link (fingertips, the TCP, a sensor frame).

    Attributes:
        name: site name (also a fixed link of that name in the URDF).
        pos: position in the link frame [m].
        rotation: (3, 3) orientation in the link frame.
    """

    name: str
    pos: Vec3
    rotation: Rotation = IDENTITY


@dataclass(frozen=True)
class Link:
    """A rigid body: its parent joint (None at the root), mass [kg], primitives, child links
    and sites."""

    name: str
    joint: Joint | None
    mass: float
    geoms: tuple[Geom, ...] = ()
    children: tuple[Link, ...] = field(default_factory=tuple)
    sites: tuple[Site, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        if self.mass > 0 and not self.geoms:
            raise ValueError(f"link {self.name!r}: a mass needs geoms to spread over")

    def inertial(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Centre of mass [m] and (3, 3) inertia about it [kg·m²], in the link frame."""
        return composite_inertial(self.geoms, self.mass)

    def walk(self) -> list[Link]:
        """This link and its descendants, depth first."""
        out = [self]
        for c in self.children:
            out.extend(c.walk())
        return out

    def is_frame(self) -> bool:
        """A massless leaf without geoms or sites on a fixed joint: a frame (e.g. the TCP),
        written as a ``<site>`` in the MJCF."""
        return (self.joint is not None and self.joint.kind == "fixed" and self.mass == 0
                and not self.geoms and not self.children and not self.sites)


def _axis_angle(axis: ArrayLike, angle: float) -> NDArray[np.float64]:
    a = np.asarray(axis, float)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def frame_poses(root: Link, q: Mapping[str, float] | None = None
                ) -> dict[str, NDArray[np.float64]]:
    """T_root_frame (4, 4) of every link and site at joint positions ``q`` [rad] or [m]
    (missing joints at 0; a mimic joint follows its leader unless given)."""
    q = dict(q or {})
    out: dict[str, NDArray[np.float64]] = {}

    def visit(link: Link, T_parent: NDArray[np.float64]) -> None:
        T = T_parent.copy()
        j = link.joint
        if j is not None:
            local = np.eye(4)
            local[:3, 3] = j.origin
            local[:3, :3] = np.asarray(j.rotation)
            T = T_parent @ local
            if j.kind != "fixed":
                x = q.get(j.name, q.get(j.mimic, 0.0) if j.mimic else 0.0)
                M = np.eye(4)
                if j.kind == "revolute":
                    M[:3, :3] = _axis_angle(j.axis, x)
                else:
                    M[:3, 3] = x * np.asarray(j.axis, float)
                T = T @ M
        out[link.name] = T
        for s in link.sites:
            S = np.eye(4)
            S[:3, :3] = np.asarray(s.rotation)
            S[:3, 3] = s.pos
            out[s.name] = T @ S
        for c in link.children:
            visit(c, T)

    visit(root, np.eye(4))
    return out
