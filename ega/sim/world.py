"""The simulated world: a compiled MuJoCo model with settled objects and a stereo rig.

Contract (the ``oracle`` vision backend and the executor rely on it):

- ``World.model: mujoco.MjModel``, ``World.data: mujoco.MjData``, ``World.scene: Scene``.
- ``World.rig: StereoRig`` with ``.calibration: StereoCalibration`` (OpenCV frames) and
  ``.render(world) -> StereoImages(left, right, depth, segmentation)``; ``World.render_stereo()``
  does the same.
- ``World.objects: list[PlacedObject]``; each has ``name``, ``body_id``, ``geom_ids: list[int]``,
  ``color`` (RGB in [0, 1]), ``mass`` [kg], ``definition`` (its ObjectDef) and ``pose()`` (current
  4×4 ``T_world_object`` read from ``data``).
- ``World.surface_geom_ids``: the floor, table and bin-wall geoms.
- ``World.capture() -> ega.specs.Capture`` with left, right, calibration, depth,
  segmentation and ``world=self``.

Build one with :func:`build_world` (deterministic: same scene → same world, same images).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field

import mujoco
import numpy as np
from numpy.typing import NDArray

from ega.sim.builder import (
    CORRAL_NAME,
    FLOOR_NAME,
    RobotAttachment,
    bin_wall_names,
    build_spec,
    object_body_name,
)
from ega.sim.objects import ObjectDef
from ega.sim.rig import StereoImages, StereoRig
from ega.sim.scene import Scene
from ega.sim.settle import SettleReport, settle, warnings_of
from ega.specs import Capture


@dataclass(eq=False)
class PlacedObject:
    """An object in a compiled world."""

    name: str
    body_id: int
    geom_ids: list[int]
    color: tuple[float, float, float]
    mass: float
    definition: ObjectDef
    _data: mujoco.MjData = field(repr=False)
    _model: mujoco.MjModel = field(repr=False)

    def pose(self) -> NDArray[np.float64]:
        """(4, 4) current pose ``T_world_object`` [m]."""
        T = np.eye(4)
        T[:3, :3] = self._data.xmat[self.body_id].reshape(3, 3)
        T[:3, 3] = self._data.xpos[self.body_id]
        return T

    def bounds(self) -> NDArray[np.float64]:
        """(2, 3) world axis-aligned bounding box [min, max] [m] (exact for boxes and meshes,
        slightly conservative for round pieces)."""
        T = self.pose()
        pts = self.definition.hull_points @ T[:3, :3].T + T[:3, 3]
        return np.vstack([pts.min(axis=0), pts.max(axis=0)])


class World:
    """A compiled, settled world (see the module docstring for the contract)."""

    def __init__(self, scene: Scene, model: mujoco.MjModel, data: mujoco.MjData,
                 robot: RobotAttachment | None = None) -> None:
        self.scene, self.model, self.data, self.robot = scene, model, data, robot
        self.rig = StereoRig(scene.rig)
        self.objects: list[PlacedObject] = []
        for i, placement in enumerate(scene.placements):
            obj = placement.obj
            bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, object_body_name(i, obj))
            geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == bid]
            self.objects.append(PlacedObject(obj.name, bid, geoms, obj.color, obj.mass, obj,
                                             data, model))
        surfaces = [FLOOR_NAME] + (["table"] if scene.table is not None else []) + \
            (bin_wall_names() if scene.bin is not None else [])
        self.surface_geom_ids: list[int] = [
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, n) for n in surfaces]
        self.settle_report: SettleReport | None = None
        self.settled_state: NDArray[np.float64] | None = None
        self.spec: mujoco.MjSpec | None = None
        self.build_time = 0.0

    @property
    def object_geom_ids(self) -> set[int]:
        """Geom ids of all objects."""
        return {g for o in self.objects for g in o.geom_ids}

    def object_of_geom(self, geom_id: int) -> PlacedObject | None:
        """The object a geom belongs to, or None."""
        for o in self.objects:
            if geom_id in o.geom_ids:
                return o
        return None

    def settle(self, max_time: float = 4.0) -> SettleReport:
        """Step until the objects rest [s of simulated time at most]; keep the state."""
        self.settle_report = settle(self.model, self.data, [o.body_id for o in self.objects],
                                    self.object_geom_ids, {self.surface_geom_ids[0]},
                                    max_time=max_time)
        self.settled_state = self.get_state()
        return self.settle_report

    def reset(self) -> None:
        """Back to the settled state (or the initial one if never settled)."""
        if self.settled_state is None:
            mujoco.mj_resetData(self.model, self.data)
        else:
            mujoco.mj_setState(self.model, self.data, self.settled_state,
                               mujoco.mjtState.mjSTATE_INTEGRATION)
        mujoco.mj_forward(self.model, self.data)

    def get_state(self) -> NDArray[np.float64]:
        """The full integration state (time, qpos, qvel, act, ctrl, ...) as a flat array."""
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        state = np.empty(mujoco.mj_stateSize(self.model, spec))
        mujoco.mj_getState(self.model, self.data, state, spec)
        return state

    def set_state(self, state: NDArray[np.float64]) -> None:
        """Restore a state from :meth:`get_state` (of a world built from the same scene)."""
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        state = np.asarray(state, dtype=float)
        if state.shape != (mujoco.mj_stateSize(self.model, spec),):
            from ega.errors import EgaError

            raise EgaError(f"a stored world state of size {state.size} does not fit this world "
                           f"({mujoco.mj_stateSize(self.model, spec)}); was the scene changed?")
        mujoco.mj_setState(self.model, self.data, state, spec)
        mujoco.mj_forward(self.model, self.data)

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings that fired, by name."""
        return warnings_of(self.data)

    def step(self, n: int = 1) -> None:
        """Advance the physics ``n`` steps."""
        mujoco.mj_step(self.model, self.data, nstep=n)

    def cast_rays(self, origin: NDArray[np.float64], directions: NDArray[np.float64],
                  cutoff: float = 5.0) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Ray casts from ``origin`` (3,) [m] along unit ``directions`` (N, 3) against every
        geom (``mujoco.mj_multiRay``): the distance to the first hit [m] (−1 where none
        within ``cutoff`` [m]) and the hit surface's unit normal (N, 3), world frame."""
        n = len(directions)
        geom = np.zeros(n, np.int32)
        dist = np.zeros(n)
        normal = np.zeros(3 * n)
        mujoco.mj_multiRay(self.model, self.data, np.asarray(origin, float),
                           np.ascontiguousarray(directions, float).reshape(-1), None, False, -1,
                           geom, dist, normal, n, cutoff)
        return dist, normal.reshape(-1, 3)

    def render_stereo(self) -> StereoImages:
        """The stereo pair, left depth [m] and left segmentation (geom ids) of the scene now."""
        return self.rig.render(self)

    def capture(self) -> Capture:
        """One look at the scene through the rig, with ground truth and ``world=self``."""
        img = self.render_stereo()
        return Capture(left=img.left, right=img.right, calibration=self.rig.calibration,
                       depth=img.depth, segmentation=img.segmentation, world=self)

    def close(self) -> None:
        """Free the renderer."""
        self.rig.close()


