"""The grasping behaviour of the paper's Fig. 10, for any simulated embodiment:

capture → perceive → hypotheses → rank → filter (≤ ``max_accepted`` accepted) → execute the
accepted ones in order until the scene has changed → capture again; until the attempt budget is
spent or nothing is left to try. Every capture and attempt goes to the episodic memory as it
happens. The paper accepted 5 per capture; ``ega`` accepts 1 by default and looks again after
every attempt (:attr:`RunConfig.max_accepted`).

"The scene has changed" is decided from what the hand senses, not from the simulator: after a
*successful*, *unstable* or *collision* attempt the robot looks again; after an *unsuccessful*
one (the fingers closed on nothing) it tries the next accepted hypothesis. Hypotheses that match
an attempt of this run that did not succeed (same EGA type, TCP within ``repeat_distance`` —
``repeat_distance_after_collision`` when it collided — and ``repeat_angle``) are not tried
again, so a run cannot loop on one failure; nor are grasps
within ``give_up_radius`` of ``give_up_after`` attempts that did not succeed (any type, any
direction), so it cannot loop on one object it cannot hold either.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ega.behaviour.loop import STAGES, LoopParts, explore
from ega.errors import EgaError
from ega.geometry.oppositions import Oppositions
from ega.geometry.params import EgaParams
from ega.grasping.grasp_sources import make_grasp_source
from ega.grasping.rankers import checked_scores
from ega.outcome import LABELS
from ega.primitives import PrimitiveSet
from ega.robot.carry import CarryScene, held_outline
from ega.robot.clearance import contour_points
from ega.robot.collision import FLOOR, SurfaceBox, support_height
from ega.robot.filters import FilterParams, GraspFilter, in_box
from ega.robot.occupancy import OccupancyParams, Support, build_occupancy, region_of
from ega.robot.planning import PlannerOptions
from ega.sim.embodiment import kinematics_at, require_simulated
from ega.specs import SeededBackend
from ega.timing import StageTimer


@dataclass(frozen=True)
class RunConfig:
    """Everything that defines a run (stored with it in the memory)."""

    embodiment: str
    scene: str = "default"
    attempts: int = 30
    seed: int = 0
    backend: str = "stereo"
    ranker: str = "verticality"
    memory: str = "ega-memory.db"
    max_accepted: int = 1
    """Hypotheses accepted per capture and tried in order until the scene changes. The paper
    accepted 5; ``ega`` looks again after every attempt (1): the filter stops at the first
    grasp that passes, so the time from the images to the chosen grasp is the time to find
    that one, and an unsuccessful attempt (rare) costs one more capture instead."""
    planner_timeout: float = 1.0
    repeat_distance: float = 0.01
    """A hypothesis this close (P_TCP) to a failed attempt of the same type is not retried [m]."""
    repeat_angle: float = math.radians(15.0)
    """... and whose approach direction is within this angle of it [rad]."""
    repeat_distance_after_collision: float = 0.03
    """The same for an attempt that collided, within this [m]: a collision says the planning
    world is wrong there, and the object it pushed is proposed again a little further on (an
    EGA 1 whose finger came down on a lying cup's hidden side, then the same grasp 2 cm along:
    2 of 6 pile collisions, seed 71)."""
    give_up_after: int = 3
    """A hypothesis with this many attempts of this run that did not succeed within
    ``give_up_radius`` of it (P_TCP, any EGA type and direction) is not tried (0: never give
    up). ARMAR-III pinched a 0.45 kg pot's rim all round: 26 of one round's 30 attempts
    slipped (held-out seed 71)."""
    give_up_radius: float = 0.05
    """... [m]."""
    grasp_source: str = "ega"
    """Where the candidates come from (:mod:`ega.grasping.grasp_sources`): ``ega`` or a baseline."""
    max_failures: int = 0
    """End the run after this many sensed non-successful attempts in a row (0: never; VGN's
    clutter-removal rounds use 2)."""
    free_gripper: bool = False
    """Float the embodiment's hand without its arm (:class:`ega.sim.free_hand.FreeHand`), as VGN
    simulates its gripper."""
    planning_world: str = "surfaces"
    """``surfaces``: the occupancy map of what the backend sees, with the room filter
    (docs/planning-world.md); ``edges``: the paper's cubes at the reconstructed primitives."""
    look: str = "textured"
    """How the simulated surfaces look (:data:`ega.sim.textures.LOOKS`): ``textured`` (grain)
    or ``flat`` (colours only)."""

    def as_dict(self) -> dict[str, Any]:
        """Plain values for the memory."""
        return dict(self.__dict__)


