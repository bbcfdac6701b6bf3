"""Assemble the MuJoCo world (``mujoco.MjSpec``): foam floor, table, lights, rig, objects, robot.

The floor is a plane with a compliant "foam" contact (paper §5.1: the floor is covered with a
flexible foam layer): ``solref = (0.04, 1.0)`` — a 40 ms time constant, critically damped, twice
MuJoCo's default, so impacts are absorbed softly — and ``solimp = (0.8, 0.95, 0.004)`` — the
impedance rises from 0.8 to 0.95 over the first 4 mm of penetration. The floor has contact
priority 1, so its parameters (and friction 1.0) win in floor contacts. At rest objects sink
about 0.2 mm into the foam, independent of their mass.

An embodiment attaches its robot with a :class:`RobotAttachment`; the core never names it.
"""

from __future__ import annotations

import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from ega.errors import UnknownNameError
from ega.sim.objects import COLLISION_GROUP, ObjectDef, Piece, matrix_to_quat
from ega.sim.scene import Placement, Scene
from ega.sim.textures import LOOKS, add_grain_material

FLOOR_NAME = "floor"
TABLE_NAME = "table"
FLOOR_COLOR = (0.36, 0.37, 0.40)
FOAM_SOLREF = (0.03, 1.0)
FOAM_SOLIMP = (0.9, 0.95, 0.001, 0.5, 2.0)
FOAM_ROLLING = 0.002
FLOOR_FRICTION = 1.0
OBJECT_SOLREF = (0.01, 1.0)
OBJECT_SOLIMP = (0.95, 0.99, 0.001, 0.5, 2.0)
"""Objects are stiffer than MuJoCo's default so stacked objects do not sink into each other."""
TORSIONAL_FRICTION = 0.01
"""Torsional friction of object geoms [m] (condim 4): stops objects spinning in place."""
ROLLING_FRICTION = 0.0001
TIMESTEP = 0.002


@dataclass(frozen=True, eq=False)
class RobotAttachment:
    """How an embodiment puts its robot into the world.

    Attributes:
        model: the robot as an ``MjSpec`` or the path of an MJCF (or URDF) file. Its world
            body's children (bodies, plus its actuators, sensors, equalities, …) are attached.
        base_pose: (4, 4) pose of the robot's world frame in the world [m].
        prefix: prepended to every name of the robot (``"robot/"``), keeping names unique.
        init: called with (model, data) after compiling, before settling: set the robot's
            home qpos and ctrl there (the robot is simulated while the objects settle).
    """

    model: mujoco.MjSpec | str | Path
    base_pose: NDArray[np.float64] = field(default_factory=lambda: np.eye(4))
    prefix: str = "robot/"
    init: Callable[[mujoco.MjModel, mujoco.MjData], None] | None = None

    def spec(self) -> mujoco.MjSpec:
        """The robot's ``MjSpec`` (loaded from file if needed)."""
        if isinstance(self.model, mujoco.MjSpec):
            return self.model
        return mujoco.MjSpec.from_file(str(self.model))

    def spec_to_attach(self) -> mujoco.MjSpec:
        """A robot ``MjSpec`` that one world may own: a copy when :attr:`model` is a spec.

        MuJoCo attaches a child spec by reference, and a spec attached by reference cannot be
        attached again ("Child spec is already attached by reference"): a second world built
        from the same attachment (a scene drawn again, a rebuilt world) would fail."""
        if isinstance(self.model, mujoco.MjSpec):
            return self.model.copy()
        return self.spec()


def object_body_name(index: int, obj: ObjectDef) -> str:
    """Body name of the ``index``-th object."""
    return f"obj{index}_{obj.name}"


def build_spec(scene: Scene, robot: RobotAttachment | None = None) -> mujoco.MjSpec:
    """The world of ``scene`` as an ``MjSpec`` (objects at their drop poses, not settled)."""
    spec = mujoco.MjSpec()
    spec.modelname = "ega_world"
    _options(spec)
    if scene.look not in LOOKS:
        raise UnknownNameError("scene look", scene.look, LOOKS)
    textured = scene.look == "textured"
    _floor(spec, textured)
    if scene.table is not None:
        _table(spec, scene, textured)
    _lights(spec)
    scene.rig.add_to(spec)
    for i, placement in enumerate(scene.placements):
        add_object(spec, i, placement, scene.surface_height, textured=textured)
    if scene.corral is not None:
        _corral(spec, scene.corral, scene.surface_height)
    if scene.bin is not None:
        _bin(spec, scene.bin)
    if robot is not None:
        T = np.asarray(robot.base_pose, float)
        frame = spec.worldbody.add_frame(pos=T[:3, 3].tolist(),
                                         quat=list(matrix_to_quat(T[:3, :3])))
        spec.attach(robot.spec_to_attach(), prefix=robot.prefix, frame=frame)
    return spec


