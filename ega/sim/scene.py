"""What a simulated scene holds: objects with their drop poses, an optional table, the rig.

A :class:`Scene` is plain data, fully resolved (random objects already drawn), so the same
scene always builds the same world. Load one with :func:`ega.sim.presets.load_scene`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from ega.sim.objects import ObjectDef, rpy_to_matrix
from ega.sim.rig import RigConfig

DROP_CLEARANCE = 0.005
"""Objects start this far above the surface (or the object below) before settling [m]."""


@dataclass(frozen=True)
class TableConfig:
    """A table as work surface.

    Attributes:
        center: (x, y) of the table top centre [m].
        size: (x, y) full extents of the top [m].
        height: height of the top above the floor [m].
        color: RGB in [0, 1].
    """

    center: tuple[float, float] = (0.5, 0.0)
    size: tuple[float, float] = (0.6, 0.8)
    height: float = 0.4
    color: tuple[float, float, float] = (0.55, 0.40, 0.25)


@dataclass(frozen=True)
class Workspace:
    """Where random objects are placed: x and y ranges on the work surface [m]."""

    x: tuple[float, float] = (0.35, 0.65)
    y: tuple[float, float] = (-0.2, 0.2)

    @property
    def center(self) -> tuple[float, float]:
        """(x, y) centre [m]."""
        return (0.5 * (self.x[0] + self.x[1]), 0.5 * (self.y[0] + self.y[1]))


@dataclass(frozen=True, eq=False)
class Placement:
    """An object and where it is dropped from.

    Attributes:
        obj: the object.
        position: (x, y, z): x, y on the work surface [m]; z the height of the object's lowest
            point above the surface (0: resting on it) before the drop clearance is added.
        rpy: roll, pitch, yaw of the object frame [rad].
        entry: where it came from, for messages (``object[2]``, ``random[0]``).
    """

    obj: ObjectDef
    position: tuple[float, float, float]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    entry: str = ""

    @property
    def rotation(self) -> NDArray[np.float64]:
        """(3, 3) orientation of the object in the world."""
        return rpy_to_matrix(self.rpy)

    @cached_property
    def _rotated_corners(self) -> NDArray[np.float64]:
        return self.obj.hull_points @ self.rotation.T

    @cached_property
    def _footprint(self) -> tuple[NDArray[np.float64], float]:
        pts = self._rotated_corners
        c = np.asarray(self.position[:2], float)
        return c, float(np.max(np.linalg.norm(pts[:, :2], axis=1)))

    def footprint(self) -> tuple[NDArray[np.float64], float]:
        """((2,) centre, radius) of a circle covering the object's shadow on the surface [m]."""
        return self._footprint

    @cached_property
    def polygon(self) -> NDArray[np.float64]:
        """(K, 2) convex outline of the object's shadow on the surface, world x, y [m]."""
        from scipy.spatial import ConvexHull, QhullError

        xy = self._rotated_corners[:, :2]
        try:
            xy = xy[ConvexHull(xy).vertices]
        except (QhullError, ValueError):
            pass
        return xy + np.asarray(self.position[:2], float)

    def drop_pose(self, surface_height: float) -> NDArray[np.float64]:
        """(4, 4) pose of the object frame at the start of settling [m]."""
        pts = self._rotated_corners
        T = np.eye(4)
        T[:3, :3] = self.rotation
        T[:3, 3] = (self.position[0], self.position[1],
                    surface_height + self.position[2] + DROP_CLEARANCE - pts[:, 2].min())
        return T

    def z_range(self) -> tuple[float, float]:
        """(low, high) heights of the object above the surface at the drop [m]."""
        pts = self._rotated_corners
        lo = self.position[2] + DROP_CLEARANCE
        return lo, lo + float(np.ptp(pts[:, 2]))

    def overlaps(self, other: Placement, margin: float = 0.005) -> bool:
        """True when the two drop volumes (shadow outlines × height ranges) come closer than
        ``margin`` [m]."""
        (c1, r1), (c2, r2) = self.footprint(), other.footprint()
        if np.linalg.norm(c1 - c2) >= r1 + r2 + margin:
            return False
        (a0, a1), (b0, b1) = self.z_range(), other.z_range()
        if not (a0 < b1 + margin and b0 < a1 + margin):
            return False
        return not _separated(self.polygon, other.polygon, margin)


def _separated(p: NDArray[np.float64], q: NDArray[np.float64], margin: float) -> bool:
    """True when a line separates the convex polygons p and q with a gap > ``margin``."""
    for poly in (p, q):
        edges = np.roll(poly, -1, axis=0) - poly
        normals = np.column_stack([edges[:, 1], -edges[:, 0]])
        lengths = np.linalg.norm(normals, axis=1)
        normals = normals[lengths > 1e-12] / lengths[lengths > 1e-12, None]
        pp, qq = p @ normals.T, q @ normals.T
        gap = np.maximum(qq.min(axis=0) - pp.max(axis=0), pp.min(axis=0) - qq.max(axis=0))
        if np.any(gap > margin):
            return True
    return False


@dataclass(frozen=True, eq=False)
class Scene:
    """A fully resolved scene.

    Attributes:
        name: the scene file path or preset name it came from.
        seed: the seed its random parts were drawn with.
        placements: the objects.
        table: the table, or None for objects on the foam floor.
        rig: the stereo rig.
        workspace: the region random objects were placed in.
        corral: optional (x, y, half_size) or (x, y, half_x, half_y) [m] of temporary walls
            around the drop region: the objects settle inside, the walls are removed and they
            settle again (a pile; a complex scene redrawn in a small region).
        look: how surfaces are rendered (:data:`ega.sim.textures.LOOKS`): ``textured`` (grain
            on objects, table and floor) or ``flat`` (colours only).
        bin: optional (x_min, y_min, x_max, y_max, floor, top) [m] of a bin with thin walls
            from ``floor`` up to ``top`` around that footprint: the drop zone of a robot's
            world (:func:`ega.execution.robot_world`), so that released objects stay in it.
    """

    name: str
    seed: int = 0
    placements: tuple[Placement, ...] = ()
    table: TableConfig | None = None
    rig: RigConfig = field(default_factory=RigConfig)
    workspace: Workspace = field(default_factory=Workspace)
    corral: tuple[float, ...] | None = None
    look: str = "textured"
    bin: tuple[float, ...] | None = None

    @property
    def surface_height(self) -> float:
        """Height of the work surface above the floor [m]."""
        return 0.0 if self.table is None else self.table.height