@dataclass
class RunSummary:
    """What a run did (the ``ega run`` table and ``--json``)."""

    run_id: int
    config: RunConfig
    attempts: int = 0
    outcomes: dict[str, int] = field(default_factory=dict)
    by_ega: dict[int, dict[str, int]] = field(default_factory=dict)
    objects: int = 0
    removed: int = 0
    lifted: int = 0
    hypotheses: int = 0
    captures: int = 0
    stop_reason: str = ""
    last_funnel: str = ""
    """The last capture's filter funnel (:meth:`ega.robot.filters.FilterResult.funnel`)."""
    placed: list[str] = field(default_factory=list)
    """The scene's objects (:func:`ega.behaviour.coverage.instance_names`)."""
    left: dict[str, str] = field(default_factory=dict)
    """Ground truth at the end: objects not in the drop zone → how far their hypotheses got
    in the last capture (:func:`ega.behaviour.coverage.why_left`)."""
    timer: StageTimer = field(default_factory=StageTimer)
    wall: float = 0.0
    to_grasp: list[float] = field(default_factory=list)
    """Per capture that chose a grasp: seconds from the images to that grasp (the
    :data:`~ega.behaviour.loop.TO_GRASP` stages; the last capture of a run that found nothing
    is not counted)."""

    def count(self, label: str, ega: int) -> None:
        """Add one attempt's label."""
        self.attempts += 1
        self.outcomes[label] = self.outcomes.get(label, 0) + 1
        per = self.by_ega.setdefault(ega, {})
        per[label] = per.get(label, 0) + 1

    def to_json(self) -> dict[str, Any]:
        """The ``ega.run/1`` document."""
        seconds = {"total": self.wall, **{s: self.timer.seconds.get(s, 0.0) for s in STAGES}}
        outcomes = {k: self.outcomes.get(k, 0) for k in
                    LABELS}
        return {
            "format": "ega.run/1", "embodiment": self.config.embodiment,
            "scene": self.config.scene, "seed": self.config.seed, "attempts": self.attempts,
            "outcomes": outcomes, "by_ega": {str(k): v for k, v in sorted(self.by_ega.items())},
            "objects": self.objects, "removed": self.removed, "truth": {"lifted": self.lifted},
            "hypotheses": self.hypotheses, "captures": self.captures,
            "stop_reason": self.stop_reason, "funnel": self.last_funnel,
            "placed": self.placed, "left": self.left,
            "backend": self.config.backend, "ranker": self.config.ranker,
            "grasp_source": self.config.grasp_source,
            "planning_world": self.config.planning_world,
            "seconds": {"total": self.wall, "capture": seconds["capture"],
                        "perception": seconds["perception"],
                        "hypotheses": seconds["hypotheses"] + seconds["ranking"],
                        "filtering": seconds["filtering"], "execution": seconds["execution"],
                        "to_grasp_median": float(np.median(self.to_grasp))
                        if self.to_grasp else None},
            "memory": self.config.memory, "run_id": self.run_id,
        }


def surfaces_of(world: Any) -> list[SurfaceBox]:
    """The world's work surfaces (floor plane, table boxes) as collision boxes."""
    import mujoco

    out: list[SurfaceBox] = []
    m, d = world.model, world.data
    for g in world.surface_geom_ids:
        if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE:
            top = float(d.geom_xpos[g][2])
            out.append(SurfaceBox((0.0, 0.0, top - FLOOR.size[2] / 2), FLOOR.size))
        elif m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            out.append(SurfaceBox(tuple(d.geom_xpos[g]), tuple(2 * m.geom_size[g])))
    return out or [FLOOR]


