"""Grasps computed from an object's known geometry: the smoke test of a new embodiment.

Not the method (which knows nothing about objects) — a reference grasp that should work on any
embodiment: a top-down encompassing grasp (EGA 1) across the object's narrower horizontal side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ega.errors import EgaError
from ega.sim.place_on import region_of_box
from ega.sim.scene import Placement, Scene, TableConfig
from ega.sim.world import PlacedObject
from ega.specs import GraspCapabilities

if TYPE_CHECKING:
    from ega.sim.embodiment import SimulatedEmbodiment

CLEARANCE = 0.02
"""Initial aperture beyond the object's width [m]."""
FLOOR_CLEARANCE = 0.008
"""Fingertips stay this far above the surface [m]."""
RIM_BAND = 0.003
"""A rim grasp's rim: the hull points within this of the object's top [m]."""


@dataclass(frozen=True)
class KnownGrasp:
    """A grasp from geometry: ``tcp`` (4×4 T_world_tcp [m]), ``aperture`` [m], ``width`` of the
    object across the fingers [m]."""

    tcp: NDArray[np.float64]
    aperture: float
    width: float


def top_grasp(obj: PlacedObject, capabilities: GraspCapabilities,
              surface_height: float = 0.0) -> KnownGrasp:
    """Top-down grasp of ``obj`` (Z_TCP = −z_world) with X_TCP across its narrower
    horizontal side, the pads' middle ``grasp_depth`` below its top (fingertips at least
    :data:`FLOOR_CLEARANCE` above the surface)."""
    T = obj.pose()
    pts = obj.definition.hull_points @ T[:3, :3].T + T[:3, 3]
    axes = [T[:3, 0], T[:3, 1], T[:3, 2]]
    horizontal = [np.array([a[0], a[1], 0.0]) for a in axes]
    horizontal = [h / np.linalg.norm(h) for h in horizontal if np.linalg.norm(h) > 0.5]
    if not horizontal:
        horizontal = [np.array([1.0, 0.0, 0.0])]
    best = None
    for x in horizontal + [np.cross([0.0, 0.0, 1.0], h) for h in horizontal]:
        proj = pts @ x
        width = float(np.ptp(proj))
        if best is None or width < best[0]:
            best = (width, x)
    assert best is not None
    width, x = best
    if width >= capabilities.max_aperture:
        raise EgaError(f"object {obj.name!r} is {width * 1e3:.0f} mm wide at its narrowest; "
                       f"the hand opens {capabilities.max_aperture * 1e3:.0f} mm")
    z = np.array([0.0, 0.0, -1.0])
    y = np.cross(z, x)
    centre = np.zeros(3)
    for a in (x, y):
        p = pts @ a
        centre += 0.5 * (p.min() + p.max()) * a
    top = float(pts[:, 2].max())
    gd = capabilities.grasp_depth
    lo = surface_height + gd + FLOOR_CLEARANCE
    centre[2] = min(max(top - gd, lo), top - 0.005)
    tcp = np.eye(4)
    tcp[:3, :3] = np.column_stack([x, y, z])
    tcp[:3, 3] = centre
    aperture = min(width + CLEARANCE, capabilities.max_aperture)
    return KnownGrasp(tcp, aperture, width)


