"""What ega draws: floor, objects, cameras, primitives, contours, hypotheses, attempts.

Every function draws into a :class:`~ega.viz.recording.SceneRecording` under a fixed path:

==============================  ==========================================================
``/ega/floor``                  the floor (a thin box, top at z = 0), and other fixed geoms
                                of the world body under ``/ega/floor/<geom>``
``/ega/objects/<name>``         one node per object at its pose; ``…/<name>/g<k>`` its geoms
                                (``<name>_<index>`` when a name occurs twice)
``/ega/cameras/left|right``     the stereo rig's view frustums (line segments)
``/ega/primitives``             every primitive: a segment along Θ in its middle colour and
                                two shorter ones offset to its left/right side in those colours
``/ega/contours``               the contours as polylines, one colour per contour
``/ega/hypotheses/<k>``         the k-th hypothesis (input order) as a gripper glyph
``/ega/trajectory``             the executed TCP path; ``/ega/outcome`` its label marker
``/ega/attempts/<k>``           the outcome markers of earlier attempts
``/ega/robot/<geom>``           the robot (:mod:`ega.viz.robot`)
==============================  ==========================================================
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ega.geometry.oppositions import Oppositions
from ega.primitives import PrimitiveSet
from ega.viz import shapes
from ega.viz.colors import (
    CAMERA_COLOR,
    EGA_COLORS,
    OUTCOME_COLORS,
    TRAJECTORY_COLOR,
    UNKNOWN_COLOR,
    VERDICT_COLORS,
)
from ega.viz.recording import SceneRecording

ROOT = "/ega"
FLOOR_COLOR = (0.36, 0.37, 0.40)


def _pose(xpos: ArrayLike, xmat: ArrayLike) -> NDArray[np.float64]:
    T = np.eye(4)
    T[:3, :3] = np.asarray(xmat, float).reshape(3, 3)
    T[:3, 3] = xpos
    return T


def draw_floor(rec: SceneRecording, center: ArrayLike = (0.4, 0.0), size: float = 1.6,
               color: ArrayLike = FLOOR_COLOR) -> None:
    """A ``size`` × ``size`` [m] floor tile centred at (x, y), top face at z = 0; hides
    meshcat's grid (it would flicker in the floor)."""
    c = np.asarray(center, float)
    T = np.eye(4)
    T[:3, 3] = (c[0], c[1], -0.005)
    shapes.draw_box(rec, f"{ROOT}/floor", (size, size, 0.01), color, T)
    rec.set_property("/Grid", "visible", False)


def draw_mujoco_geom(rec: SceneRecording, path: str, model: Any, g: int,
                     T: ArrayLike) -> bool:
    """MuJoCo geom ``g`` (sphere, capsule, ellipsoid, cylinder, box or mesh) at ``T`` (its
    pose in the frame of ``path``'s parent) in its rgba. False for planes and height fields."""
    import mujoco

    kind, size, rgba = int(model.geom_type[g]), model.geom_size[g], model.geom_rgba[g]
    G = mujoco.mjtGeom
    if kind == G.mjGEOM_BOX:
        shapes.draw_box(rec, path, 2 * size, rgba, T)
    elif kind == G.mjGEOM_SPHERE:
        shapes.draw_sphere(rec, path, size[0], rgba, T)
    elif kind == G.mjGEOM_ELLIPSOID:
        S = np.asarray(T, float) @ np.diag([*(size / size[0]), 1.0])
        shapes.draw_sphere(rec, path, size[0], rgba, S)
    elif kind == G.mjGEOM_CYLINDER:
        shapes.draw_cylinder(rec, path, size[0], 2 * size[1], rgba, T)
    elif kind == G.mjGEOM_CAPSULE:
        shapes.draw_capsule(rec, path, size[0], 2 * size[1], rgba, T)
    elif kind == G.mjGEOM_MESH:
        m = model.geom_dataid[g]
        v0, nv = model.mesh_vertadr[m], model.mesh_vertnum[m]
        f0, nf = model.mesh_faceadr[m], model.mesh_facenum[m]
        shapes.draw_mesh(rec, path, model.mesh_vert[v0:v0 + nv], model.mesh_face[f0:f0 + nf],
                         rgba, T)
    else:
        return False
    return True


