"""Small builders of meshcat geometry: colours, solids, line segments, polylines.

Colours are RGB(A) in [0, 1] (the project's convention); meshcat wants a 0xRRGGBB integer.
Lengths are [m]; line-segment vertices are world points unless a transform is set on the path.
"""

from __future__ import annotations

import meshcat.geometry as mg
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ega.viz.recording import SceneRecording

ROT_Y_TO_Z = np.array([[1.0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])
"""Maps three.js's y-axis cylinders onto z-axis ones (MuJoCo, URDF): a +90° turn about x."""


def hex_color(rgb: ArrayLike) -> int:
    """0xRRGGBB of an RGB colour in [0, 1]."""
    c = np.clip(np.asarray(rgb, dtype=float)[:3], 0.0, 1.0)
    r, g, b = (int(round(v * 255)) for v in c)
    return (r << 16) | (g << 8) | b


def solid_material(rgba: ArrayLike) -> mg.MeshLambertMaterial:
    """A matte material of colour ``rgba`` (alpha < 1 is drawn transparent)."""
    c = np.asarray(rgba, dtype=float).reshape(-1)
    opacity = float(c[3]) if len(c) > 3 else 1.0
    return mg.MeshLambertMaterial(color=hex_color(c), opacity=opacity)


def line_material(linewidth: float = 2.0) -> mg.LineBasicMaterial:
    """A material for lines coloured per vertex (browsers draw every line 1 px wide)."""
    return mg.LineBasicMaterial(vertexColors=True, linewidth=linewidth)


def _colors(colors: ArrayLike, n: int) -> NDArray[np.float32]:
    c = np.asarray(colors, dtype=np.float32)
    if c.ndim == 1:
        c = np.tile(c[:3], (n, 1))
    return np.ascontiguousarray(c[:, :3])


def draw_segments(rec: SceneRecording, path: str, starts: ArrayLike, ends: ArrayLike,
                  colors: ArrayLike) -> int:
    """One ``LineSegments`` object of N segments (start → end, [m]) at ``path``.

    ``colors`` is one RGB for all or (N, 3), one per segment. Returns N.
    """
    a = np.asarray(starts, dtype=np.float32).reshape(-1, 3)
    b = np.asarray(ends, dtype=np.float32).reshape(-1, 3)
    n = len(a)
    c = _colors(colors, n)
    pts = np.empty((2 * n, 3), np.float32)
    pts[0::2], pts[1::2] = a, b
    col = np.repeat(c, 2, axis=0)
    geom = mg.PointsGeometry(pts.T.copy(), col.T.copy())
    rec.set_object(path, mg.LineSegments(geom, line_material()))
    return n


def draw_points(rec: SceneRecording, path: str, points: ArrayLike, colors: ArrayLike,
                size: float = 0.003) -> int:
    """One ``Points`` object of N points [m] at ``path``, ``size`` [m] each; ``colors`` one RGB
    for all or (N, 3). Returns N."""
    p = np.asarray(points, dtype=np.float32).reshape(-1, 3)
    if len(p) == 0:
        p = np.zeros((1, 3), np.float32)
    c = _colors(colors, len(p)).astype(np.float32)
    geom = mg.PointsGeometry(p.T.copy(), c.T.copy())
    rec.set_object(path, mg.Points(geom, mg.PointsMaterial(size=size)))  # vertex colours
    return len(np.asarray(points).reshape(-1, 3))


def draw_polyline(rec: SceneRecording, path: str, points: ArrayLike, color: ArrayLike) -> int:
    """An open polyline through (K, 3) points [m] in one colour. Returns K − 1 segments."""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(p) < 2:
        p = np.vstack([p, p]) if len(p) else np.zeros((2, 3))
    return draw_segments(rec, path, p[:-1], p[1:], color)


def draw_box(rec: SceneRecording, path: str, size: ArrayLike, rgba: ArrayLike,
             T: ArrayLike | None = None) -> None:
    """A box of full edge lengths ``size`` [m] centred at ``T`` (4×4)."""
    rec.set_object(path, mg.Box([float(s) for s in np.asarray(size, float)]), solid_material(rgba))
    rec.set_transform(path, np.eye(4) if T is None else T)


def draw_sphere(rec: SceneRecording, path: str, radius: float, rgba: ArrayLike,
                T: ArrayLike | None = None) -> None:
    """A sphere of ``radius`` [m] centred at ``T`` (4×4)."""
    rec.set_object(path, mg.Sphere(float(radius)), solid_material(rgba))
    rec.set_transform(path, np.eye(4) if T is None else T)


def draw_cylinder(rec: SceneRecording, path: str, radius: float, length: float,
                  rgba: ArrayLike, T: ArrayLike | None = None) -> None:
    """A cylinder along the z axis of ``T`` (radius and full length [m]), centred at ``T``."""
    rec.set_object(path, mg.Cylinder(float(length), float(radius)), solid_material(rgba))
    rec.set_transform(path, (np.eye(4) if T is None else np.asarray(T, float)) @ ROT_Y_TO_Z)


def draw_capsule(rec: SceneRecording, path: str, radius: float, length: float,
                 rgba: ArrayLike, T: ArrayLike | None = None) -> None:
    """A capsule along z of ``T``: cylinder of full ``length`` plus two hemispheres [m]."""
    import trimesh

    mesh = trimesh.creation.capsule(height=float(length), radius=float(radius), count=[12, 12])
    draw_mesh(rec, path, mesh.vertices, mesh.faces, rgba, T)


def draw_mesh(rec: SceneRecording, path: str, vertices: ArrayLike, faces: ArrayLike,
              rgba: ArrayLike, T: ArrayLike | None = None) -> None:
    """A triangle mesh ((V, 3) vertices [m] in the frame ``T``, (F, 3) vertex indices)."""
    geom = mg.TriangularMeshGeometry(np.asarray(vertices, float), np.asarray(faces, np.int64))
    rec.set_object(path, geom, solid_material(rgba))
    rec.set_transform(path, np.eye(4) if T is None else T)


def palette(n: int, saturation: float = 0.75, value: float = 0.95) -> NDArray[np.float64]:
    """(n, 3) distinct RGB colours (golden-ratio hues), for contours."""
    h = (np.arange(n) * 0.618033988749895) % 1.0
    i = np.floor(h * 6).astype(int) % 6
    f = h * 6 - np.floor(h * 6)
    p, q, t = value * (1 - saturation), value * (1 - f * saturation), \
        value * (1 - (1 - f) * saturation)
    v = np.full(n, value)
    table = [(v, t, p), (q, v, p), (p, v, t), (p, q, v), (t, p, v), (v, p, q)]
    out = np.empty((n, 3))
    for k in range(6):
        m = i == k
        out[m] = np.column_stack([np.broadcast_to(x, n)[m] for x in table[k]])
    return out
