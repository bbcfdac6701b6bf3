"""One stored attempt rebuilt for the viewer: the run's world as it was before the attempt, the
capture's primitives and ranked hypotheses with their verdicts, the grasp tried and its label.

The world is built again from the run's scene, seed and look, and set to the simulator state
stored with the run's previous attempt (the first attempt: the settled scene). ``ega report
--html`` draws it with :class:`ega.viz.RunViewer` (this layer does not import the viewer).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ega.errors import InputError
from ega.geometry.oppositions import CLOSE, SENSE_NAMES, Oppositions
from ega.primitives import PrimitiveSet

SENSES = {name: value for value, name in SENSE_NAMES.items()}
"""The memory's ``hypotheses.sense`` names → :attr:`Oppositions.sense`."""


@dataclass
class AttemptScene:
    """What the viewer draws for one attempt (``run``: 1-based row of the report's runs,
    ``attempt``: 1-based within the run)."""

    run: int
    attempt: int
    file: str
    run_id: int
    label: str
    embodiment: Any
    world: Any
    primitives: PrimitiveSet | None
    grasps: Oppositions
    verdicts: list[str]
    tcp: NDArray[np.float64]
    notes: list[str]

    @property
    def caption(self) -> str:
        """One line: which attempt, its label, and any notes on how faithful the scene is."""
        return "; ".join([f"run {self.run} (file {self.file}, run id {self.run_id}), attempt "
                          f"{self.attempt}: {self.label}", *self.notes])


def parse_attempt(spec: str) -> tuple[int, int]:
    """``RUN:ATTEMPT`` (both 1-based) → (run, attempt)."""
    parts = spec.split(":")
    if len(parts) != 2 or not all(p.strip().isdigit() and int(p) >= 1 for p in parts):
        raise InputError("--attempt", spec, "expected RUN:ATTEMPT, two numbers from 1 (the run "
                         "as numbered in the report's runs table, the attempt within it)")
    return int(parts[0]), int(parts[1])


def default_attempt(report: dict[str, Any]) -> tuple[int, int] | None:
    """The first successful attempt of the report's runs (else the first attempt), or None."""
    first = None
    for i, r in enumerate(report["runs"], 1):
        for k, label in enumerate(r.get("labels", []), 1):
            if label == "successful":
                return i, k
            first = first or (i, k)
    return first


def check_attempt(report: dict[str, Any], run: int, attempt: int) -> dict[str, Any]:
    """The report's row of ``run``, after checking ``run`` and ``attempt`` exist."""
    runs = report["runs"]
    if not 1 <= run <= len(runs):
        raise InputError("--attempt", f"{run}:{attempt}",
                         f"no run {run}: the report has runs 1..{len(runs)}")
    row: dict[str, Any] = runs[run - 1]
    if not 1 <= attempt <= row["attempts"]:
        raise InputError("--attempt", f"{run}:{attempt}",
                         f"run {run} has attempts 1..{row['attempts']}" if row["attempts"]
                         else f"run {run} made no attempts")
    return row


def attempt_scene(report: dict[str, Any], run: int, attempt: int) -> AttemptScene:
    """Rebuild attempt ``attempt`` of run ``run`` of ``report`` (numbers 1-based, as in the
    page); building the world takes a few seconds (MuJoCo, the robot settled)."""
    from ega.behaviour.memory import EpisodicMemory

    row = check_attempt(report, run, attempt)
    with EpisodicMemory(row["file"], read_only=True) as memory:
        db = memory.db
        info = next(r for r in memory.runs() if r.id == row["id"])
        label, hyp_id, capture_id, rank = db.execute(
            "SELECT a.label, a.hypothesis_id, h.capture_id, h.rank FROM attempts a JOIN "
            "hypotheses h ON h.id = a.hypothesis_id WHERE a.run_id = ? ORDER BY a.seq "
            "LIMIT 1 OFFSET ?", (info.id, attempt - 1)).fetchone()
        before = db.execute("SELECT world_state FROM attempts WHERE run_id = ? ORDER BY seq "
                            "LIMIT 1 OFFSET ?", (info.id, attempt - 2)).fetchone() \
            if attempt > 1 else None
        prims_json = db.execute("SELECT primitives FROM captures WHERE id = ?",
                                (capture_id,)).fetchone()[0]
        hyps = db.execute("SELECT tcp, aperture, sense, ega, parent_i, parent_j, contour_i, "
                          "contour_j, parent_distance, verdict FROM hypotheses WHERE "
                          "capture_id = ? ORDER BY rank", (capture_id,)).fetchall()
    notes: list[str] = []
    embodiment, world = _world(info.embodiment, info.scene, info.seed, info.config, notes)
    if attempt > 1:
        if before is None or before[0] is None:
            notes.append(f"the state before attempt {attempt} is not stored: the scene is "
                         "shown as the run began")
        else:
            world.set_state(np.frombuffer(before[0], "<f8").copy())
    prims = None
    if prims_json is None:
        notes.append("the capture's primitives are not stored")
    else:
        from ega.io.primitives_file import primitives_from_dict

        prims = primitives_from_dict(json.loads(prims_json), f"{row['file']}: capture "
                                                             f"{capture_id}")
    grasps = oppositions(hyps)
    return AttemptScene(run, attempt, row["file"], info.id, str(label), embodiment, world,
                        prims, grasps, [str(h[-1]) for h in hyps],
                        grasps.tcp[int(rank)].copy(), notes)


def _world(name: str, scene: str, seed: int, config: dict[str, Any], notes: list[str]
           ) -> tuple[Any, Any]:
    """The run's embodiment (free-floating hand if the run used one) and its world, settled."""
    from ega.behaviour.exploration import world_digest
    from ega.execution import robot_world
    from ega.plugins.manager import get_plugin_manager
    from ega.sim.embodiment import require_simulated

    embodiment = require_simulated(get_plugin_manager().embodiments.get(name).factory())
    if config.get("free_gripper", False):
        from ega.sim.free_hand import FreeHand

        embodiment = require_simulated(FreeHand(embodiment))
    world, _ = robot_world(embodiment, scene, seed=seed, look=config.get("look", "flat"))
    stored = config.get("world_digest")
    if stored is not None and stored != world_digest(world):
        notes.append(f"scene {scene!r} now builds another world than the run's (objects or "
                     "sizes changed): the objects shown may differ")
    return embodiment, world


def oppositions(rows: Sequence[Sequence[Any]]) -> Oppositions:
    """Stored hypothesis rows (tcp, aperture, sense, ega, parent i/j, contour i/j,
    parent distance, …) as :class:`Oppositions`; the plane normal is not stored (zeros)."""
    n = len(rows)
    return Oppositions(
        tcp=np.array([json.loads(r[0]) for r in rows], float).reshape(n, 4, 4),
        aperture=np.array([r[1] for r in rows], float),
        sense=np.array([SENSES.get(str(r[2]), CLOSE) for r in rows], np.int8),
        ega=np.array([r[3] for r in rows], np.int8),
        parents=np.array([(r[4], r[5]) for r in rows], np.int64).reshape(n, 2),
        contours=np.array([(r[6], r[7]) for r in rows], np.int64).reshape(n, 2),
        normal=np.zeros((n, 3)),
        parent_distance=np.array([np.nan if r[8] is None else r[8] for r in rows], float),
        source=np.arange(n))


def snapshot_path(html_out: str | Path, run: int, attempt: int) -> Path:
    """Where the attempt's viewer page goes: beside the report page."""
    out = Path(html_out)
    return out.with_name(f"{out.stem}-run{run}-attempt{attempt}.html")