def object_paths(world: Any) -> list[str]:
    """``/ega/objects/<name>`` of every object of ``world``, in its order."""
    names = [o.name for o in world.objects]
    return [f"{ROOT}/objects/{n}" if names.count(n) == 1 else f"{ROOT}/objects/{n}_{i}"
            for i, n in enumerate(names)]


def draw_objects(rec: SceneRecording, world: Any) -> list[str]:
    """The objects of ``world`` (an :class:`ega.sim.World`) at their current poses; a second
    call only moves them. Returns their paths."""
    m, d = world.model, world.data
    paths = object_paths(world)
    for path, obj in zip(paths, world.objects, strict=True):
        T_body = obj.pose()
        if not rec.children(path):
            inv = np.linalg.inv(T_body)
            for k, g in enumerate(obj.geom_ids):
                draw_mujoco_geom(rec, f"{path}/g{k}", m, g, inv @ _pose(d.geom_xpos[g],
                                                                         d.geom_xmat[g]))
        rec.set_transform(path, T_body)
    return paths


def draw_world(rec: SceneRecording, world: Any) -> list[str]:
    """Floor, the world body's fixed geoms (a table) and the objects. Returns object paths."""
    m, d = world.model, world.data
    centre = np.mean([o.pose()[:2, 3] for o in world.objects], axis=0) \
        if world.objects else np.array([0.4, 0.0])
    draw_floor(rec, centre)
    for g in range(m.ngeom):
        if m.geom_bodyid[g] == 0 and g not in world.surface_geom_ids[:1]:
            name = m.geom(g).name or f"geom{g}"
            draw_mujoco_geom(rec, f"{ROOT}/floor/{name}", m, g, _pose(d.geom_xpos[g],
                                                                       d.geom_xmat[g]))
    return draw_objects(rec, world)