PLANNING_WORLDS = {
    "surfaces": "occupancy map of the seen surfaces, the hidden band and the edges, room filter",
    "edges": "the paper's: cubes at the reconstructed edge primitives only",
}


def planning_filter(planning_world: str, prims: PrimitiveSet, embodiment: Any,
                    kin_at: Callable[[float], Any], surfaces: list[SurfaceBox],
                    params: FilterParams,
                    occupancy_params: OccupancyParams | None = None,
                    relations: Any = None) -> GraspFilter:
    """The filter stage of one capture in the chosen planning world (:data:`PLANNING_WORLDS`).

    Only what lies in the region of interest (grown by the map's margin for ``surfaces``) enters
    the planning world (paper §5.2): the robot's own edges would block every approach.
    ``relations``: the capture's contour relations, if already computed (for the inferred
    faces, :mod:`ega.geometry.faces`)."""
    if planning_world not in PLANNING_WORLDS:
        from ega.errors import UnknownNameError

        raise UnknownNameError("planning world", planning_world, PLANNING_WORLDS)
    workspace = np.asarray(embodiment.workspace, float)
    if planning_world == "edges":
        known = prims.position[in_box(prims.position, workspace)]
        return GraspFilter(kin_at, workspace, known, surfaces, params,
                           reference=embodiment.home)
    occ = occupancy_params or OccupancyParams()
    region = region_of(workspace, occ)
    supports = [Support(tuple(np.subtract(s.centre, np.divide(s.size, 2))),
                        tuple(np.add(s.centre, np.divide(s.size, 2)))) for s in surfaces]
    faces = None
    if occ.infer_faces:
        from ega.geometry.faces import face_points

        if relations is None:
            from ega.geometry.contours import contour_relations
            from ega.geometry.params import RelationParams

            relations = contour_relations(prims, RelationParams())
        faces = face_points(prims, relations)
        faces = faces[in_box(faces, region)]
    grid = build_occupancy(prims.surface, region, prims.position[in_box(prims.position, region)],
                           supports, occ, faces=faces)
    return GraspFilter(kin_at, workspace, np.zeros((0, 3)), surfaces, params,
                       reference=embodiment.home, occupancy=grid, primitives=prims,
                       grasp_depth=embodiment.capabilities.grasp_depth,
                       contact_radius=occ.contact_radius)


def nearest_objects(world: Any, points: NDArray) -> NDArray[np.int64]:
    """Ground truth: (N,) index of the object whose bounding box is nearest to each of the
    (N, 3) ``points`` [m] (−1 when the scene has no object)."""
    pts = np.asarray(points, float).reshape(-1, 3)
    if not world.objects:
        return np.full(len(pts), -1, dtype=np.int64)
    gaps = np.stack([np.linalg.norm(np.clip(pts, *o.bounds()) - pts, axis=1)
                     for o in world.objects], axis=1)
    return np.argmin(gaps, axis=1).astype(np.int64)


def nearest_object(world: Any, point: NDArray) -> str | None:
    """Ground truth: the object whose bounding box is nearest to ``point`` [m] (None if none)."""
    k = int(nearest_objects(world, point)[0])
    return world.objects[k].name if k >= 0 else None


def left_behind(world: Any, drop_zone: NDArray, grasps: Oppositions,
                verdicts: list[str]) -> dict[str, str]:
    """Ground truth for diagnosis: each object outside the drop zone → how far the last
    capture's hypotheses aimed at it got (:func:`ega.behaviour.coverage.why_left`)."""
    from ega.behaviour.coverage import why_left

    return why_left([o.name for o in world.objects],
                    np.array([o.pose()[:3, 3] for o in world.objects]).reshape(-1, 3),
                    drop_zone, nearest_objects(world, grasps.position), verdicts)


