"""Which edge samples are seams between the pieces of one body, not edges of its surface.

Objects are often made of several overlapping convex geoms (a cup wall of boxes). An edge of one
piece that lies inside another piece of the same body, or one of whose two faces is covered by
another piece (the side faces where the wall boxes overlap), is not simply an edge of the
body's surface: :func:`find_seams` finds those samples and, for a covered face, the normal of the
surface that covers it, so that the crease of the body's surface can be judged (the outer
corners of neighbouring wall boxes meet at a shallow angle: no edge, except where the surface
turns away from the camera — a silhouette). Only geoms of the same body are compared, so an object
resting on (and, in the soft contact model, slightly sinking into) another keeps its edges.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from ega.vision_backends.oracle.curves import EdgeSamples

FloatArray = NDArray[np.float64]
GT = mujoco.mjtGeom


def inside_geom(points: FloatArray, gtype: int, size: FloatArray, p: FloatArray, R: FloatArray,
                margin: float, hull: FloatArray | None = None
                ) -> tuple[NDArray[np.bool_], FloatArray]:
    """Which world ``points`` (N, 3) lie inside the geom deeper than ``margin`` [m], and the
    outward world normal (N, 3) of the geom's surface nearest to each.

    ``hull``: (F, 4) half-space equations (n, d), n·x + d ≤ 0 inside, of a mesh geom's convex
    hull in its frame. Planes, height fields and unknown types contain nothing.
    """
    x = (points - p) @ R
    n = len(x)
    normal = np.zeros((n, 3))
    rows = np.arange(n)
    if gtype == GT.mjGEOM_BOX:
        depth = size[:3] - np.abs(x)
        k = np.argmin(depth, axis=1)
        normal[rows, k] = np.where(x[rows, k] >= 0, 1.0, -1.0)
        inside = depth[rows, k] > margin
    elif gtype in (GT.mjGEOM_SPHERE, GT.mjGEOM_CAPSULE, GT.mjGEOM_ELLIPSOID):
        if gtype == GT.mjGEOM_CAPSULE:
            z = np.clip(x[:, 2], -size[1], size[1])
            radial = x - np.column_stack([0 * z, 0 * z, z])
            inside = np.linalg.norm(radial, axis=1) < size[0] - margin
        elif gtype == GT.mjGEOM_SPHERE:
            radial = x
            inside = np.linalg.norm(x, axis=1) < size[0] - margin
        else:
            radial = x / size[:3] ** 2
            inside = np.linalg.norm(x / size[:3], axis=1) < 1.0 - margin / float(np.min(size[:3]))
        normal = radial
    elif gtype == GT.mjGEOM_CYLINDER:
        rho = np.hypot(x[:, 0], x[:, 1])
        side_depth, cap_depth = size[0] - rho, size[1] - np.abs(x[:, 2])
        inside = (side_depth > margin) & (cap_depth > margin)
        cap = cap_depth < side_depth
        normal[:, :2] = np.where(cap[:, None], 0.0, x[:, :2])
        normal[:, 2] = np.where(cap, np.sign(x[:, 2]), 0.0)
    elif gtype == GT.mjGEOM_MESH and hull is not None:
        values = x @ hull[:, :3].T + hull[:, 3]
        inside = np.all(values < -margin, axis=1)
        normal = hull[np.argmax(values, axis=1), :3]
    else:
        return np.zeros(n, dtype=bool), normal
    length = np.linalg.norm(normal, axis=1, keepdims=True)
    normal = np.divide(normal, length, out=np.zeros_like(normal), where=length > 0)
    return inside, normal @ R.T


@dataclass(frozen=True, eq=False)
class Seams:
    """How the other pieces of a sample's body affect it.

    Attributes:
        inside: (N,) the sample lies inside another piece (drop it).
        covered_a, covered_b: (N,) face a (b) is covered near the edge by another piece.
        normal_a, normal_b: (N, 3) the face normals of the body's surface there: the sample's own
            face normal, or where that face is covered, the normal of the covering piece's
            nearest surface.
    """

    inside: NDArray[np.bool_]
    covered_a: NDArray[np.bool_]
    covered_b: NDArray[np.bool_]
    normal_a: FloatArray
    normal_b: FloatArray


def find_seams(samples: EdgeSamples, model: mujoco.MjModel, data: mujoco.MjData,
               candidates: NDArray[np.int64], probe_distance: float, margin: float,
               hulls: dict[int, FloatArray]) -> Seams:
    """Test every sample, and a probe ``probe_distance`` [m] into each of its faces, against
    the other pieces (among ``candidates``) of its body; ``margin`` [m] is the depth that counts
    as inside; ``hulls``: convex-hull half-spaces of mesh geoms by geom id."""
    n = len(samples)
    inside = np.zeros(n, dtype=bool)
    covered = [np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)]
    normals = [samples.normal_a.copy(), samples.normal_b.copy()]
    lo, hi = world_boxes(model, data, candidates)
    bodies = model.geom_bodyid[candidates]
    for body in np.unique(bodies):
        members = np.flatnonzero(bodies == body)
        if len(members) < 2:
            continue
        for gi in members:
            g = candidates[gi]
            mine = np.flatnonzero(samples.geom == g)
            if len(mine) == 0:
                continue
            X = samples.position[mine]
            pts = np.concatenate([X, X + probe_distance * samples.probe_a[mine],
                                  X + probe_distance * samples.probe_b[mine]])
            role = np.repeat(np.arange(3), len(mine))
            row = np.tile(mine, 3)
            finite = np.all(np.isfinite(pts), axis=1)
            pts, role, row = pts[finite], role[finite], row[finite]
            p_lo, p_hi = pts.min(axis=0), pts.max(axis=0)
            for hi_ in members:
                h = candidates[hi_]
                if h == g or np.any(p_lo > hi[hi_]) or np.any(p_hi < lo[hi_]):
                    continue
                hit, normal = inside_geom(pts, int(model.geom_type[h]), model.geom_size[h],
                                          data.geom_xpos[h], data.geom_xmat[h].reshape(3, 3),
                                          margin, hulls.get(int(h)))
                if not hit.any():
                    continue
                inside[row[hit & (role == 0)]] = True
                for side in (0, 1):
                    sel = hit & (role == side + 1)
                    covered[side][row[sel]] = True
                    normals[side][row[sel]] = normal[sel]
    return Seams(inside, covered[0], covered[1], normals[0], normals[1])


def world_boxes(model: mujoco.MjModel, data: mujoco.MjData, geoms: NDArray[np.int64]
                ) -> tuple[FloatArray, FloatArray]:
    """World axis-aligned bounding boxes (G, 3) lower and upper corners of ``geoms`` [m]."""
    R = data.geom_xmat[geoms].reshape(-1, 3, 3)
    centre = data.geom_xpos[geoms] + np.einsum("gij,gj->gi", R, model.geom_aabb[geoms, :3])
    half = np.einsum("gij,gj->gi", np.abs(R), model.geom_aabb[geoms, 3:])
    return centre - half, centre + half


def mesh_hull(vertices: FloatArray) -> FloatArray:
    """(F, 4) half-space equations of the convex hull of ``vertices`` (V, 3)."""
    from scipy.spatial import ConvexHull

    return np.asarray(ConvexHull(vertices).equations, dtype=float)
