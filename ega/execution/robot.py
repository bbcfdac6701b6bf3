"""A simulated embodiment bound to a compiled world: ids resolved once, typed reads and writes.

:class:`SimRobot` is what the executor talks to; it knows only the names an embodiment's
:class:`~ega.sim.embodiment.SimulationInterface` gives.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from functools import cached_property
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from ega.errors import EgaError, InputError, UnknownNameError
from ega.sim.embodiment import SimulatedEmbodiment, SimulationInterface, require_simulated
from ega.sim.scene import Scene, Workspace
from ega.sim.world import World, build_world

GRAVITY = 9.81
"""|g| [m/s²] used for the expected gravity wrench (the world's model value is used when
bound)."""


def cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """a × b of two 3-vectors (np.cross is ~20× slower on one pair)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def _id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str, what: str) -> int:
    i = mujoco.mj_name2id(model, kind, name)
    if i < 0:
        names = [mujoco.mj_id2name(model, kind, k) or "" for k in range(_count(model, kind))]
        raise UnknownNameError(what, name, [n for n in names if n])
    return int(i)


def _count(model: mujoco.MjModel, kind: mujoco.mjtObj) -> int:
    return {mujoco.mjtObj.mjOBJ_JOINT: model.njnt, mujoco.mjtObj.mjOBJ_ACTUATOR: model.nu,
            mujoco.mjtObj.mjOBJ_SITE: model.nsite, mujoco.mjtObj.mjOBJ_SENSOR: model.nsensor,
            mujoco.mjtObj.mjOBJ_BODY: model.nbody}[kind]