class Exploration:
    """One run of the behaviour (see the module docstring).

    Args:
        config: what to run.
        resume: continue the last unfinished run in ``config.memory`` with this config.
        progress: called after each attempt with (attempts done, budget, last label).
        viewer: optional object with ``capture(world, primitives, grasps, filtered)`` and
            ``attempt(grasp_index, result)`` methods (``ega run --viz``).
    """

    def __init__(self, config: RunConfig, resume: bool = False,
                 progress: Callable[[int, int, str], None] | None = None,
                 viewer: Any = None) -> None:
        self.config, self.resume, self.progress, self.viewer = config, resume, progress, viewer

    def run(self) -> RunSummary:
        """Run until the budget is spent or nothing is left to try: build the embodiment,
        backend, ranker, world, executor and memory from the config, then :func:`~ega.
        behaviour.loop.explore` on them."""
        from ega.behaviour.coverage import instance_names
        from ega.behaviour.memory import EpisodicMemory
        from ega.execution import GraspExecutor, robot_world
        from ega.plugins.manager import get_plugin_manager, make_ranker

        t_start = time.perf_counter()
        cfg = self.config
        manager = get_plugin_manager()
        embodiment = require_simulated(manager.embodiments.get(cfg.embodiment).factory())
        if cfg.free_gripper:
            from ega.sim.free_hand import FreeHand

            embodiment = require_simulated(FreeHand(embodiment))
        backend = manager.vision_backends.get(cfg.backend).factory()
        if isinstance(backend, SeededBackend):
            backend = backend.with_seed(cfg.seed)
        ranker = make_ranker(cfg.ranker)
        world, robot = robot_world(embodiment, cfg.scene, seed=cfg.seed, look=cfg.look)
        executor = GraspExecutor(robot)
        rng = np.random.default_rng(cfg.seed)
        memory = EpisodicMemory(cfg.memory, create=not self.resume)
        run_id, failed = self._start(memory, world, embodiment)
        tried = [(ega, T) for ega, T, _ in failed]  # attempts that did not succeed
        collided = [(ega, T) for ega, T, label in failed if label == "collision"]
        summary = RunSummary(run_id, cfg, objects=len(world.objects),
                             placed=instance_names([o.name for o in world.objects]))
        self._replay_counts(memory, run_id, summary)
        caps = embodiment.capabilities
        ega_params = EgaParams.for_hand(caps)
        filter_params = FilterParams(max_accepted=cfg.max_accepted,
                                     approach_distance=caps.approach_distance,
                                     planner=PlannerOptions(timeout=cfg.planner_timeout))
        source = make_grasp_source(cfg.grasp_source, embodiment, ega_params, cfg.seed)
        kin_at = kinematics_at(embodiment)
        surfaces = surfaces_of(world)
        mapped = region_of(embodiment.workspace, OccupancyParams())  # what the map covers

        def select(prims: PrimitiveSet, hyps: Any, grasps: Oppositions) -> tuple[Any, Any]:
            gf = planning_filter(cfg.planning_world, prims, embodiment, kin_at, surfaces,
                                 filter_params, relations=hyps.relations)
            return gf.run(grasps, np.arange(len(grasps)), robot.q), gf

        def execute(grasps: Oppositions, k: int, filtered: Any, gf: Any,
                    prims: PrimitiveSet) -> Any:
            return executor.execute(grasps.tcp[k], float(grasps.aperture[k]),
                                    int(grasps.sense[k]), filtered.paths[k],
                                    crossing=_crossing(grasps.tcp[k], filtered, surfaces),
                                    carry=_carry_scene(gf, grasps, k, prims))

        viewer = self.viewer
        parts = LoopParts(
            capture=lambda: dataclasses.replace(world.capture(), workspace=mapped),
            perceive=backend.perceive,
            propose=source.propose,
            score=lambda grasps, context: checked_scores(
                cfg.ranker, ranker.score(grasps, context), len(grasps)),
            select=select, execute=execute,
            recorder=MemoryRecorder(memory, run_id, world),
            aimed_at=lambda point: nearest_object(world, point),
            left_behind=lambda grasps, verdicts: left_behind(
                world, robot.interface.drop_zone, grasps, verdicts),
            rng=rng,
            on_capture=None if viewer is None else (
                lambda prims, grasps, filtered: viewer.capture(world, prims, grasps, filtered)),
            on_attempt=None if viewer is None else viewer.attempt,
            progress=self.progress)
        try:
            return explore(cfg, parts, summary, tried, collided)
        finally:
            summary.wall = time.perf_counter() - t_start
            memory.close()

    # --- memory bookkeeping ----------------------------------------------------------------

    def _start(self, memory: Any, world: Any, embodiment: Any
               ) -> tuple[int, list[tuple[int, NDArray, str]]]:
        """A new run, or the last unfinished one of this config with its world state, and the
        run's attempts that did not succeed as (EGA type, TCP, label)."""
        cfg = self.config
        if self.resume:
            runs = [r for r in memory.runs() if not r.finished]
            if not runs:
                raise EgaError(f"{cfg.memory}: no unfinished run to resume")
            run = runs[-1]
            stored = {k: run.config.get(k) for k in ("embodiment", "scene", "seed", "backend",
                                                     "ranker")}
            stored["free_gripper"] = bool(run.config.get("free_gripper", False))
            stored["planning_world"] = run.config.get("planning_world", "edges")
            stored["look"] = run.config.get("look", "flat")
            wanted = {k: getattr(cfg, k) for k in stored}
            if stored != wanted:
                raise EgaError(f"{cfg.memory}: the unfinished run {run.id} was {stored}, "
                               f"not {wanted}")
            digest = world_digest(world)
            if run.config.get("world_digest", digest) != digest:
                raise EgaError(f"{cfg.memory}: the unfinished run {run.id} began in another "
                               f"world: scene {cfg.scene!r} now gives other objects or sizes "
                               f"(world digest {digest[:12]}, the run's "
                               f"{run.config['world_digest'][:12]})")
            state = memory.last_world_state(run.id)
            if state is not None:
                world.set_state(state)
            tried = [(int(r["ega"]), r["tcp"], r["label"]) for r in memory.tried(run.id)
                     if r["label"] != "successful"]
            return run.id, tried
        return memory.start_run(
            embodiment=cfg.embodiment, backend=cfg.backend, ranker=cfg.ranker, scene=cfg.scene,
            seed=cfg.seed, attempt_budget=cfg.attempts,
            config={**cfg.as_dict(), "world_digest": world_digest(world)},
            versions=_versions()), []

    def _replay_counts(self, memory: Any, run_id: int, summary: RunSummary) -> None:
        for row in memory.attempts(run_id):
            summary.count(row["label"], int(row["ega"]))
            summary.lifted += row["truth_lifted"] == 1