def frustum_segments(K: ArrayLike, width: int, height: int, T_world_camera: ArrayLike,
                     depth: float = 0.12) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(8, 3) starts and ends [m]: the 4 rays from the optical centre to the image corners at
    ``depth`` [m] along the optical axis, and the 4 sides of the image rectangle there."""
    Kinv = np.linalg.inv(np.asarray(K, float))
    uv = np.array([[0, 0, 1], [width, 0, 1], [width, height, 1], [0, height, 1]], float)
    corners_c = (uv @ Kinv.T) * depth
    T = np.asarray(T_world_camera, float)
    corners = corners_c @ T[:3, :3].T + T[:3, 3]
    centre = np.tile(T[:3, 3], (4, 1))
    return (np.vstack([centre, corners]), np.vstack([corners, np.roll(corners, -1, axis=0)]))


def draw_cameras(rec: SceneRecording, calibration: Any, depth: float = 0.12) -> None:
    """The left and right camera frustums of a :class:`ega.camera.StereoCalibration`."""
    for side in ("left", "right"):
        cam = getattr(calibration, side)
        a, b = frustum_segments(cam.K, cam.width, cam.height, cam.T_world_camera, depth)
        shapes.draw_segments(rec, f"{ROOT}/cameras/{side}", a, b, CAMERA_COLOR)


def draw_primitives(rec: SceneRecording, prims: PrimitiveSet, length: float = 0.01,
                    side_offset: float = 0.002) -> int:
    """Every primitive as three segments along Θ ([m]): ``length`` in its middle colour at X,
    and half as long, ``side_offset`` to its left and right sides, in those colours. Returns
    the number of segments (3 N)."""
    X, th = prims.position, prims.direction
    s = prims.side_normals() * side_offset
    h, q = th * (length / 2), th * (length / 4)
    starts = np.vstack([X - h, X + s - q, X - s - q])
    ends = np.vstack([X + h, X + s + q, X - s + q])
    colors = np.vstack([prims.color_middle, prims.color_left, prims.color_right])
    if len(X) == 0:
        starts = ends = np.zeros((1, 3))
        colors = np.zeros((1, 3))
    return shapes.draw_segments(rec, f"{ROOT}/primitives", starts, ends, colors)


SURFACE_COLOR = (0.55, 0.6, 0.7)
HIDDEN_COLOR = (0.85, 0.35, 0.25)
FACE_COLOR = (0.35, 0.7, 0.45)


def draw_surface(rec: SceneRecording, prims: PrimitiveSet, max_points: int = 20000) -> int:
    """What the backend saw of the surfaces (``/ega/surface``): its depth as a grey point
    cloud, every few pixels so at most ``max_points`` are drawn. Returns the number drawn."""
    if prims.surface is None:
        rec.delete(f"{ROOT}/surface")
        return 0
    n = int(prims.surface.valid.sum())
    stride = max(1, int(np.ceil(np.sqrt(n / max_points))))
    pts = prims.surface.points(stride=stride)
    return shapes.draw_points(rec, f"{ROOT}/surface", pts, SURFACE_COLOR, size=0.002)


def draw_occupancy(rec: SceneRecording, occupancy: Any) -> int:
    """The planning world's occupied voxels (``/ega/occupancy``): seen surfaces and edges grey,
    the hidden band behind them red, faces inferred from contours green. Returns the number
    drawn."""
    from ega.robot.occupancy import EDGE, FACE, HIDDEN, SURFACE

    parts = [(occupancy.centres(SURFACE, EDGE), SURFACE_COLOR),
             (occupancy.centres(HIDDEN), HIDDEN_COLOR), (occupancy.centres(FACE), FACE_COLOR)]
    colors = np.vstack([np.tile(c, (len(p), 1)) for p, c in parts])
    return shapes.draw_points(rec, f"{ROOT}/occupancy", np.vstack([p for p, _ in parts]),
                              colors, size=occupancy.resolution)


def draw_contours(rec: SceneRecording, prims: PrimitiveSet) -> int:
    """The contours as polylines through their primitives, one colour each. Returns the
    number of segments."""
    pal = shapes.palette(max(prims.contour_count, 1))
    a, b, c = [], [], []
    for k, idx in enumerate(prims.contours):
        if len(idx) < 2:
            continue
        p = prims.position[idx]
        a.append(p[:-1])
        b.append(p[1:])
        c.append(np.tile(pal[k], (len(p) - 1, 1)))
    if not a:  # an empty placeholder keeps the path
        shapes.draw_segments(rec, f"{ROOT}/contours", np.zeros((1, 3)), np.zeros((1, 3)),
                             (0.0, 0.0, 0.0))
        return 0
    return shapes.draw_segments(rec, f"{ROOT}/contours", np.vstack(a), np.vstack(b),
                                np.vstack(c))


def glyph_segments(tcp: ArrayLike, aperture: ArrayLike, finger: float = 0.04,
                   tip: float = 0.02, stem: float = 0.03,
                   min_width: float = 0.004) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(N, 4, 3) starts and ends [m] of N gripper glyphs: two fingers along Z_TCP at
    x = ±aperture/2 (tips ``tip`` beyond the TCP, ``finger`` long), the palm bar joining
    their bases, and a ``stem`` back along −Z_TCP (the approach)."""
    T = np.asarray(tcp, float).reshape(-1, 4, 4)
    w = np.maximum(np.asarray(aperture, float).reshape(-1), min_width) / 2
    n = len(T)
    base = tip - finger
    local_a = np.zeros((n, 4, 3))
    local_b = np.zeros((n, 4, 3))
    local_a[:, 0] = np.column_stack([-w, np.zeros(n), np.full(n, base)])
    local_b[:, 0] = np.column_stack([-w, np.zeros(n), np.full(n, tip)])
    local_a[:, 1] = np.column_stack([w, np.zeros(n), np.full(n, base)])
    local_b[:, 1] = np.column_stack([w, np.zeros(n), np.full(n, tip)])
    local_a[:, 2], local_b[:, 2] = local_a[:, 0], local_a[:, 1]
    local_a[:, 3] = (0.0, 0.0, base)
    local_b[:, 3] = (0.0, 0.0, base - stem)
    R, t = T[:, :3, :3], T[:, None, :3, 3]
    return (np.einsum("nij,nkj->nki", R, local_a) + t, np.einsum("nij,nkj->nki", R, local_b) + t)


def hypothesis_colors(ega: ArrayLike, verdicts: Sequence[str] | None = None
                      ) -> NDArray[np.float64]:
    """(N, 3) colours: the verdict's when given and evaluated, else the EGA type's."""
    types = np.asarray(ega).reshape(-1)
    out = np.array([EGA_COLORS.get(int(e), UNKNOWN_COLOR) for e in types], float).reshape(-1, 3)
    if verdicts is not None:
        for k, v in enumerate(verdicts):
            if str(v) in VERDICT_COLORS:
                out[k] = VERDICT_COLORS[str(v)]
    return out