def rim_grasp(obj: PlacedObject, capabilities: GraspCapabilities, angle: float | None = None,
              wall: float = 0.004, surface_height: float = 0.0, *,
              axis_xy: tuple[float, float] | None = None,
              radius: float | None = None) -> KnownGrasp:
    """Top-down pinch (EGA 3) of an upright hollow round object's wall at azimuth ``angle``
    [rad] around its axis (None: opposite the hull point farthest out beyond the rim, a
    mug's handle; 0 when nothing stands out by more than :data:`RIM_BAND`): X_TCP radial,
    the TCP ``wall``/2 inside the outer radius [m], the pads' middle ``grasp_depth`` below
    the rim (fingertips at least :data:`FLOOR_CLEARANCE` above the surface), opening
    ``pinch_aperture``.

    The axis and the outer radius are those of the rim: the middle of the hull points within
    :data:`RIM_BAND` of the top, and their largest distance from it (a mug's handle, below
    the rim, does not widen it; a mesh's frame is centred on its bounding box, not on the
    body's axis), unless ``axis_xy`` (the axis's x, y in the object frame [m]) and ``radius``
    (the outer radius [m]) are given."""
    T = obj.pose()
    pts = obj.definition.hull_points @ T[:3, :3].T + T[:3, 3]
    axis = T[:3, 2]
    if axis[2] < 0.9:
        raise EgaError(f"object {obj.name!r} is not upright; a rim grasp needs it upright")
    top = float(pts[:, 2].max())
    ring = pts[pts[:, 2] >= top - RIM_BAND]
    if axis_xy is None:
        centre = np.append(0.5 * (ring[:, :2].min(axis=0) + ring[:, :2].max(axis=0)), T[2, 3])
    else:
        centre = T[:3, :3] @ np.array([axis_xy[0], axis_xy[1], 0.0]) + T[:3, 3]
    if radius is None:
        radius = float(np.max(np.linalg.norm(ring[:, :2] - centre[:2], axis=1)))
    if angle is None:
        out = pts[:, :2] - centre[:2]
        far = int(np.argmax(np.linalg.norm(out, axis=1)))
        angle = float(np.arctan2(-out[far, 1], -out[far, 0])) \
            if np.linalg.norm(out[far]) > radius + RIM_BAND else 0.0
    x = np.array([np.cos(angle), np.sin(angle), 0.0])
    z = np.array([0.0, 0.0, -1.0])
    tcp = np.eye(4)
    tcp[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    tcp[:3, 3] = centre + (radius - 0.5 * wall) * x
    gd = capabilities.grasp_depth
    tcp[2, 3] = min(max(top - gd, surface_height + gd + FLOOR_CLEARANCE), top - 0.003)
    return KnownGrasp(tcp, capabilities.pinch_aperture, wall)


TABLE_MARGIN = 0.15
"""A reference table reaches this far beyond the workspace on every side [m]."""


def workspace_scene(workspace: NDArray[np.float64], objects: tuple = (), name: str = "reference",
                    seed: int = 0) -> Scene:
    """A scene fitting an embodiment's (2, 3) ``workspace`` [m]: objects on the floor, or on a
    table whose top is the workspace's lowest z when that is above 2 cm (an embodiment's own
    ``SimulationInterface.table`` replaces it in :func:`robot_world`); its region is the
    workspace's x, y ranges. ``objects``: tuples (ObjectDef, x, y, yaw [rad])."""
    lo, hi = np.asarray(workspace, float)
    table = None
    if lo[2] > 0.02:
        c, size = 0.5 * (lo + hi), hi - lo + 2 * TABLE_MARGIN
        table = TableConfig(center=(float(c[0]), float(c[1])),
                            size=(float(size[0]), float(size[1])), height=float(lo[2]))
    placements = tuple(Placement(obj, (float(x), float(y), 0.0), (0.0, 0.0, float(yaw)),
                                 f"object[{i}]") for i, (obj, x, y, yaw) in enumerate(objects))
    return Scene(name, seed, placements, table=table, workspace=region_of_box(workspace))


def rot_z(angle: float) -> NDArray[np.float64]:
    """(3, 3) rotation by ``angle`` [rad] about z."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


EIGHT_TURNS = tuple(k * math.pi / 4 for k in range(8))


def reachable(embodiment: SimulatedEmbodiment, T: NDArray[np.float64],
              turns: tuple[float, ...] = EIGHT_TURNS) -> NDArray[np.float64]:
    """``T`` (4×4 T_world_tcp) turned about Z_TCP by the first angle of ``turns`` [rad] whose
    grasp and approach poses have IK solutions reached from home along a self-collision-free
    straight line in joint space (a humanoid's hand cannot take every yaw); ``T`` if none."""
    kin, d = embodiment.kinematics, embodiment.capabilities.approach_distance
    home = np.asarray(embodiment.home, float)
    for a in turns:
        R = T.copy()
        R[:3, :3] = T[:3, :3] @ rot_z(a)
        A = R.copy()
        A[:3, 3] -= d * R[:3, 2]
        ik = kin.ik(A, seed=home)
        if not (ik.success and kin.ik(R, seed=ik.q).success):
            continue
        line = [home + s * (ik.q - home) for s in np.linspace(0.0, 1.0, 21)]
        if not any(kin.self_collision(q) for q in line):
            return R
    return T


def grasp_turns(obj: PlacedObject) -> tuple[float, ...]:
    """Turns about Z_TCP that keep a top-down grasp of ``obj`` the same: 0 and π, and ±π/2
    too when its footprint is square [rad]."""
    size = np.ptp(obj.bounds()[:, :2], axis=0)
    if abs(size[0] - size[1]) < 1e-3:
        return (0.0, math.pi, math.pi / 2, -math.pi / 2)
    return (0.0, math.pi)


def handle_grasp(obj: PlacedObject, capabilities: GraspCapabilities,
                 grip: tuple[float, float, float], thickness: float,
                 axis_xy: tuple[float, float] = (0.0, 0.0),
                 surface_height: float = 0.0) -> KnownGrasp:
    """Top-down encompassing grasp (EGA 1) of an upright mug's handle: the pads' middle at
    ``grip`` (a point on the handle's outer, vertical part, object frame [m]), X_TCP
    horizontal and across the handle (perpendicular to the line from the body's axis at
    ``axis_xy`` (object frame [m]) to ``grip``), opening ``thickness`` (the handle's, across
    the fingers [m]) + :data:`CLEARANCE`; fingertips at least :data:`FLOOR_CLEARANCE` above
    the surface."""
    T = obj.pose()
    if T[2, 2] < 0.9:
        raise EgaError(f"object {obj.name!r} is not upright; a handle grasp needs it upright")
    if thickness + CLEARANCE > capabilities.max_aperture:
        raise EgaError(f"the handle of {obj.name!r} is {thickness * 1e3:.0f} mm thick; the hand "
                       f"opens {capabilities.max_aperture * 1e3:.0f} mm")
    p = T[:3, :3] @ np.asarray(grip, float) + T[:3, 3]
    out = T[:3, :3] @ np.array([grip[0] - axis_xy[0], grip[1] - axis_xy[1], 0.0])
    out[2] = 0.0
    if np.linalg.norm(out) < 1e-6:
        raise EgaError("the handle's grip is on the body's axis")
    z = np.array([0.0, 0.0, -1.0])
    y = out / np.linalg.norm(out)  # Y_TCP along the handle's reach, X_TCP across it
    x = np.cross(y, z)
    tcp = np.eye(4)
    tcp[:3, :3] = np.column_stack([x, y, z])
    tcp[:3, 3] = p
    tcp[2, 3] = max(p[2], surface_height + capabilities.grasp_depth + FLOOR_CLEARANCE)
    return KnownGrasp(tcp, thickness + CLEARANCE, thickness)