def build_world(scene: Scene, robot: RobotAttachment | None = None, *,
                settle: bool = True, max_settle_time: float = 4.0) -> World:
    """Compile ``scene`` (and the robot, if any) into a :class:`World`, settled by default.

    ``world.build_time`` [s] is the compile time; ``world.settle_report`` what settling did (a
    ``RuntimeWarning`` when it is not ``ok``). A scene with a ``corral`` settles twice: inside
    the temporary walls, then without them.
    """
    t0 = time.perf_counter()
    spec = build_spec(scene, robot)
    model = spec.compile()
    data = mujoco.MjData(model)
    if robot is not None and robot.init is not None:
        robot.init(model, data)
    mujoco.mj_forward(model, data)
    if scene.corral is not None and settle:
        first = World(scene, model, data, robot)
        first.settle(max_settle_time)
        spec.delete(spec.body(CORRAL_NAME))
        model, data = spec.recompile(model, data)
        mujoco.mj_forward(model, data)
    world = World(scene, model, data, robot)
    world.spec = spec
    world.build_time = time.perf_counter() - t0
    if settle:
        report = world.settle(max_settle_time)
        if not report.ok:
            warnings.warn(f"scene {scene.name!r} did not settle cleanly: {report}",
                          RuntimeWarning, stacklevel=2)
    return world
