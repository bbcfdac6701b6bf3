"""ARMAR-III (platform + fixed torso, right arm, five-finger hand) as a tree of links.

Both model files are written from this one description (:mod:`.modelgen`), so the URDF and the
MJCF cannot drift apart; :func:`forward` gives the same forward kinematics in numpy (the hand's
aperture is read with it, without Pinocchio or MuJoCo). Frames follow the URDF convention: each
link's frame is its parent joint's frame. The arm's frames are parallel to the base frame at
q = 0 (arm hanging down); the hand frames are those of Simox's "Hand R Base" (z out along the
hand, −x the palm side), turned once at the wrist. Inertias: each link's primitives as uniform
solids carrying the link's mass.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ega.embodiments.armar3_hand import params as P

AXIS_VECTORS = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}

R_WRIST_HAND = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
"""Rotation wrist -> hand frame H (columns: x_H, y_H, z_H in the wrist frame): at q = 0 the hand
points down (z_H = −z), its palm faces the body (−x_H = +y) and the index is forward (y_H = −x)."""
_C45 = np.sqrt(0.5)
R_HAND_TCP = np.array([[_C45, 0.0, -_C45], [0.0, 1.0, 0.0], [_C45, 0.0, _C45]])
"""Rotation H -> TCP: pitch −45° about y_H (Simox's GCP / "TCP R Precision" pitch). Z_TCP is the
thumb/finger symmetry axis (−x_H + z_H)/√2, X_TCP = (x_H + z_H)/√2 points from the thumb to the
index and middle, Y_TCP = y_H."""


@dataclass(frozen=True)
class Geom:
    """A collision/visual primitive in its link's frame.

    Attributes:
        kind: ``"box"``, ``"cylinder"`` or ``"sphere"``.
        size: box full extents (x, y, z) [m]; cylinder (radius, length) [m]; sphere (radius,).
        pos: centre in the link frame [m].
        axis: the cylinder's axis (``"x"``, ``"y"`` or ``"z"``); boxes are axis-aligned.
        material: colour class (``body``, ``arm``, ``dark``, ``hand``, ``pad``).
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
        d = {"x": [mass * r * r / 2, radial, radial], "y": [radial, mass * r * r / 2, radial],
             "z": [radial, radial, mass * r * r / 2]}[self.axis]
        return np.diag(d)


@dataclass(frozen=True)
class Joint:
    """The joint from the parent link to this link.

    Attributes:
        name: joint name.
        kind: ``"revolute"`` or ``"fixed"``.
        origin: the child frame's origin in the parent frame [m].
        rotation: (3, 3) the child frame's orientation in the parent frame (at q = 0).
        axis: joint axis in the child frame (unit 3-vector).
        limits: (lower, upper) [rad].
        speed: velocity limit [rad/s].
        effort: torque limit [N·m].
        mimic: the joint this one follows 1:1 (URDF ``<mimic>``, MJCF equality), or None.
    """

    name: str
    kind: str
    origin: tuple[float, float, float]
    rotation: tuple[tuple[float, ...], ...] = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0),
                                               (0.0, 0.0, 1.0))
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    limits: tuple[float, float] = (0.0, 0.0)
    speed: float = P.JOINT_SPEED
    effort: float = 0.0
    mimic: str | None = None


@dataclass(frozen=True)
class Site:
    """A named point (and frame) on a link: fingertip pads, the TCP, the F/T frame.

    Attributes:
        name: site name (also a fixed link of that name in the URDF).
        pos: position in the link frame [m].
        rotation: (3, 3) orientation in the link frame.
    """

    name: str
    pos: tuple[float, float, float]
    rotation: tuple[tuple[float, ...], ...] = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0),
                                               (0.0, 0.0, 1.0))


@dataclass(frozen=True)
class Link:
    """A rigid body: its parent joint, mass, primitives, sites and child links."""

    name: str
    joint: Joint | None
    mass: float
    geoms: tuple[Geom, ...]
    children: tuple[Link, ...] = field(default_factory=tuple)
    sites: tuple[Site, ...] = field(default_factory=tuple)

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


def _rot(axis: NDArray | tuple[float, float, float], angle: float) -> NDArray[np.float64]:
    a = np.asarray(axis, float)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def forward(root: Link, q: Mapping[str, float] | None = None) -> dict[str, NDArray[np.float64]]:
    """T_root_frame (4, 4) of every link and site at joint positions ``q`` [rad] (missing
    joints at 0; a mimic joint follows its leader unless given)."""
    q = dict(q or {})
    out: dict[str, NDArray[np.float64]] = {}

    def visit(link: Link, T_parent: NDArray) -> None:
        T = T_parent.copy()
        j = link.joint
        if j is not None:
            local = np.eye(4)
            local[:3, 3] = j.origin
            local[:3, :3] = np.asarray(j.rotation)
            T = T_parent @ local
            if j.kind == "revolute":
                angle = q.get(j.name, q.get(j.mimic, 0.0) if j.mimic else 0.0)
                M = np.eye(4)
                M[:3, :3] = _rot(j.axis, angle)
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


def _box(size: tuple[float, float, float], pos: tuple[float, float, float],
         material: str = "arm") -> Geom:
    return Geom("box", size, pos, "z", material)


def _cyl(r: float, h: float, pos: tuple[float, float, float], axis: str = "z",
         material: str = "arm") -> Geom:
    return Geom("cylinder", (r, h), pos, axis, material)


def _mat(R: NDArray) -> tuple[tuple[float, ...], ...]:
    return tuple(tuple(float(v) for v in row) for row in np.asarray(R))
