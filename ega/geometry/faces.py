"""Faces inferred from closed co-planar contours: where dense depth has nothing to say.

Stereo matching measures little on an untextured face (a flat-coloured box top), so the
planning world would see the box as four edges around empty space. The method's own edges say
more: a closed loop of contours that lie in one plane bounds a face. For every similar contour
pair (co-planar and co-colour, :mod:`ega.geometry.contours`), :func:`face_points` gathers the
contours that lie in the pair's plane within its extent, and when they go all the way round (their
primitives occupy at least ``closed_sectors`` of ``sectors`` equal angular sectors about their
centre) it samples the inside of their convex hull. Two objects' edges facing each other across
a gap do not close; a box's top does, and so does a cup's rim: a lid and an opening look alike
from their edges alone. The occupancy map therefore marks a face voxel only where the camera did
not see through it (:func:`ega.robot.occupancy.build_occupancy`), so measured depth always wins.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ega.geometry.contours import ContourRelations
from ega.primitives import PrimitiveSet

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class FaceParams:
    """Settings of :func:`face_points`."""

    plane_tolerance: float = 0.004
    """A contour is in the plane when all its primitives are this close to it [m]."""
    max_size: float = 0.2
    """Faces wider than this are not inferred [m] (a loop that wide is the scene, not a face)."""
    join: float = 0.01
    """Contours within the pair's extent grown by this belong to its loop [m] (the edges of a
    face meet at its corners)."""
    sectors: int = 12
    """Angular sectors about the loop's centre."""
    closed_sectors: int = 11
    """A loop is closed when its primitives occupy at least this many sectors."""
    spacing: float = 0.0025
    """Spacing of the sampled face points [m] (half a 5 mm voxel)."""
    inset: float = 0.003
    """The face is sampled this far inside its edges [m] (the edges are in the map already)."""


def face_points(prims: PrimitiveSet, relations: ContourRelations,
                params: FaceParams | None = None) -> FloatArray:
    """(M, 3) points on the faces bounded by closed co-planar contour loops [m] (see module)."""
    p = params or FaceParams()
    n_c = prims.contour_count
    if n_c == 0 or not relations.similar.any():
        return np.zeros((0, 3))
    lengths = np.array([len(c) for c in prims.contours], dtype=np.int64)
    nonempty = lengths > 0
    members = np.concatenate([c for c in prims.contours if len(c)]).astype(np.int64)
    label = np.repeat(np.arange(n_c)[nonempty], lengths[nonempty])
    starts = (np.cumsum(lengths[nonempty]) - lengths[nonempty])
    X = prims.position[members]
    seen: set[tuple[int, ...]] = set()
    out: list[FloatArray] = []
    for a, b in relations.pairs[relations.similar]:
        pair = np.r_[prims.contours[a], prims.contours[b]].astype(np.int64)
        if len(pair) < 3:
            continue
        origin, normal = _plane(prims.position[pair])
        if normal is None:
            continue
        # the contours in this plane and within the pair's extent (grown by ``join``)
        box = prims.position[pair]
        lo, hi = box.min(axis=0) - p.join, box.max(axis=0) + p.join
        off = np.where(np.all((X >= lo) & (X <= hi), axis=1), np.abs((X - origin) @ normal),
                       np.inf)
        worst = np.full(n_c, np.inf)
        worst[nonempty] = np.maximum.reduceat(off, starts)
        loop = tuple(int(c) for c in np.flatnonzero(worst <= p.plane_tolerance))
        if a not in loop or b not in loop or loop in seen:  # the pair itself is not flat
            continue
        seen.add(loop)
        pts = X[np.isin(label, loop)]
        face = _inside(pts, origin, normal, p)
        if len(face):
            out.append(face)
    return np.vstack(out) if out else np.zeros((0, 3))


def _plane(points: FloatArray) -> tuple[FloatArray, FloatArray | None]:
    """(centroid, unit normal) of the best-fit plane; normal None for collinear points."""
    c = points.mean(axis=0)
    _, s, vt = np.linalg.svd(points - c, full_matrices=False)
    if len(s) < 3 or s[1] < 1e-6 * max(s[0], 1e-12) or s[1] < 1e-4:
        return c, None
    return c, vt[2]


def _inside(points: FloatArray, origin: FloatArray, normal: FloatArray, p: FaceParams
            ) -> FloatArray:
    """Samples inside the convex hull of ``points`` in the plane, when they close a loop."""
    u = np.cross(normal, [1.0, 0.0, 0.0])
    if np.linalg.norm(u) < 0.1:
        u = np.cross(normal, [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    uv = np.stack([(points - origin) @ u, (points - origin) @ v], axis=1)
    middle = 0.5 * (uv.min(axis=0) + uv.max(axis=0))
    if np.any(uv.max(axis=0) - uv.min(axis=0) > p.max_size):
        return np.zeros((0, 3))
    angle = np.arctan2(uv[:, 1] - middle[1], uv[:, 0] - middle[0])
    sector = np.floor((angle + np.pi) / (2 * np.pi) * p.sectors).astype(np.int64) % p.sectors
    if len(np.unique(sector)) < p.closed_sectors:
        return np.zeros((0, 3))
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(uv)
    except QhullError:
        return np.zeros((0, 3))
    lo, hi = uv.min(axis=0), uv.max(axis=0)
    gu = np.arange(lo[0], hi[0] + 1e-9, p.spacing)
    gv = np.arange(lo[1], hi[1] + 1e-9, p.spacing)
    grid = np.stack(np.meshgrid(gu, gv, indexing="ij"), axis=-1).reshape(-1, 2)
    # equations: n·x + d ≤ 0 inside (unit normals); inset keeps the edges themselves out
    inside = np.all(grid @ hull.equations[:, :2].T + hull.equations[:, 2] <= -p.inset, axis=1)
    g = grid[inside]
    return origin + g[:, :1] * u + g[:, 1:] * v
