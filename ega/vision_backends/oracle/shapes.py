"""Edges of MuJoCo's primitive geoms, in the world frame: sharp edges and view-dependent
silhouettes (the outline where the surface turns away from the camera centre C).

Every function takes the geom pose (centre ``p`` (3,) [m], rotation ``R`` (3, 3)), its MuJoCo
``size`` [m], the camera centre ``C`` (3,) [m], the sample spacing [m] and a
:class:`~ega.vision_backends.oracle.curves.CurveCollector` it adds its curves to.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ega.vision_backends.oracle.curves import (
    CurveCollector,
    sample_parametric,
    sample_segments,
    segment_parameters,
)

FloatArray = NDArray[np.float64]


def box_edges(geom: int, p: FloatArray, R: FloatArray, size: FloatArray, C: FloatArray,
              spacing: float, out: CurveCollector) -> None:
    """The 12 edges of a box with half-extents ``size[:3]``, four per axis in one batch."""
    h = np.asarray(size[:3], dtype=float)
    signs = np.array([[-1.0, -1.0], [-1.0, 1.0], [1.0, -1.0], [1.0, 1.0]])
    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3
        s = segment_parameters(2 * h[i], spacing) - h[i]  # (M,) along axis i
        sj, sk = signs[:, :1], signs[:, 1:]  # (4, 1)
        offset = sj * h[j] * R[:, j] + sk * h[k] * R[:, k]  # (4, 3)
        points = p + offset[:, None, :] + s[None, :, None] * R[:, i]  # (4, M, 3)
        normals = ((sj * R[:, j])[:, None, :], (sk * R[:, k])[:, None, :])
        probes = ((-sk * R[:, k])[:, None, :], (-sj * R[:, j])[:, None, :])
        out.add_batch(geom, points, np.broadcast_to(R[:, i], points.shape), False, normals,
                      probes)


def _circle(centre: FloatArray, e1: FloatArray, e2: FloatArray, radius: float):
    def f(t: FloatArray) -> FloatArray:
        return centre + radius * (np.cos(t)[:, None] * e1 + np.sin(t)[:, None] * e2)

    def df(t: FloatArray) -> FloatArray:
        return radius * (-np.sin(t)[:, None] * e1 + np.cos(t)[:, None] * e2)

    return f, df


def _generators(p: FloatArray, axis: FloatArray, radius: float, half: float, C: FloatArray
                ) -> list[tuple[FloatArray, FloatArray]]:
    """End points of the two side lines of a cylinder tangent to the rays from C."""
    w = C - p
    w = w - (w @ axis) * axis
    d = float(np.linalg.norm(w))
    if d <= radius * (1 + 1e-9):
        return []  # C inside the infinite cylinder: no silhouette lines
    w /= d
    cos_phi = radius / d
    sin_phi = np.sqrt(max(0.0, 1.0 - cos_phi**2))
    side = np.cross(axis, w)
    lines = []
    for sign in (-1.0, 1.0):
        u = cos_phi * w + sign * sin_phi * side
        lines.append((p + radius * u - half * axis, p + radius * u + half * axis))
    return lines


def cylinder_edges(geom: int, p: FloatArray, R: FloatArray, size: FloatArray, C: FloatArray,
                   spacing: float, out: CurveCollector) -> None:
    """The two rim circles (sharp, 90°) and the two silhouette lines of a cylinder
    (``size`` = radius, half-height; axis = local z)."""
    r, h = float(size[0]), float(size[1])
    e1, e2, axis = R[:, 0], R[:, 1], R[:, 2]
    for z in (-h, h):
        f, df = _circle(p + z * axis, e1, e2, r)
        points, tangents = sample_parametric(f, df, 0.0, 2 * np.pi, True, spacing)
        radial = (points - (p + z * axis)) / r
        cap = np.sign(z) * axis
        out.add(geom, points, tangents, closed=True, normals=(cap, radial),
                probes=(-radial, -cap))
    for a, b in _generators(p, axis, r, h, C):
        for points, t, _ in sample_segments(a[None], b[None], spacing):
            out.add(geom, points, np.broadcast_to(t, points.shape), closed=False)


def _sphere_outline(centre: FloatArray, radius: float, C: FloatArray):
    """Centre, radius and unit normal ŵ (towards C) of a sphere's silhouette circle, or None."""
    w = C - centre
    d = float(np.linalg.norm(w))
    if d <= radius * (1 + 1e-9):
        return None
    w /= d
    return centre + (radius**2 / d) * w, radius * np.sqrt(1.0 - (radius / d) ** 2), w