CORRAL_NAME = "corral"
BIN_NAME = "bin"
BIN_WALL = 0.008
"""Thickness of a bin's walls [m] (outside its footprint)."""


def bin_wall_names(count: int = 4) -> list[str]:
    """The geom names of a bin's walls."""
    return [f"{BIN_NAME}_{k}" for k in range(count)]


def _bin(spec: mujoco.MjSpec, box: tuple[float, ...]) -> None:
    """Four fixed walls just outside the footprint (x_min, y_min, x_max, y_max), from
    ``floor`` to ``top`` [m] (``Scene.bin``)."""
    x0, y0, x1, y1, floor, top = (float(v) for v in box)
    cx, cy, hx, hy, hz = (x0 + x1) / 2, (y0 + y1) / 2, (x1 - x0) / 2, (y1 - y0) / 2, \
        (top - floor) / 2
    t = BIN_WALL / 2
    walls = ((hx + t, 0.0, t, hy + 2 * t), (-hx - t, 0.0, t, hy + 2 * t),
             (0.0, hy + t, hx + 2 * t, t), (0.0, -hy - t, hx + 2 * t, t))
    for name, (dx, dy, sx, sy) in zip(bin_wall_names(), walls, strict=True):
        spec.worldbody.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX,
                                size=[sx, sy, hz], pos=[cx + dx, cy + dy, floor + hz],
                                rgba=[0.35, 0.45, 0.55, 1.0])


def _corral(spec: mujoco.MjSpec, corral: tuple[float, ...], z0: float) -> None:
    """Four temporary walls, 0.3 m high, around a rectangle centred at corral[:2] of
    half-sizes corral[2:4] (a square of half-size corral[2] when only three are given) [m]."""
    x, y, hx = corral[:3]
    hy = corral[3] if len(corral) > 3 else hx
    body = spec.worldbody.add_body(name=CORRAL_NAME, pos=[x, y, z0])
    t, height = 0.01, 0.3
    for k, (dx, dy, sx, sy) in enumerate(((hx + t, 0, t, hy + 2 * t), (-hx - t, 0, t, hy + 2 * t),
                                          (0, hy + t, hx + 2 * t, t),
                                          (0, -hy - t, hx + 2 * t, t))):
        body.add_geom(name=f"{CORRAL_NAME}_{k}", type=mujoco.mjtGeom.mjGEOM_BOX,
                      size=[sx, sy, height / 2], pos=[dx, dy, height / 2],
                      rgba=[0.8, 0.8, 0.8, 0.3])


def _options(spec: mujoco.MjSpec) -> None:
    o = spec.option
    o.timestep = TIMESTEP
    o.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    o.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    o.impratio = 10.0
    spec.stat.extent = 2.0
    spec.stat.center = [0.5, 0.0, 0.3]
    spec.visual.map.znear = 0.01
    spec.visual.map.zfar = 5.0
    h = spec.visual.headlight
    h.ambient = [0.35, 0.35, 0.35]
    h.diffuse = [0.35, 0.35, 0.35]
    h.specular = [0.0, 0.0, 0.0]


def _floor(spec: mujoco.MjSpec, textured: bool) -> None:
    material = add_grain_material(spec, FLOOR_NAME, 1, plane=True) if textured else ""
    spec.worldbody.add_geom(
        name=FLOOR_NAME, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[3.0, 3.0, 0.05],
        rgba=[*FLOOR_COLOR, 1.0], material=material, friction=[FLOOR_FRICTION, 0.005, FOAM_ROLLING],
        solref=list(FOAM_SOLREF), solimp=list(FOAM_SOLIMP), priority=1, condim=6)


