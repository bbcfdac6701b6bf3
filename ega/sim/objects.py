"""Object descriptions: an object is a rigid body made of convex pieces.

Frame of an object: origin on its base at z = 0, the object's lowest point when upright, z up;
centred in its bounding box in x and y, except that a handle does not move the origin away
from the axis of a round object (mug, jug, pan, pot).

Concave objects (cups, bowls, pans) are built from several convex pieces so that their inside
is really hollow (a gripper finger fits inside a cup and can pinch its wall).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

import numpy as np
from numpy.typing import NDArray

PieceKind = Literal["box", "cylinder", "sphere", "capsule", "mesh"]
COLLISION_GROUP = 3
"""MuJoCo geom group of collision-only pieces (not rendered by default, not seen by the
oracle, whose groups are 0–2)."""


@dataclass(frozen=True, eq=False)
class Piece:
    """One convex piece of an object, in the object frame.

    Attributes:
        kind: MuJoCo primitive type, or ``mesh`` (a convex hull of ``vertices``).
        size: MuJoCo size parameters [m]: box half-extents (3); cylinder/capsule (radius,
            half-length); sphere (radius,). Unused for meshes.
        pos: (3,) centre [m].
        quat: (4,) orientation (w, x, y, z).
        vertices: (N, 3) mesh vertices [m] (mesh pieces only), in the object frame.
        faces: (M, 3) triangle indices (mesh pieces only).
    """

    kind: PieceKind
    size: tuple[float, ...] = ()
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    vertices: NDArray[np.float64] | None = None
    faces: NDArray[np.int32] | None = None

    def volume(self) -> float:
        """Volume [m³] (convex hull volume for a mesh)."""
        s = self.size
        if self.kind == "box":
            return 8.0 * s[0] * s[1] * s[2]
        if self.kind == "cylinder":
            return math.pi * s[0] ** 2 * 2.0 * s[1]
        if self.kind == "sphere":
            return 4.0 / 3.0 * math.pi * s[0] ** 3
        if self.kind == "capsule":
            return math.pi * s[0] ** 2 * 2.0 * s[1] + 4.0 / 3.0 * math.pi * s[0] ** 3
        import trimesh

        return float(trimesh.Trimesh(self.vertices, self.faces).convex_hull.volume)

    def corners(self) -> NDArray[np.float64]:
        """(K, 3) points whose convex hull contains the piece, in the object frame [m]."""
        if self.kind == "mesh":
            assert self.vertices is not None
            return np.asarray(self.vertices, dtype=float)
        s = self.size
        if self.kind == "box":
            h = np.array(s[:3])
        elif self.kind == "sphere":
            h = np.array([s[0]] * 3)
        elif self.kind == "cylinder":
            h = np.array([s[0], s[0], s[1]])
        else:  # capsule
            h = np.array([s[0], s[0], s[1] + s[0]])
        signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
        return signs * h @ quat_to_matrix(self.quat).T + np.asarray(self.pos)


@dataclass(frozen=True, eq=False)
class ObjectDef:
    """A graspable object.

    Attributes:
        name: library name (or a name derived from a mesh file).
        pieces: its convex pieces.
        mass: total mass [kg], spread over the pieces by volume.
        friction: sliding friction coefficient.
        color: RGB in [0, 1].
        description: one line.
        tags: free-form labels (``hollow``, ``mesh``, ...).
        visual: whole meshes drawn instead of the pieces (a decomposed user mesh): when set,
            the pieces only collide (hidden, geom group :data:`COLLISION_GROUP`) and these
            are rendered and seen by the oracle, without colliding or mass.
    """

    name: str
    pieces: tuple[Piece, ...]
    mass: float
    friction: float = 0.8
    color: tuple[float, float, float] = (0.5, 0.5, 0.5)
    description: str = ""
    tags: frozenset[str] = field(default_factory=frozenset)
    visual: tuple[Piece, ...] = ()

    @cached_property
    def hull_points(self) -> NDArray[np.float64]:
        """(K, 3) points whose convex hull contains the object, object frame [m]."""
        pts = np.vstack([p.corners() for p in self.pieces])
        if len(pts) > 64:
            from scipy.spatial import ConvexHull, QhullError

            try:
                pts = pts[ConvexHull(pts).vertices]
            except (QhullError, ValueError):  # degenerate: keep all points
                pass
        return pts

    def bounds(self) -> NDArray[np.float64]:
        """(2, 3) axis-aligned bounding box [min, max] in the object frame [m]."""
        pts = self.hull_points
        return np.vstack([pts.min(axis=0), pts.max(axis=0)])

    @property
    def size(self) -> NDArray[np.float64]:
        """(3,) bounding-box extents [m]."""
        b = self.bounds()
        return b[1] - b[0]

    def piece_masses(self) -> list[float]:
        """Mass of each piece [kg], proportional to its volume."""
        vols = np.array([max(p.volume(), 1e-12) for p in self.pieces])
        return list(self.mass * vols / vols.sum())


def quat_to_matrix(q: tuple[float, float, float, float] | NDArray) -> NDArray[np.float64]:
    """(3, 3) rotation of a unit quaternion (w, x, y, z)."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def rpy_to_matrix(rpy: tuple[float, float, float] | NDArray) -> NDArray[np.float64]:
    """(3, 3) rotation R = Rz(yaw) Ry(pitch) Rx(roll) [rad]."""
    r, p, y = (float(a) for a in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), \
        math.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def matrix_to_quat(R: NDArray) -> tuple[float, float, float, float]:
    """Unit quaternion (w, x, y, z) of a rotation matrix."""
    import mujoco

    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, dtype=float).reshape(9))
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def axis_angle_quat(axis: tuple[float, float, float], angle: float) -> tuple[float, ...]:
    """Quaternion (w, x, y, z) of a rotation by ``angle`` [rad] about ``axis``."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    s = math.sin(angle / 2)
    return (math.cos(angle / 2), *(float(v) for v in a * s))


# --- builders for compound shapes ---------------------------------------------------------------


def box(hx: float, hy: float, hz: float, pos=(0.0, 0.0, 0.0), quat=(1.0, 0, 0, 0)) -> Piece:
    """A box piece with half-extents [m]."""
    return Piece("box", (hx, hy, hz), tuple(pos), tuple(quat))  # type: ignore[arg-type]


def cylinder(radius: float, half_height: float, pos=(0.0, 0.0, 0.0),
             quat=(1.0, 0, 0, 0)) -> Piece:
    """A cylinder piece along its z axis [m]."""
    return Piece("cylinder", (radius, half_height), tuple(pos), tuple(quat))  # type: ignore


def capsule(radius: float, half_length: float, pos=(0.0, 0.0, 0.0),
            quat=(1.0, 0, 0, 0)) -> Piece:
    """A capsule piece along its z axis [m]."""
    return Piece("capsule", (radius, half_length), tuple(pos), tuple(quat))  # type: ignore


def ring(radius: float, thickness: float, z0: float, z1: float, n: int = 16,
         flare: float = 0.0) -> list[Piece]:
    """A hollow wall: ``n`` boxes around the z axis between heights z0 and z1 [m].

    ``radius`` is the mid-wall radius at the bottom; ``flare`` [rad] tilts the wall outwards
    (a bowl). The boxes overlap slightly so that the wall has no gaps.
    """
    pieces = []
    h = z1 - z0
    slant = h / math.cos(flare)
    rc = radius + 0.5 * h * math.tan(flare)  # mid-wall radius at mid height
    half_w = rc * math.tan(math.pi / n) * 1.08 + 0.5 * thickness * math.tan(math.pi / n)
    for k in range(n):
        phi = 2 * math.pi * k / n
        q_yaw = np.array(axis_angle_quat((0, 0, 1), phi))
        q_tilt = np.array(axis_angle_quat((0, 1, 0), flare))
        q = _qmul(q_yaw, q_tilt)
        zc = z0 + 0.5 * h + 0.5 * thickness * math.sin(flare)  # lowest corner at z0
        pos = (rc * math.cos(phi), rc * math.sin(phi), zc)
        pieces.append(box(0.5 * thickness, half_w, 0.5 * slant, pos, tuple(q)))
    return pieces


def _qmul(a: NDArray, b: NDArray) -> NDArray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def handle(x_attach: float, z0: float, z1: float, reach: float, radius: float = 0.005,
           angle: float = 0.0) -> list[Piece]:
    """A C-shaped handle: two horizontal capsules from the wall and a vertical grip [m].

    Attached at radius ``x_attach`` between heights z0 and z1, sticking out by ``reach``, at
    azimuth ``angle`` [rad] about z.
    """
    rz = rpy_to_matrix((0, 0, angle))
    q_h = axis_angle_quat((0, 1, 0), math.pi / 2)
    qz = np.array(axis_angle_quat((0, 0, 1), angle))
    q_h_rot = tuple(_qmul(qz, np.array(q_h)))
    xm = x_attach + 0.5 * reach
    top = rz @ np.array([xm, 0, z1])
    bot = rz @ np.array([xm, 0, z0])
    grip = rz @ np.array([x_attach + reach, 0, 0.5 * (z0 + z1)])
    return [
        capsule(radius, 0.5 * reach, tuple(top), q_h_rot),
        capsule(radius, 0.5 * reach, tuple(bot), q_h_rot),
        capsule(radius, 0.5 * (z1 - z0), tuple(grip)),
    ]