def _basis(w: FloatArray, hint: FloatArray | None = None) -> tuple[FloatArray, FloatArray]:
    """Orthonormal e1, e2 perpendicular to unit w (e1 along ``hint``'s part ⟂ w if given)."""
    if hint is not None:
        e1 = hint - (hint @ w) * w
        if np.linalg.norm(e1) > 1e-9:
            e1 = e1 / np.linalg.norm(e1)
            return e1, np.cross(w, e1)
    a = np.array([1.0, 0.0, 0.0]) if abs(w[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(w, a)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(w, e1)


def ellipsoid_edges(geom: int, p: FloatArray, R: FloatArray, radii: FloatArray, C: FloatArray,
                    spacing: float, out: CurveCollector) -> None:
    """Silhouette of an ellipsoid with semi-axes ``radii`` (3,) (a sphere: all equal).

    In coordinates scaled to the unit sphere the silhouette is a circle; it maps back linearly.
    """
    radii = np.asarray(radii, dtype=float)
    c_local = (R.T @ (C - p)) / radii
    outline = _sphere_outline(np.zeros(3), 1.0, c_local)
    if outline is None:
        return
    centre, rho, w = outline
    e1, e2 = _basis(w)
    f0, df0 = _circle(centre, e1, e2, rho)
    M = R * radii  # R @ diag(radii)

    def f(t: FloatArray) -> FloatArray:
        return p + f0(t) @ M.T

    def df(t: FloatArray) -> FloatArray:
        return df0(t) @ M.T

    points, tangents = sample_parametric(f, df, 0.0, 2 * np.pi, True, spacing)
    out.add(geom, points, tangents, closed=True)


def capsule_edges(geom: int, p: FloatArray, R: FloatArray, size: FloatArray, C: FloatArray,
                  spacing: float, out: CurveCollector) -> None:
    """Silhouette of a capsule (``size`` = radius, half-length of the cylinder; axis = local z):
    the two side lines and, on each cap, the half of the cap sphere's outline beyond the cap."""
    r, h = float(size[0]), float(size[1])
    axis = R[:, 2]
    for a, b in _generators(p, axis, r, h, C):
        for points, t, _ in sample_segments(a[None], b[None], spacing):
            out.add(geom, points, np.broadcast_to(t, points.shape), closed=False)
    for sign in (-1.0, 1.0):
        cap = p + sign * h * axis
        outline = _sphere_outline(cap, r, C)
        if outline is None:
            continue
        centre, rho, w = outline
        a_out = sign * axis
        e1, e2 = _basis(w, a_out)
        g = float(e1 @ a_out)
        lead = float((centre - cap) @ a_out)
        if g < 1e-9:  # looking along the axis: the whole outline or none of it
            if lead >= 0:
                f, df = _circle(centre, e1, e2, rho)
                points, tangents = sample_parametric(f, df, 0.0, 2 * np.pi, True, spacing)
                out.add(geom, points, tangents, closed=True)
            continue
        kappa = -lead / (rho * g)  # keep cos θ ≥ κ
        if kappa >= 1.0:
            continue
        f, df = _circle(centre, e1, e2, rho)
        if kappa <= -1.0:
            points, tangents = sample_parametric(f, df, 0.0, 2 * np.pi, True, spacing)
            out.add(geom, points, tangents, closed=True)
            continue
        half_arc = float(np.arccos(kappa))
        points, tangents = sample_parametric(f, df, -half_arc, half_arc, False, spacing)
        out.add(geom, points, tangents, closed=False)