class SimRobot:
    """An embodiment's robot inside ``world`` (see :func:`robot_world` to build both).

    Args:
        world: a world built with ``interface.attachment``.
        embodiment: the embodiment (for kinematics, home and joint speeds).
        interface: its simulation interface (the one the world was built with).
    """

    def __init__(self, world: World, embodiment: SimulatedEmbodiment,
                 interface: SimulationInterface) -> None:
        self.world, self.embodiment, self.interface = world, embodiment, interface
        m, p = world.model, interface.prefix
        J, A = mujoco.mjtObj.mjOBJ_JOINT, mujoco.mjtObj.mjOBJ_ACTUATOR
        self.arm_qpos = np.array([m.jnt_qposadr[_id(m, J, p + n, "arm joint")]
                                  for n in interface.arm_joints])
        self.arm_dof = np.array([m.jnt_dofadr[_id(m, J, p + n, "arm joint")]
                                 for n in interface.arm_joints])
        self.arm_ctrl = np.array([_id(m, A, p + n, "arm actuator")
                                  for n in interface.arm_actuators])
        hand = interface.hand
        self.hand_ctrl = np.array([_id(m, A, p + n, "hand actuator") for n in hand.actuators])
        self.hand_qpos = np.array([m.jnt_qposadr[_id(m, J, p + n, "hand joint")]
                                   for n in hand.joints])
        S = mujoco.mjtObj.mjOBJ_SENSOR
        self.tcp_site = _id(m, mujoco.mjtObj.mjOBJ_SITE, p + interface.tcp_site, "site")
        self.ft_site = _id(m, mujoco.mjtObj.mjOBJ_SITE, p + interface.ft_site, "site")
        fs = _id(m, S, p + interface.force_sensor, "sensor")
        ts = _id(m, S, p + interface.torque_sensor, "sensor")
        self._force = slice(m.sensor_adr[fs], m.sensor_adr[fs] + 3)
        self._torque = slice(m.sensor_adr[ts], m.sensor_adr[ts] + 3)
        self.gravity = float(np.linalg.norm(m.opt.gravity)) or GRAVITY
        if len(self.arm_qpos) != embodiment.kinematics.nq:
            raise EgaError(f"embodiment {embodiment.name!r}: {len(self.arm_qpos)} arm joints in "
                           f"the MJCF, {embodiment.kinematics.nq} in the kinematics")

    # --- reads -----------------------------------------------------------------------------

    @property
    def q(self) -> NDArray[np.float64]:
        """(n,) arm joint positions [rad]."""
        return self.world.data.qpos[self.arm_qpos].copy()

    @property
    def qd(self) -> NDArray[np.float64]:
        """(n,) arm joint velocities [rad/s]."""
        return self.world.data.qvel[self.arm_dof].copy()

    def aperture(self) -> float:
        """Aperture of the virtual fingers [m], from the hand's own joint positions."""
        return float(self.interface.hand.aperture(self.world.data.qpos[self.hand_qpos]))

    def tcp_pose(self) -> NDArray[np.float64]:
        """(4, 4) T_world_tcp from the simulator [m]."""
        return self._site_pose(self.tcp_site)

    def ft_pose(self) -> NDArray[np.float64]:
        """(4, 4) T_world_ft, the F/T sensor frame [m]."""
        return self._site_pose(self.ft_site)

    def _site_pose(self, sid: int) -> NDArray[np.float64]:
        d = self.world.data
        T = np.eye(4)
        T[:3, :3] = d.site_xmat[sid].reshape(3, 3)
        T[:3, 3] = d.site_xpos[sid]
        return T

    def wrench(self) -> NDArray[np.float64]:
        """(6,) measured (force [N], torque [N·m]) in the F/T frame."""
        s = self.world.data.sensordata
        return np.concatenate([s[self._force], s[self._torque]])

    def gravity_wrench(self, payload_mass: float = 0.0,
                       payload_com: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """(6,) what gravity alone makes the sensor read now [N, N·m]: the tool
        (``tool_mass`` at ``tool_com``) plus an optional payload [kg] at ``payload_com``
        (F/T frame [m])."""
        R = self.world.data.site_xmat[self.ft_site].reshape(3, 3)
        up = R.T @ np.array([0.0, 0.0, self.gravity])
        f_tool = self.interface.tool_mass * up
        f_pay = payload_mass * up
        com = np.zeros(3) if payload_com is None else payload_com
        torque = cross(self.interface.tool_com, f_tool) + cross(com, f_pay)
        return np.concatenate([f_tool + f_pay, torque])

    # --- writes ----------------------------------------------------------------------------

    def command_arm(self, q: NDArray[np.float64]) -> None:
        """Arm position targets [rad]."""
        self.world.data.ctrl[self.arm_ctrl] = q

    def command_hand(self, ctrl: Sequence[float]) -> None:
        """Hand actuator controls."""
        self.world.data.ctrl[self.hand_ctrl] = np.asarray(ctrl, float)

    # --- ground-truth helpers (never used for sensing) ---------------------------------------

    @cached_property
    def robot_geom_ids(self) -> frozenset[int]:
        """Geoms of the robot (bodies whose name starts with the prefix)."""
        m, p = self.world.model, self.interface.prefix
        bodies = {b for b in range(m.nbody) if (m.body(b).name or "").startswith(p)}
        return frozenset(int(g) for g in range(m.ngeom) if m.geom_bodyid[g] in bodies)

    @cached_property
    def tool_geom_ids(self) -> frozenset[int]:
        """Geoms of the tool bodies (the hand beyond the F/T sensor)."""
        m, p = self.world.model, self.interface.prefix
        bodies = {_id(m, mujoco.mjtObj.mjOBJ_BODY, p + b, "tool body")
                  for b in self.interface.tool_bodies}
        return frozenset(int(g) for g in range(m.ngeom) if m.geom_bodyid[g] in bodies)


BIN_HEIGHT = 0.06
"""Height of the bin's walls above the drop zone's floor [m]: the objects a carry releases
(its TCP at least 0.15 m above that floor) fall in over them and stay."""


def drop_bin(zone: NDArray[np.float64]) -> tuple[float, ...] | None:
    """``Scene.bin`` around a drop zone ((2, 3) world box [min, max]; its floor at z min),
    walls :data:`BIN_HEIGHT` high; None for an empty zone. Without walls, what the hand
    released on ARMAR-III's counter corner bounced or rolled off onto the floor."""
    z = np.asarray(zone, float)
    if z.shape != (2, 3) or np.any(z[1, :2] - z[0, :2] <= 0):
        return None
    return (float(z[0, 0]), float(z[0, 1]), float(z[1, 0]), float(z[1, 1]), float(z[0, 2]),
            float(z[0, 2] + BIN_HEIGHT))


def robot_world(embodiment: object, scene: Scene | str | Path, *, seed: int | None = None,
                use_rig: bool = True, settle: bool = True, look: str | None = None
                ) -> tuple[World, SimRobot]:
    """Build ``scene`` with the embodiment's robot attached, settled, and bind the robot.

    The embodiment's :class:`SimulationInterface` decides, when it gives them: the stereo rig
    (``rig``, when ``use_rig``), the work surface (``table`` replaces the scene's) and where
    the objects lie (``placement``). ``scene`` is a resolved :class:`Scene` (moved into the
    placement region when laid out for another, see :func:`ega.sim.place_on.place_on`) or a
    preset name / scene file, loaded with ``seed`` and drawn inside the placement region.
    ``look`` (:data:`ega.sim.textures.LOOKS`) overrides the scene's.
    """
    from ega.sim.place_on import place_on
    from ega.sim.placing import UnplaceableDraw
    from ega.sim.presets import load_scene

    emb = require_simulated(embodiment)
    interface = emb.simulation()
    region = placement_region(emb, interface)
    spec = None if isinstance(scene, Scene) else scene
    drawn = spec is not None and is_drawn(spec)
    best: tuple[int, int] | None = None  # (objects outside the region, redraw) of a usable draw
    on_robot: list[str] = []

    def draw(redraw: int) -> tuple[World, SimulationInterface]:
        itf = emb.simulation() if redraw else interface  # a compiled world keeps its spec
        placed = scene if spec is None else load_scene(spec, seed=seed, workspace=region,
                                                       redraw=redraw)
        placed = place_on(placed, itf.table, region)  # type: ignore[arg-type]
        placed = dataclasses.replace(placed, bin=drop_bin(itf.drop_zone))
        if use_rig and itf.rig is not None:
            placed = dataclasses.replace(placed, rig=itf.rig)
        if look is not None:
            placed = dataclasses.replace(placed, look=look)
        return build_world(placed, itf.attachment, settle=settle), itf

    unplaceable: UnplaceableDraw | None = None
    for redraw in range(MAX_REDRAWS + 1 if drawn else 1):
        try:
            world, itf = draw(redraw)
        except UnplaceableDraw as exc:  # these objects do not fit the region: draw others
            unplaceable = exc
            continue
        on_robot = objects_on_robot(world) if settle else []
        outside = objects_outside(world, emb.workspace) if settle and drawn else []
        if not on_robot and not outside:
            return world, SimRobot(world, emb, itf)
        if not on_robot and (best is None or len(outside) < best[0]):
            best = (len(outside), redraw)
        world.close()
    if best is not None:  # every draw left an object off the region: the one that left fewest
        world, itf = draw(best[1])
        return world, SimRobot(world, emb, itf)
    if unplaceable is not None and not on_robot:
        raise unplaceable
    name = str(spec) if spec is not None else scene.name  # type: ignore[union-attr]
    raise InputError(name, "scene",
                     f"{', '.join(on_robot)} settled on the robot or away from it "
                     + (f"in {MAX_REDRAWS + 1} draws" if drawn
                        else "(move the objects away from the robot)"))


MAX_REDRAWS = 5
"""A drawn scene whose objects settle on the robot or off the region of interest is drawn
again at most this often; then the draw with the fewest objects off the region and none on the
robot is used."""
PLACEMENT_MARGIN = 0.03
"""Objects' centres keep this far inside the region of interest when the embodiment gives no
placement region of its own [m]."""


def placement_region(emb: SimulatedEmbodiment, interface: SimulationInterface) -> Workspace:
    """Where the scene's objects go: the embodiment's own ``placement``, else its region of
    interest (``workspace``) shrunk by :data:`PLACEMENT_MARGIN`, so that every object lies
    where the robot can work."""
    if interface.placement is not None:
        return interface.placement
    box = np.asarray(emb.workspace, float)
    lo, hi = box[0, :2] + PLACEMENT_MARGIN, box[1, :2] - PLACEMENT_MARGIN
    hi = np.maximum(hi, lo)
    return Workspace((float(lo[0]), float(hi[0])), (float(lo[1]), float(hi[1])))


def is_drawn(spec: str | Path) -> bool:
    """True for presets whose layout is drawn at random (pile, packed, clutter, complex-k)."""
    text = str(spec)
    return text.startswith(("pile", "packed", "clutter:", "complex-"))


def objects_outside(world: World, workspace: NDArray) -> list[str]:
    """The objects whose centre (x, y) lies outside the region of interest after settling."""
    box = np.asarray(workspace, float)
    return [o.name for o in world.objects
            if not np.all((o.pose()[:2, 3] >= box[0, :2]) & (o.pose()[:2, 3] <= box[1, :2]))]


def objects_on_robot(world: World) -> list[str]:
    """The objects that touch the robot after settling (each once)."""
    robot_bodies = set()
    prefix = world.robot.prefix if world.robot is not None else None
    if prefix is None:
        return []
    m, d = world.model, world.data
    for b in range(m.nbody):
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or ""
        if name.startswith(prefix):
            robot_bodies.add(b)
    owner = {g: o.name for o in world.objects for g in o.geom_ids}
    out: list[str] = []
    for c in d.contact[:d.ncon]:
        for a, b in ((c.geom1, c.geom2), (c.geom2, c.geom1)):
            if a in owner and int(m.geom_bodyid[b]) in robot_bodies and owner[a] not in out:
                out.append(owner[a])
    return out
