"""Campaigns as files (``ega campaign CAMPAIGN.toml``; docs/bench.md, Campaigns): a grid of
benches and learning curves, planned at once, run through one executor, resumable.

A campaign file holds a ``[campaign]`` table (``out``, ``executor``, ``workers``, ``address``)
and ``[[bench]]`` entries. A *grid* entry's ``protocol``, ``embodiment``, ``variant``, ``seed``,
``backend``, ``free-gripper`` and ``look`` each take a value or a list; every combination but
the variants is a *cell* (one bench, all the entry's variants, in
``OUT[/name]/<protocol>/<embodiment>-<backend>-s<seed>[-free][-flat]/``, laid out as ``ega bench``
lays out ``OUT/<protocol>/``). An entry with ``protocol = "learning-curve"`` is one learning
curve (:func:`ega.bench.curve.run_curve`, in ``OUT[/name]/learning-curve/``).

The whole file is checked before anything runs (:func:`load`): a mistake is one line naming
the file, the entry (``bench[1]`` is the first ``[[bench]]``) and the key. Every cell's rounds
then run through one :func:`ega.bench.ledger.run_resumable` call (rounds of different cells
share the workers), the curves after them; ``OUT/campaign.json`` holds the resolved plan from
the start and the metrics at the end. A rerun skips the finished rounds; one whose settings
changed since (same memory file, another plan) is refused rather than silently mixed.
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ega.bench.campaign_file import Campaign, Cell, Curve, load
from ega.bench.curve import run_curve, write_plot
from ega.bench.ledger import done, record, run_resumable, summary_path
from ega.bench.protocols import Round
from ega.bench.runner import bench_document, write_document
from ega.errors import EgaError, InputError

if TYPE_CHECKING:
    from ega.bench.executors import Executor

FORMAT = "ega.campaign/1"
FILE = "campaign.json"
"""The campaign's document in ``out``: the plan (from the start), the metrics (at the end)."""

Progress = Callable[[dict[str, Any], str, int, int], None]
"""``progress(summary, where, done, total)``: a round landed; ``where`` names its cell or
curve, ``done``/``total`` count the campaign's rounds (kept ones included)."""


# --- the plan --------------------------------------------------------------------------------

@dataclass
class Plan:
    """The campaign's rounds: each cell's (indexed across the campaign, so that they run
    through one executor call) and each curve's."""

    campaign: Campaign
    cells: list[tuple[Cell, list[Round]]] = field(default_factory=list)
    curves: list[tuple[Curve, list[Round]]] = field(default_factory=list)
    where: dict[str, str] = field(default_factory=dict)
    """A round's memory → the name of its cell or curve (what the progress shows)."""

    @property
    def units(self) -> list[tuple[Cell | Curve, list[Round]]]:
        """Every cell and curve with its rounds."""
        return [*self.cells, *self.curves]

    @property
    def grid(self) -> list[Round]:
        """Every cell's rounds, in campaign order."""
        return [j for _, jobs in self.cells for j in jobs]

    @property
    def rounds(self) -> list[Round]:
        """Every round, the curves' included."""
        return [*self.grid, *(j for _, jobs in self.curves for j in jobs)]


def plan(campaign: Campaign) -> Plan:
    """Every round of the campaign (nothing runs)."""
    out = Plan(campaign)
    index = 0
    for cell in campaign.cells:
        jobs = cell.plan(index)
        index += len(jobs)
        out.cells.append((cell, jobs))
    out.curves = [(c, c.plan()) for c in campaign.curves]
    out.where = {j.memory: c.name for c, jobs in out.units for j in jobs}
    return out


def _identity(job: Round, root: Path) -> dict[str, Any]:
    """What makes a round the same round again: its spec but its index (its position in the
    campaign), its memory relative to the campaign's directory."""
    spec = job.to_spec()
    spec.pop("index")
    spec["memory"] = _relative(job.memory, root)
    name, _, argument = job.ranker.partition(":")
    if name == "learned" and argument:
        spec["ranker_value"] = f"learned:{_relative(argument, root)}"
    return spec


def _relative(path: str, root: Path) -> str:
    try:
        return str(Path(path).relative_to(root))
    except ValueError:
        return path


def check_earlier(p: Plan) -> None:
    """Refuse a campaign whose rounds were run with other settings into the same memory
    files (recorded in ``OUT/campaign.json``): one line naming the entry, the round and the
    setting that differs."""
    path = p.campaign.out / FILE
    if not path.is_file():
        return
    try:
        earlier = json.loads(path.read_text(encoding="utf-8")).get("plan", [])
    except (OSError, ValueError):
        return
    before = {r.get("memory"): r for r in earlier if isinstance(r, dict)}
    entries = {j.memory: c.entry for c, jobs in p.units for j in jobs}
    for job in p.rounds:
        now = _identity(job, p.campaign.out)
        old = before.get(now["memory"])
        if old is None or old == now:
            continue
        key = next(k for k in sorted({*now, *old}) if now.get(k) != old.get(k))
        raise InputError(str(p.campaign.source), f"bench[{entries[job.memory]}]",
                         f"{path} ran {now['memory']} with {key} = {old.get(key)!r}, this "
                         f"file asks for {now.get(key)!r}; use another out, or delete that "
                         "round's directory to run it again")


