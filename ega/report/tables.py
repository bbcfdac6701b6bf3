"""The paper's tables (§5.3, Tables 1–5) from episodic memories, as one ``ega.report/1`` dict.

Runs are grouped into *columns* shown side by side: one per embodiment, or one per
embodiment/grasp source+ranker when the memories hold several of those (``ega bench
--compare``). Every table is keyed ``{column: {row: {...}}}``.

Which object an attempt counts for (Table 3): the object the hand really lifted when it lifted
one (ground truth ``truth_object``); otherwise the object nearest to the TCP when the attempt
began (ground truth ``truth.nearest_object``, the object the grasp was aimed at); for memories
written before that field existed, the object of a ``single:<object>`` scene; else
``(unknown)``. The lifted object alone would leave every failed grasp unattributed, and the
sensed labels know no objects at all.
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ega.errors import EgaError, InputError
from ega.outcome import LABELS

FUNNEL = ("hypotheses", "outside_roi", "no_room", "unreachable", "tool_collision", "no_path",
          "accepted", "not_evaluated")
"""Table 1 rows, in the filters' order (``not_evaluated``: left once 5 were accepted)."""
COUNTS = ("primitives", "contours", "contour_pairs", "similar_pairs", "hypotheses")
"""Table 2 rows (an EGA run's capture counts; other sources add their own)."""
TRUTHS = ("held", "slipped", "not_lifted", "collision", "none")
EGA_NAMES = {0: "non-EGA", 1: "EGA 1", 2: "EGA 2", 3: "EGA 3", 4: "EGA 4"}
OBJECT_RULE = ("object = the ground-truth lifted object if one was lifted, else the object "
               "nearest to the TCP when the attempt began (what the grasp was aimed at)")
UNKNOWN = "(unknown)"
FUNNEL_LABELS = {"hypotheses": "hypotheses (GH)", "outside_roi": "outside ROI",
                 "no_room": "no room for the fingers", "unreachable": "unreachable",
                 "tool_collision": "tool in collision", "no_path": "no collision-free path",
                 "accepted": "accepted", "not_evaluated": "not evaluated"}
"""Table 1's row names, for the text, the HTML page and the funnel chart."""
CONFIDENCE = 0.95
"""Level of the intervals ``successful_ci`` (Wilson score interval)."""


@dataclass
class Run:
    """One stored run and what its column is."""

    file: str
    id: int
    embodiment: str
    scene: str
    ranker: str
    grasp_source: str
    backend: str
    seed: int
    free_gripper: bool = False
    planning_world: str = "surfaces"
    column: str = ""
    attempts: list[dict[str, Any]] = field(default_factory=list)
    captures: list[tuple[dict[str, int], dict[str, int]]] = field(default_factory=list)


def memory_files(paths: Iterable[str | Path]) -> list[Path]:
    """The memory files named: files as given, directories searched for ``*.db``."""
    out: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            found = sorted(p.rglob("*.db"))
            if not found:
                raise InputError(str(p), "directory", "holds no episodic memory (*.db)")
            out += found
        elif p.is_file():
            out.append(p)
        else:
            raise InputError(str(p), "file", "no such memory file or directory")
    return out


def load_runs(paths: Iterable[str | Path]) -> list[Run]:
    """Every run of the memories, with attempts and capture counts; columns assigned."""
    from ega.behaviour.memory import EpisodicMemory

    runs: list[Run] = []
    for path in memory_files(paths):
        with EpisodicMemory(path, read_only=True) as memory:
            db = memory.db
            for info in memory.runs():
                runs.append(_load_run(db, str(path), info))
    if not runs:
        raise EgaError("no runs in " + ", ".join(str(p) for p in paths))
    _assign_columns(runs)
    return runs


