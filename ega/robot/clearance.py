"""Room for the virtual fingers: each EGA checked against the occupancy map.

An addition to the paper's method, in the core's own terms of two virtual fingers, before any
robot is asked: a grasp has room when the paths of its two virtual fingertips — from the grasp
plane down to ``grasp_depth`` along Z_TCP, at ±aperture/2 along X_TCP — cross no occupied voxel
(seen surface, edge, or the band hidden behind a surface), and, for EGA 2, when the inside between
its parents is empty at the grasp plane (the closed fingers go down there and open). So:

- EGA 1 is kept when both fingers pass beside the object, not into a neighbour;
- EGA 2 only where the inside of the contour is empty (a cup's opening, not a box's lid);
- EGA 3 and 4 only where the finger that goes inside or below has room (a rim, a thin wall):
  that finger's path must be *seen* free (the camera looked through it), not merely unknown.

EGA 1 also needs its jaws clear of the measured surface points themselves, not their voxels
(:func:`jaws_clear`; the points the map was built from, every few pixels): where the object
reaches beyond its edges within a jaw's width (a cup or mug wider than the hand, grasped
across a chord of its rim), the fingers come down on it, though the voxels there lie within
the contact exemption below.

Cells within ``contact_radius`` of the grasp's own contours (the edges it grasps) do not count
for the fingertips' paths — for a closing grasp only the part of those contours between the
fingers, where a fingertip touches its edge: beyond a fingertip the contour is an obstacle
like any other (a round rim's arc beyond a chord, where a jaw would come down on it); across
the opening of an EGA 2, only the outer ``contact_radius`` of each side does not count and the
middle always does, so a narrow pair on a solid top (a bar's two silhouettes 2 cm apart) is
not let through (docs/planning-world.md).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ega.geometry.oppositions import OPEN, Oppositions
from ega.primitives import PrimitiveSet
from ega.robot.occupancy import FREE, OCCUPIED, OccupancyMap

FloatArray = NDArray[np.float64]


def finger_samples(grasps: Oppositions, grasp_depth: float, step: float
                   ) -> tuple[FloatArray, NDArray[np.int64]]:
    """(N, S, 3) world points along both virtual fingertips' paths and, for EGA 2, across
    the opening (S the same for every grasp, padded with NaN), and (S,) which each sample
    belongs to: −1 the finger at −X, +1 the finger at +X, 0 the opening."""
    n = len(grasps)
    depth_steps = np.arange(0.0, grasp_depth + 1e-9, step) if grasp_depth > 0 else np.zeros(1)
    across = np.linspace(-0.5, 0.5, max(3, int(np.ceil(0.1 / step)) + 1))
    R = grasps.tcp[:, :3, :3]
    P = grasps.tcp[:, :3, 3]
    X, Z = R[:, :, 0], R[:, :, 2]
    half = 0.5 * grasps.aperture + 0.5 * step  # just inside the finger, not on its face
    # fingertip columns: ±half along X, 0 … grasp_depth along Z
    sides = np.array([-1.0, 1.0])
    cols = (P[:, None, None, :] + sides[None, :, None, None] * half[:, None, None, None]
            * X[:, None, None, :] + depth_steps[None, None, :, None] * Z[:, None, None, :])
    cols = cols.reshape(n, -1, 3)
    # EGA 2: the closed fingers open across the inside, at the plane and below
    opening = (P[:, None, None, :] + across[None, :, None, None]
               * grasps.parent_distance[:, None, None, None] * X[:, None, None, :]
               + depth_steps[None, None, :, None] * Z[:, None, None, :]).reshape(n, -1, 3)
    opens = (grasps.sense == OPEN)[:, None, None]
    opening = np.where(opens, opening, np.nan)
    owner = np.concatenate([np.repeat([-1, 1], len(depth_steps)),
                            np.zeros(opening.shape[1], dtype=np.int64)])
    return np.concatenate([cols, opening], axis=1), owner


def has_room(grasps: Oppositions, occupancy: OccupancyMap, primitives: PrimitiveSet,
             grasp_depth: float, contact_radius: float = 0.01) -> NDArray[np.bool_]:
    """(N,) the grasp's virtual fingers have room (see the module docstring)."""
    n = len(grasps)
    if n == 0:
        return np.zeros(0, dtype=bool)
    pts, owner = finger_samples(grasps, grasp_depth, 0.5 * occupancy.resolution)
    s = pts.shape[1]
    flat = pts.reshape(-1, 3)
    finite = np.all(np.isfinite(flat), axis=1)
    state = np.full(len(flat), FREE, dtype=np.uint8)
    state[finite] = occupancy.state_at(flat[finite])
    blocked = np.isin(state, OCCUPIED)
    # the finger that goes inside (EGA 3: +X) or below (EGA 4: −X) needs space seen free
    strict_finger = np.zeros(n, dtype=np.int64)
    strict_finger[grasps.ega == 3], strict_finger[grasps.ega == 4] = 1, -1
    strict = ((owner[None, :] == strict_finger[:, None]) & (strict_finger[:, None] != 0))
    blocked |= strict.reshape(-1) & finite & (state != FREE)
    hit = np.flatnonzero(blocked)
    if len(hit) and len(primitives) and contact_radius > 0:
        # the fingertips touch the contours: cells within contact_radius of them do not count;
        # the opening of an EGA 2 lies between them: there only the outer contact_radius of
        # each side does not count, and never the middle (where the closed fingers go down)
        finger = owner[hit % s] != 0
        near = np.zeros(len(hit), dtype=bool)
        if finger.any():
            near[finger] = _near_own_contours(flat[hit[finger]], hit[finger] // s, grasps,
                                              primitives,
                                              contact_radius + 0.5 * occupancy.resolution)
        g = hit[~finger] // s
        x = np.einsum("ij,ij->i", flat[hit[~finger]] - grasps.tcp[g, :3, 3],
                      grasps.tcp[g, :3, 0])
        near[~finger] = np.abs(x) > np.maximum(0.5 * grasps.parent_distance[g] - contact_radius,
                                               0.5 * occupancy.resolution)
        hit = hit[~near]
    out = np.ones(n, dtype=bool)
    out[hit // s] = False
    encompass = np.flatnonzero(out & (grasps.ega == 1) & (grasps.sense != OPEN))
    if len(encompass) and len(occupancy.surface_points):
        out[encompass] = jaws_clear(grasps.take(encompass), occupancy.surface_points,
                                    grasp_depth)
    return out


JAW_WIDTH = 0.02
"""Width of a virtual finger across its closing direction (along Y_TCP) for
:func:`jaws_clear` [m]: the jaws of the built-in parallel gripper are 22–30 mm wide, the
ARMAR-III fingers about 15 mm."""
JAW_BAND = 0.008
"""How far outward along X_TCP from each fingertip :func:`jaws_clear` looks [m]."""
TIP_MARGIN = 0.005
"""... and this far beyond the fingertips along Z_TCP, onto which a descending jaw comes [m]."""
EDGE_TOLERANCE = 0.003
"""Surface points up to this far outward of a grasp's edges are the edges' own surface
(measurement noise of a silhouette) [m]."""


def jaws_clear(grasps: Oppositions, points: FloatArray, grasp_depth: float,
               width: float = JAW_WIDTH) -> NDArray[np.bool_]:
    """(N,) no measured surface point (``points`` (P, 3) [m]) lies where a closing grasp's
    jaws go: along X_TCP from max(aperture/2, d_p/2 + :data:`EDGE_TOLERANCE`) out to
    aperture/2 + :data:`JAW_BAND` on either side, within ``width``/2 along Y_TCP, from the
    TCP to ``grasp_depth`` + :data:`TIP_MARGIN` along Z_TCP."""
    from scipy.spatial import cKDTree

    n = len(grasps)
    out = np.ones(n, dtype=bool)
    if n == 0 or len(points) == 0:
        return out
    tree = cKDTree(points)
    half_ap = 0.5 * grasps.aperture
    inner = np.maximum(half_ap, 0.5 * grasps.parent_distance + EDGE_TOLERANCE)
    outer = half_ap + JAW_BAND
    R, P = grasps.tcp[:, :3, :3], grasps.tcp[:, :3, 3]
    mid_x = 0.5 * (inner + outer)
    depth = grasp_depth + TIP_MARGIN
    reach = np.sqrt((0.5 * (outer - inner)) ** 2 + (0.5 * width) ** 2
                    + (0.5 * depth) ** 2) + 1e-9
    for side in (-1.0, 1.0):
        centres = (P + side * mid_x[:, None] * R[:, :, 0]
                   + 0.5 * depth * R[:, :, 2])
        for k, near in enumerate(tree.query_ball_point(centres, reach)):
            if not out[k] or not near:
                continue
            local = (points[near] - P[k]) @ R[k]  # (m, 3) in the TCP frame
            x = side * local[:, 0]
            inside = ((x >= inner[k]) & (x <= outer[k]) & (np.abs(local[:, 1]) <= 0.5 * width)
                      & (local[:, 2] >= 0.0) & (local[:, 2] <= depth))
            out[k] = not bool(inside.any())
    return out


def _near_own_contours(points: FloatArray, grasp: NDArray[np.int64], grasps: Oppositions,
                       primitives: PrimitiveSet, radius: float, k: int = 8) -> NDArray[np.bool_]:
    """(M,) each point lies within ``radius`` [m] of a primitive of its grasp's two contours."""
    from scipy.spatial import cKDTree

    contour_of = np.full(len(primitives) + 1, -1, dtype=np.int64)
    for c, members in enumerate(primitives.contours):
        contour_of[members] = c
    k = min(k, len(primitives))
    _, idx = cKDTree(primitives.position).query(points, k=k, distance_upper_bound=radius)
    idx = np.asarray(idx).reshape(len(points), k)
    near_contour = contour_of[np.minimum(idx, len(primitives))]  # missing → -1
    padded = np.vstack([primitives.position, np.full((1, 3), np.nan)])
    between = between_fingers(padded[idx], grasps.tcp[grasp][:, None],
                              grasps.aperture[grasp][:, None], grasps.sense[grasp][:, None])
    own = grasps.contours[grasp]  # (M, 2)
    return np.any((near_contour[:, :, None] == own[:, None, :]) & (near_contour[:, :, None] >= 0)
                  & between[:, :, None], axis=(1, 2))


def between_fingers(points: FloatArray, tcp: FloatArray, aperture: FloatArray | float,
                    sense: NDArray[np.int8] | int) -> NDArray[np.bool_]:
    """(...) each point (..., 3) [m] lies between the fingers of its grasp (TCP (..., 4, 4),
    aperture (...) [m]): strictly inside ±aperture/2 along X_TCP for a closing grasp; always
    for an opening one (EGA 2, whose fingers start between its edges). False for NaN."""
    x = np.einsum("...i,...i->...", points - tcp[..., :3, 3], tcp[..., :3, 0])
    with np.errstate(invalid="ignore"):
        inside = np.abs(x) < 0.5 * np.asarray(aperture)
    return np.where(np.asarray(sense) == OPEN, np.isfinite(x), inside)


def contour_points(grasps: Oppositions, k: int, primitives: PrimitiveSet) -> FloatArray:
    """(M, 3) positions of the primitives of grasp ``k``'s two contours [m]."""
    cs = {int(c) for c in grasps.contours[k] if 0 <= c < len(primitives.contours)}
    if not cs:
        return np.zeros((0, 3))
    return primitives.position[np.concatenate([primitives.contours[c] for c in sorted(cs)])]


def own_contour_points(grasps: Oppositions, k: int, primitives: PrimitiveSet) -> FloatArray:
    """(M, 3) positions of the primitives of grasp ``k``'s two contours that lie between its
    fingers (:func:`between_fingers`) [m]: the contacts the tool check exempts."""
    pts = contour_points(grasps, k, primitives)
    if not len(pts):
        return pts
    return pts[between_fingers(pts, grasps.tcp[k], float(grasps.aperture[k]),
                               int(grasps.sense[k]))]