class MemoryRecorder:
    """The loop's :class:`~ega.behaviour.loop.Recorder` on the episodic memory: a capture
    with its ranked grasps, features and verdicts; an attempt with its label, reason, ground
    truth, sensing, timings and the world state after it."""

    def __init__(self, memory: Any, run_id: int, world: Any) -> None:
        self.memory, self.run_id, self.world = memory, run_id, world

    def store_capture(self, capture: Any, prims: PrimitiveSet, hyps: Any,
                      grasps: Oppositions, scores: NDArray, filtered: Any,
                      timer: StageTimer) -> list[int]:
        """Store the capture; the hypothesis ids, one per grasp."""
        from ega.io.primitives_file import primitives_to_dict
        from ega.learning.features import grasp_features

        left = capture.calibration.left
        features = grasp_features(grasps, left.position, left.optical_axis)
        _, ids = self.memory.add_capture(
            self.run_id, camera={"position": left.position, "optical_axis": left.optical_axis},
            counts={**hyps.counts, "hypotheses": len(grasps)}, filter_counts=filtered.counts,
            timings={**timer.seconds, **{f"filter_{k}": v for k, v in
                                         filtered.timer.seconds.items()}},
            grasps=grasps, scores=scores, features=features, verdicts=filtered.verdict,
            primitives=primitives_to_dict(prims), surface=stored_surface(prims, filtered))
        return list(ids)

    def record_attempt(self, hypothesis_id: int, result: Any, aimed_at: str | None) -> None:
        """Store one executed attempt."""
        truth = result.ground_truth
        as_dict = result.to_dict()
        self.memory.record_attempt(
            self.run_id, hypothesis_id, label=result.label.value, reason=result.reason,
            truth={"lifted": truth.truth.value == "held", "object": truth.lifted_object,
                   "nearest_object": aimed_at, **as_dict["ground_truth"]},
            sensing={"apertures": result.apertures,
                     "ft_residual_max": as_dict["ft_residual_max"]},
            timings={**result.timings, **{f"wall_{p}": s for p, s in result.wall.items()}},
            world_state=self.world.get_state())

    def finish(self) -> None:
        """Mark the run finished."""
        self.memory.finish_run(self.run_id)