def _moved(job: Round) -> dict[str, Any] | None:
    """The summary of a finished round recorded under another index (the round moved in the
    campaign's order: an entry added before its own), or None."""
    if not Path(job.memory).is_file():
        return None
    try:
        summary = json.loads(summary_path(job).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    # beside the round's memory, so of that file; the scene and seed as planned
    same = (summary.get("scene"), summary.get("seed"), summary.get("variant")) == (
        job.scene, job.seed, job.variant)
    return dict(summary) if same and "error" not in summary else None


def adopt(jobs: Sequence[Round]) -> int:
    """Keep the finished rounds that moved in the campaign's order: each summary recorded
    under another index, for the same memory (whose settings :func:`check_earlier` found
    unchanged), is recorded again under the round's index. How many moved."""
    moved = 0
    for job in jobs:
        if done(job) is None and (summary := _moved(job)) is not None:
            record(job, {**summary, "round": job.index})
            moved += 1
    return moved


def status(p: Plan) -> dict[str, int]:
    """How many rounds each cell and curve has finished (by name), as a rerun would keep."""
    return {c.name: sum(done(j) is not None or _moved(j) is not None for j in jobs)
            for c, jobs in p.units}


# --- running ---------------------------------------------------------------------------------

def plan_document(p: Plan) -> dict[str, Any]:
    """The resolved plan as JSON data (what ``OUT/campaign.json`` holds before the metrics)."""
    c = p.campaign
    counts = status(p)
    return {
        "format": FORMAT, "source": str(c.source), "text": c.text, "out": str(c.out),
        "executor": c.executor, "workers": c.workers, "address": c.address,
        "cells": [{"name": cell.name, "entry": cell.entry, "protocol": cell.protocol,
                   "embodiment": cell.embodiment, "backend": cell.backend, "seed": cell.seed,
                   "free_gripper": cell.free_gripper, "look": cell.look,
                   "variants": list(cell.variants), "rounds": len(jobs),
                   "attempts": jobs[0].attempts,
                   "objects": list(cell.objects) if cell.objects else None,
                   "directory": str(cell.directory), "done": counts[cell.name]}
                  for cell, jobs in p.cells],
        "curves": [{"name": curve.name, "entry": curve.entry,
                    "embodiment": curve.embodiment, "backend": curve.backend,
                    "seed": curve.seed, "sizes": list(curve.sizes), "rounds": curve.rounds,
                    "held_out": curve.held_out, "attempts": curve.attempts,
                    "directory": str(curve.directory), "planned": len(jobs),
                    "done": counts[curve.name]}
                   for curve, jobs in p.curves],
        "total": len(p.rounds), "done": sum(counts.values()),
        "plan": [_identity(j, c.out) for j in p.rounds],
    }


def run_campaign(campaign: Campaign, executor: Executor, progress: Progress | None = None
                 ) -> dict[str, Any]:
    """Run the campaign's rounds that are not finished (one executor call for every cell,
    then each curve), write each cell's ``bench.json`` and ``OUT/campaign.json``; the
    ``ega.campaign/1`` document with each cell's and curve's results."""
    p = plan(campaign)
    if not p.rounds:
        raise EgaError(f"{campaign.source}: the campaign has no rounds")
    check_earlier(p)
    adopt(p.grid)
    doc = plan_document(p)
    path = campaign.out / FILE
    write_document({**doc, "finished": False}, path)
    finished = doc["done"]
    total = doc["total"]

    def landed(summary: dict[str, Any], _done: int, _total: int) -> None:
        nonlocal finished
        finished += 1
        if progress is not None:
            progress(summary, p.where.get(str(summary.get("memory")), "?"), finished, total)

    t0 = time.perf_counter()
    summaries, kept = run_resumable(p.grid, executor, landed)
    wall = time.perf_counter() - t0
    by_index = {s["round"]: s for s in summaries}
    for info, (cell, jobs) in zip(doc["cells"], p.cells, strict=True):
        first = jobs[0].index
        rounds = [{**by_index[j.index], "round": j.index - first, "memory": j.memory}
                  for j in jobs]  # where each memory is now (a moved campaign directory)
        local = [dataclasses.replace(j, index=j.index - first) for j in jobs]
        bench = bench_document(local, rounds, executor=executor, wall=wall,
                               resumed=info["done"])
        info["bench"] = str(write_document(bench, cell.directory / "bench.json"))
        info["metrics"] = bench["variants"]
    for info, (curve, _) in zip(doc["curves"], p.curves, strict=True):
        result = run_curve(embodiment=curve.embodiment, sizes=curve.sizes, rounds=curve.rounds,
                           held_out=curve.held_out, attempts=curve.attempts, seed=curve.seed,
                           backend=curve.backend, out=curve.out, executor=executor,
                           progress=landed)
        skipped = sum(curve.held_out for point in result["points"] if "held_out" not in point)
        total -= skipped  # a size the training did not reach runs no rounds
        info["plot"] = str(write_plot(result, Path(result["file"]).with_name("curve.png")))
        info["curve"] = result.pop("file")
        info["result"] = result
        kept += result["resumed"]
    doc.update(total=total, wall=time.perf_counter() - t0, resumed=kept,
               executor=executor.name, workers=executor.workers, finished=True)
    write_document(doc, path)
    return doc


def read_document(directory: str | Path) -> dict[str, Any]:
    """The ``ega.campaign/1`` document of a campaign directory (:data:`FILE` in it)."""
    path = Path(directory) / FILE
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(str(path), "file", "no such file (expected a campaign directory)"
                         ) from None
    except (OSError, ValueError) as exc:
        raise InputError(str(path), "file", f"cannot be read ({exc})") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise InputError(str(path), "format", f"expected {FORMAT!r}")
    doc["file"] = str(path)
    return doc


def is_campaign(directory: str | Path) -> bool:
    """Whether ``directory`` holds a campaign's document."""
    return (Path(directory) / FILE).is_file()


__all__ = ["Campaign", "Cell", "Curve", "FILE", "FORMAT", "Plan", "adopt", "check_earlier",
           "is_campaign", "load", "plan", "plan_document", "read_document", "run_campaign",
           "status"]