def draw_hypotheses(rec: SceneRecording, grasps: Oppositions,
                    verdicts: Sequence[str] | None = None, limit: int | None = None) -> int:
    """Gripper glyphs of ``grasps`` (best first) at ``/ega/hypotheses/<k>``, replacing earlier
    ones; ``limit`` draws only the first ones. Returns how many were drawn."""
    if verdicts is not None and len(verdicts) != len(grasps):
        from ega.errors import EgaError

        raise EgaError(f"{len(verdicts)} verdicts for {len(grasps)} hypotheses")
    n = len(grasps) if limit is None else min(limit, len(grasps))
    if rec.has(f"{ROOT}/hypotheses"):
        rec.delete(f"{ROOT}/hypotheses")
    if n == 0:
        return 0
    a, b = glyph_segments(grasps.tcp[:n], grasps.aperture[:n])
    colors = hypothesis_colors(grasps.ega[:n], None if verdicts is None else verdicts[:n])
    for k in range(n):
        shapes.draw_segments(rec, f"{ROOT}/hypotheses/{k}", a[k], b[k], colors[k])
    return n


def outcome_color(label: str) -> tuple[float, float, float]:
    """Colour of a sensed outcome label (``successful`` …)."""
    return OUTCOME_COLORS.get(str(getattr(label, "value", label)), UNKNOWN_COLOR)


def draw_attempt(rec: SceneRecording, tcp_path: ArrayLike, label: str,
                 grasp: ArrayLike | None = None, index: int | None = None,
                 radius: float = 0.012) -> None:
    """The executed TCP path ((K, 3) positions [m]) at ``/ega/trajectory`` and the outcome
    ``label`` as a sphere of its colour at ``grasp`` (default: the path's last point) at
    ``/ega/outcome`` — and, with ``index``, a smaller copy at ``/ega/attempts/<index>``."""
    p = np.asarray(tcp_path, float).reshape(-1, 3)
    shapes.draw_polyline(rec, f"{ROOT}/trajectory", p, TRAJECTORY_COLOR)
    at = p[-1] if grasp is None else np.asarray(grasp, float).reshape(-1)[:3]
    T = np.eye(4)
    T[:3, 3] = at
    color = outcome_color(label)
    shapes.draw_sphere(rec, f"{ROOT}/outcome", radius, color, T)
    if index is not None:
        shapes.draw_sphere(rec, f"{ROOT}/attempts/{index}", radius / 2, color, T)


def set_camera(rec: SceneRecording, target: ArrayLike, eye: ArrayLike,
               background: ArrayLike = (1.0, 1.0, 1.0)) -> None:
    """Look from ``eye`` at ``target`` (world points [m]); a plain ``background``.

    meshcat 0.3.2's orbit controls always look at the viewer's origin and cannot be retargeted
    by a command, so ``/ega`` is shifted by −``target`` (and meshcat's ``/Axes`` with it, so
    they still mark the world origin): the paths below ``/ega`` keep world poses. The camera's
    own position is in the three.js y-up frame: world offset (dx, dy, dz) → (dx, dz, −dy).
    """
    t, e = np.asarray(target, float), np.asarray(eye, float)
    shift = np.eye(4)
    shift[:3, 3] = -t
    rec.set_transform(ROOT, shift)
    rec.set_transform("/Axes", shift)
    rec.set_transform("/Cameras/default", np.eye(4))
    d = e - t
    rec.set_property("/Cameras/default/rotated/<object>", "position",
                     [float(d[0]), float(d[2]), float(-d[1])])
    bg = [float(c) for c in np.asarray(background, float).reshape(-1)[:3]]
    rec.set_property("/Background", "top_color", bg)
    rec.set_property("/Background", "bottom_color", bg)


def default_view(rec: SceneRecording, points: ArrayLike) -> None:
    """A camera that frames ``points`` (N, 3) [m]: from the side of the stereo rig (−y),
    in front of the robot (+x), 38° above."""
    p = np.asarray(points, float).reshape(-1, 3)
    if len(p) == 0:
        p = np.array([[0.4, 0.0, 0.0]])
    lo, hi = p.min(axis=0), p.max(axis=0)
    target = (lo + hi) / 2
    radius = max(float(np.linalg.norm(hi - lo)) / 2, 0.15)
    direction = np.array([0.3, -0.85, 0.7])
    rec_eye = target + direction / np.linalg.norm(direction) * radius * 3.0
    set_camera(rec, target, rec_eye)