def stored_surface(prims: PrimitiveSet, filtered: Any) -> Any:
    """The capture's seen surface, cropped to the image of the occupancy map's region."""
    from ega.behaviour.memory import crop_surface

    if prims.surface is None:
        return None
    occ = getattr(filtered, "occupancy", None)
    window = None if occ is None else prims.surface.window_of(occ.lower, occ.upper)
    return crop_surface(prims.surface, window)


def _crossing(tcp: NDArray[np.float64], filtered: Any, surfaces: list[SurfaceBox]
              ) -> float | None:
    """The carry's crossing height for a grasp at ``tcp`` over what the capture's occupancy map
    saw (None without a map: the paper's edges-only world carries as before)."""
    from ega.execution.executor import crossing_height

    occ = getattr(filtered, "occupancy", None)
    if occ is None or not len(occ.surface_points):
        return None
    support = support_height(surfaces, tcp[:3, 3])
    if not np.isfinite(support):
        return None
    return crossing_height(tcp, occ.surface_points, support)


def _carry_scene(gf: GraspFilter, grasps: Oppositions, k: int, prims: PrimitiveSet
                 ) -> CarryScene | None:
    """What the carry of grasp ``k`` plans in: the capture's occupied cells, and the held object
    outlined by the grasp's own contours down to its support (None in the paper's edges-only
    world, or when the grasp has no contours or stands on nothing known)."""
    if gf.occupancy is None:
        return None
    tcp = grasps.tcp[k]
    outline = held_outline(contour_points(grasps, k, prims),
                           support_height(gf.surfaces, tcp[:3, 3]))
    if not len(outline):
        return None
    return CarryScene(gf.kinematics_at, gf.surfaces, gf.cells, gf.cube, outline, tcp)


def world_digest(world: Any) -> str:
    """SHA-256 of what makes a scene's world this world: its objects (names, masses, geom types
    and sizes) and the model's state size. A resumed run must find the same."""
    import hashlib

    m = world.model
    h = hashlib.sha256(f"nq={m.nq} nv={m.nv}".encode())
    for o in world.objects:
        ids = np.asarray(o.geom_ids, dtype=np.int64)
        h.update(o.name.encode())
        h.update(np.round([float(o.mass)], 6).tobytes())
        h.update(np.asarray(m.geom_type[ids], np.int64).tobytes())
        h.update(np.round(np.asarray(m.geom_size[ids], float), 6).tobytes())
    return h.hexdigest()


def _versions() -> dict[str, str]:
    import importlib.metadata as md

    out = {}
    for dist in ("ega-grasp", "numpy", "mujoco", "pin", "coal", "ompl", "opencv-python-headless"):
        try:
            out[dist] = md.version(dist)
        except md.PackageNotFoundError:
            out[dist] = "not installed"
    return out