def _load_run(db: sqlite3.Connection, path: str, info: Any) -> Run:
    cfg = info.config
    run = Run(path, info.id, info.embodiment, info.scene, info.ranker,
              str(cfg.get("grasp_source", "ega")), info.backend, info.seed,
              bool(cfg.get("free_gripper", False)), str(cfg.get("planning_world", "edges")))
    single = info.scene.split(":", 1)[1].split("@")[0] if info.scene.startswith("single:") \
        else None
    for seq, label, ega, truth_object, truth in db.execute(
            "SELECT a.seq, a.label, h.ega, a.truth_object, a.truth FROM attempts a "
            "JOIN hypotheses h "
            "ON h.id = a.hypothesis_id WHERE a.run_id = ? ORDER BY a.seq", (info.id,)):
        t = json.loads(truth)
        obj = truth_object or t.get("nearest_object") or single or UNKNOWN
        run.attempts.append({"seq": int(seq), "label": label, "ega": int(ega), "object": obj,
                             "truth": str(t.get("truth", "none")),
                             "removed": bool(t.get("in_drop_zone", False))})
    for counts, fcounts in db.execute(
            "SELECT counts, filter_counts FROM captures WHERE run_id = ? ORDER BY seq",
            (info.id,)):
        run.captures.append((json.loads(counts), json.loads(fcounts)))
    return run


COLUMN_PARTS: tuple[tuple[str, Callable[[Run], str]], ...] = (
    ("backend", lambda r: r.backend),
    ("variant", lambda r: f"{r.grasp_source}+{r.ranker}"),
    ("hand", lambda r: "free gripper" if r.free_gripper else "arm"),
    ("planning world", lambda r: r.planning_world),
)
"""What tells runs of one embodiment apart, in the order a column's name lists it."""


def _assign_columns(runs: list[Run]) -> None:
    """One column per embodiment and whatever else differs among the runs (backend, grasp
    source + ranker, arm or free gripper, planning world): runs that differ are never
    pooled, e.g. ``rx60_parallel/stereo`` beside ``rx60_parallel/oracle``."""
    parts = [part for _, part in COLUMN_PARTS if len({part(r) for r in runs}) > 1]
    for r in runs:
        r.column = "/".join([r.embodiment, *(part(r) for part in parts)])


def wilson(successes: int, trials: int, level: float = CONFIDENCE) -> tuple[float, float]:
    """The Wilson score interval of ``successes / trials`` (scipy); (0, 1) for no trials."""
    if trials <= 0:
        return 0.0, 1.0
    from scipy.stats import binomtest

    ci = binomtest(successes, trials).proportion_ci(level, method="wilson")
    return float(ci.low), float(ci.high)