def _table(spec: mujoco.MjSpec, scene: Scene, textured: bool) -> None:
    t = scene.table
    assert t is not None
    thick = 0.03
    material = add_grain_material(spec, TABLE_NAME, 2) if textured else ""
    spec.worldbody.add_geom(
        name=TABLE_NAME, type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[t.size[0] / 2, t.size[1] / 2, thick / 2],
        pos=[t.center[0], t.center[1], t.height - thick / 2], rgba=[*t.color, 1.0],
        material=material,
        friction=[0.8, 0.005, 0.0001], priority=1, condim=4)
    leg_h = t.height - thick
    for sx in (-1, 1):
        for sy in (-1, 1):
            spec.worldbody.add_geom(
                name=f"table_leg{(sx + 1) + (sy + 1) // 2}", type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[0.02, 0.02, leg_h / 2], rgba=[*t.color, 1.0],
                pos=[t.center[0] + sx * (t.size[0] / 2 - 0.03),
                     t.center[1] + sy * (t.size[1] / 2 - 0.03), leg_h / 2])


def _lights(spec: mujoco.MjSpec) -> None:
    for name, direction, diffuse in (("key", (-0.3, 0.2, -1.0), 0.55),
                                     ("fill", (0.4, -0.3, -0.7), 0.25)):
        d = np.asarray(direction) / np.linalg.norm(direction)
        spec.worldbody.add_light(name=f"light_{name}", type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
                                 pos=(-3.0 * d + [0.5, 0.0, 0.0]).tolist(), dir=d.tolist(),
                                 diffuse=[diffuse] * 3, specular=[0.1] * 3, castshadow=False)


def add_object(spec: mujoco.MjSpec, index: int, placement: Placement,
               surface_height: float, *, textured: bool = False) -> mujoco.MjsBody:
    """Add a free body for ``placement`` at its drop pose; one geom per convex piece, with a
    grain texture of its own when ``textured`` (:mod:`ega.sim.textures`)."""
    obj = placement.obj
    name = object_body_name(index, obj)
    # the same product looks the same: the grain is drawn from the object's name
    material = add_grain_material(spec, name, zlib.crc32(obj.name.encode())) if textured else ""
    T = placement.drop_pose(surface_height)
    body = spec.worldbody.add_body(name=name, pos=T[:3, 3].tolist(),
                                   quat=list(matrix_to_quat(T[:3, :3])))
    body.add_freejoint(name=f"{name}_free")
    rgba = [*obj.color, 1.0]
    friction = [obj.friction, TORSIONAL_FRICTION, ROLLING_FRICTION]
    for k, piece in enumerate(obj.visual):  # drawn and seen, never colliding, no mass
        mesh = _add_mesh(spec, f"{name}_v{k}_mesh", piece)
        body.add_geom(name=f"{name}_v{k}", type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mesh.name,
                      contype=0, conaffinity=0, group=0, density=0.0, mass=0.0, rgba=rgba,
                      material=material)
    hidden = {"group": COLLISION_GROUP} if obj.visual else {}
    for k, (piece, mass) in enumerate(zip(obj.pieces, obj.piece_masses(), strict=True)):
        gname = f"{name}_g{k}"
        if piece.kind == "mesh":
            mesh = _add_mesh(spec, f"{gname}_mesh", piece)
            body.add_geom(name=gname, type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mesh.name,
                          mass=mass, rgba=rgba, friction=friction, condim=4, material=material,
                          solref=list(OBJECT_SOLREF), solimp=list(OBJECT_SOLIMP), **hidden)
            continue
        gtype = {"box": mujoco.mjtGeom.mjGEOM_BOX, "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
                 "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
                 "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE}[piece.kind]
        size = list(piece.size) + [0.0] * (3 - len(piece.size))
        body.add_geom(name=gname, type=gtype, size=size, pos=list(piece.pos),
                      quat=list(piece.quat), mass=mass, rgba=rgba, friction=friction, condim=4,
                      material=material, solref=list(OBJECT_SOLREF), solimp=list(OBJECT_SOLIMP),
                      **hidden)
    return body


def _add_mesh(spec: mujoco.MjSpec, name: str, piece: Piece) -> mujoco.MjsMesh:
    mesh = spec.add_mesh(name=name)
    mesh.uservert = np.asarray(piece.vertices, float).reshape(-1).tolist()
    mesh.userface = np.asarray(piece.faces, int).reshape(-1).tolist()
    mesh.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_CONVEX
    return mesh