def _tally(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Attempts, a count per sensed label, and ``successful_ci``: the 95 % interval of the
    successful share (fractions 0..1)."""
    out: dict[str, Any] = {"attempts": len(rows), **{k: 0 for k in LABELS}}
    for r in rows:
        out[r["label"]] += 1
    out["successful_ci"] = list(wilson(out["successful"], len(rows)))
    return out


def _by(runs: Sequence[Run], key: str) -> dict[str, dict[str, dict[str, Any]]]:
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for col in _columns(runs):
        rows = [a for r in runs if r.column == col for a in r.attempts]
        keys = sorted({str(a[key]) for a in rows})
        out[col] = {k: _tally([a for a in rows if str(a[key]) == k]) for k in keys}
    return out


def _columns(runs: Sequence[Run]) -> list[str]:
    """Column names: per embodiment, the paper's EGA + verticality first, then the others."""
    order = sorted(runs, key=lambda r: (r.embodiment, r.grasp_source != "ega",
                                        r.ranker != "verticality", r.column))
    return list(dict.fromkeys(r.column for r in order))


def funnel(runs: Sequence[Run]) -> dict[str, dict[str, int]]:
    """Table 1: filter verdicts summed over all captures, per column."""
    out = {}
    for col in _columns(runs):
        total = {k: 0 for k in FUNNEL}
        n = 0
        for r in runs:
            if r.column == col:
                for _, fc in r.captures:
                    n += 1
                    for k in FUNNEL:
                        total[k] += int(fc.get(k, 0))
        out[col] = {**total, "captures": n}
    return out


def hypothesis_counts(runs: Sequence[Run]) -> dict[str, dict[str, dict[str, float]]]:
    """Table 2: per-capture counts (primitives … hypotheses): mean, min, max, per column."""
    out: dict[str, dict[str, dict[str, float]]] = {}
    for col in _columns(runs):
        caps = [c for r in runs if r.column == col for c, _ in r.captures]
        keys = [k for k in COUNTS if any(k in c for c in caps)] + sorted(
            {k for c in caps for k in c} - set(COUNTS))
        out[col] = {}
        for k in keys:
            vals = [float(c[k]) for c in caps if k in c]
            out[col][k] = {"mean": sum(vals) / len(vals), "min": min(vals), "max": max(vals),
                           "captures": len(vals)}
    return out


def successful_types(runs: Sequence[Run]) -> dict[str, dict[str, dict[str, float]]]:
    """Table 5: EGA types of the successful grasps: count and percent, per column."""
    out = {}
    for col in _columns(runs):
        ok = [a["ega"] for r in runs if r.column == col for a in r.attempts
              if a["label"] == "successful"]
        out[col] = {EGA_NAMES.get(e, str(e)): {"count": ok.count(e),
                                              "percent": 100.0 * ok.count(e) / len(ok)}
                    for e in sorted(set(ok))}
    return out


def confusion(runs: Sequence[Run]) -> dict[str, dict[str, dict[str, int]]]:
    """Sensed label (rows) against the simulator's ground truth class (columns), per column."""
    out = {}
    for col in _columns(runs):
        rows = [a for r in runs if r.column == col for a in r.attempts]
        truths = list(TRUTHS) + sorted({a["truth"] for a in rows} - set(TRUTHS))
        out[col] = {lab: {t: sum(a["label"] == lab and a["truth"] == t for a in rows)
                          for t in truths} for lab in LABELS}
    return out


def build_report(paths: Iterable[str | Path]) -> dict[str, Any]:
    """The ``ega.report/1`` document of the memories at ``paths`` (files or directories)."""
    paths = list(paths)
    runs = load_runs(paths)
    by_ega = _by(runs, "ega")
    return {
        "format": "ega.report/1",
        "files": sorted({r.file for r in runs}),
        "columns": _columns(runs),
        "object_rule": OBJECT_RULE,
        "runs": [{"file": r.file, "id": r.id, "column": r.column, "embodiment": r.embodiment,
                  "scene": r.scene, "grasp_source": r.grasp_source, "ranker": r.ranker,
                  "backend": r.backend, "seed": r.seed, "attempts": len(r.attempts),
                  "captures": len(r.captures), "labels": [a["label"] for a in r.attempts]}
                 for r in runs],
        "totals": {c: _tally([a for r in runs if r.column == c for a in r.attempts])
                   for c in _columns(runs)},
        "funnel": funnel(runs),
        "hypothesis_counts": hypothesis_counts(runs),
        "outcomes_by_object": _by(runs, "object"),
        "outcomes_by_scene": _by_scene(runs),
        "outcomes_by_ega": {c: {EGA_NAMES.get(int(k), k): v for k, v in t.items()}
                            for c, t in by_ega.items()},
        "successful_ega_types": successful_types(runs),
        "confusion": confusion(runs),
    }


def _by_scene(runs: Sequence[Run]) -> dict[str, dict[str, dict[str, Any]]]:
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for col in _columns(runs):
        scenes = sorted({r.scene for r in runs if r.column == col})
        out[col] = {}
        for s in scenes:
            mine = [r for r in runs if r.column == col and r.scene == s]
            rows = [a for r in mine for a in r.attempts]
            out[col][s] = {**_tally(rows), "runs": len(mine),
                           "removed": sum(a["removed"] for a in rows)}
    return out
